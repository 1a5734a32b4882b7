// Typed errors. Bad user input is an InputError naming the file, the JSON pointer and the reason;
// the CLI maps it to exit code 2. A failing simulation is never an exception: it is a run status.
#pragma once

#include <stdexcept>
#include <string>
#include <system_error>

namespace cranebench {

class InputError : public std::runtime_error {
 public:
  // file may be empty (command-line input); pointer may be empty (whole document).
  InputError(std::string file, std::string pointer, std::string reason)
      : std::runtime_error(Format(file, pointer, reason)),
        file_(std::move(file)),
        pointer_(std::move(pointer)),
        reason_(std::move(reason)) {}

  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& reason() const { return reason_; }

 private:
  static std::string Format(const std::string& file, const std::string& pointer,
                            const std::string& reason) {
    std::string out = file.empty() ? std::string("<input>") : file;
    out += ":";
    out += pointer.empty() ? std::string("/") : pointer;
    out += ": ";
    out += reason;
    return Printable(out);
  }
  // A message is printed as a C string: a NUL (a key "\u0000") would cut it short, and other
  // control characters would garble the terminal. They are written as JSON escapes instead.
  static std::string Printable(const std::string& text) {
    std::string out;
    for (const char c : text) {
      const auto u = static_cast<unsigned char>(c);
      if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7f) {
        static const char* const kHex = "0123456789abcdef";
        out += "\\u00";
        out += kHex[u >> 4];
        out += kHex[u & 0xf];
      } else {
        out += c;
      }
    }
    return out;
  }

  std::string file_;
  std::string pointer_;
  std::string reason_;
};

// A parameter struct's Validate() throws this with the offending field name (e.g.
// "payload_mass_kg"); the scenario loader turns it into an InputError with file and pointer.
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(std::string field, const std::string& reason)
      : std::invalid_argument(field + ": " + reason), field_(std::move(field)), reason_(reason) {}
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string field_;
  std::string reason_;
};

// An output that cannot be written (unwritable directory, disk full): exit code 2.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The OS's text for an errno value ("Operation not permitted").
inline std::string ErrnoMessage(int error_number) {
  return std::generic_category().message(error_number);
}

}  // namespace cranebench
