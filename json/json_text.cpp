#include "json/json_text.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <system_error>
#include <utility>
#include <vector>

#include "json/json_internal.hpp"

namespace cranebench {

using nlohmann::json;

// 'text', clipped: a hostile 10 MB key or value is not echoed whole into a message (a path up to
// 1 KiB is).
std::string Quote(std::string_view text) {
  constexpr std::size_t kMaxQuoted = 1024;
  if (text.size() <= kMaxQuoted) return "'" + std::string(text) + "'";
  std::size_t cut = 100;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // UTF-8
  return "'" + std::string(text.substr(0, cut)) + "...' (" + std::to_string(text.size()) +
         " bytes)";
}

// ---------------------------------------------------------------------------------------------
// Suggestions

// Optimal string alignment distance (Levenshtein plus adjacent transpositions).
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::string DidYouMean(const std::optional<std::string>& nearest) {
  return nearest ? " (did you mean " + Quote(*nearest) + "?)" : std::string();
}

namespace json_internal {

// ---------------------------------------------------------------------------------------------
// Text positions

struct LineColumn {
  std::size_t line = 1;
  std::size_t column = 1;
};

// 1-based line and column of the byte at `offset`; columns count UTF-8 characters.
LineColumn PositionOf(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  LineColumn position;
  for (std::size_t i = 0; i < offset; ++i) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte == '\n') {
      ++position.line;
      position.column = 1;
    } else if ((byte & 0xC0) != 0x80) {  // not a UTF-8 continuation byte
      ++position.column;
    }
  }
  return position;
}

std::string AtLineColumn(std::string_view text, std::size_t offset) {
  const LineColumn position = PositionOf(text, offset);
  return "at line " + std::to_string(position.line) + ", column " + std::to_string(position.column);
}

enum class TokenKind { kContainer, kKey };

// Byte offset of the n-th (0-based) container opener or object key, counted the way the parser
// reaches them. Only called for a token the parser has reached, so the prefix scanned is valid JSON
// (up to that token) and a light scan over strings and brackets is exact.
std::size_t FindNthToken(std::string_view text, TokenKind kind, std::size_t n) {
  std::vector<char> open;
  char last = 0;  // last significant character outside strings
  std::size_t seen = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      const bool is_key = !open.empty() && open.back() == '{' && (last == '{' || last == ',');
      if (kind == TokenKind::kKey && is_key && seen++ == n) return i;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\') ++i;
      }
      last = '"';
    } else if (c == '{' || c == '[') {
      if (kind == TokenKind::kContainer && seen++ == n) return i;
      open.push_back(c);
      last = c;
    } else if (c == '}' || c == ']') {
      if (!open.empty()) open.pop_back();
      last = c;
    } else if (c == ',' || c == ':') {
      last = c;
    } else if (c != ' ' && c != '\t' && c != '\n' && c != '\r') {
      last = 'v';
    }
  }
  return text.size();
}

// ---------------------------------------------------------------------------------------------
// Parsing: a SAX handler building the DOM, so that limits are checked while parsing (nlohmann's own
// parser is iterative, the handler keeps it so) and duplicate keys are seen.

class StrictDomBuilder : public json::json_sax_t {
 public:
  explicit StrictDomBuilder(std::string_view text) : text_(text) {}

  bool null() override { return Add(json(nullptr)); }
  bool boolean(bool value) override { return Add(json(value)); }
  bool number_integer(number_integer_t value) override { return Add(json(value)); }
  bool number_unsigned(number_unsigned_t value) override { return Add(json(value)); }
  bool number_float(number_float_t value, const string_t& literal) override {
    // nlohmann 3.11 reports overflowing literals itself (parse_error 406); kept for older versions.
    if (!std::isfinite(value)) {
      return Fail(CurrentPointer(), "number " + literal + " is out of range for a double");
    }
    // strtod turns a literal below the smallest double (about 4.9e-324) into 0: a nonzero digit
    // before the exponent that reads as zero is not the number written.
    const std::string_view mantissa =
        std::string_view(literal).substr(0, literal.find_first_of("eE"));
    if (value == 0.0 && mantissa.find_first_of("123456789") != std::string_view::npos) {
      return Fail(CurrentPointer(), "number " + literal +
                                        " underflows: it is below the smallest double (about "
                                        "4.9e-324) and would be read as 0");
    }
    return Add(json(value));
  }
  bool string(string_t& value) override { return Add(json(std::move(value))); }
  bool binary(binary_t& /*value*/) override { return Fail(CurrentPointer(), "binary value"); }

  bool start_object(std::size_t /*size*/) override { return Open(json::object()); }
  bool start_array(std::size_t /*size*/) override { return Open(json::array()); }
  bool end_object() override { return Close(); }
  bool end_array() override { return Close(); }

  bool key(string_t& name) override {
    Frame& frame = stack_.back();
    const std::size_t key_index = keys_seen_++;
    if (frame.value->contains(name)) {
      const std::size_t offset = FindNthToken(text_, TokenKind::kKey, key_index);
      return Fail(AppendPointer(ContainerPointer(), name),
                  "duplicate key " + Quote(name) + " " + AtLineColumn(text_, offset));
    }
    frame.key = std::move(name);
    return true;
  }

  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const json::exception& error) override {
    // nlohmann's message is "[json.exception.parse_error.101] parse error at line 1, column 6:
    // <what>" or "[json.exception.out_of_range.406] number overflow parsing '1e400'"; keep <what>
    // and recompute the location from the byte position of the last character read (1-based).
    std::string what = error.what();
    const std::size_t bracket = what.rfind("] ", what.find(' '));
    if (what.rfind("[json.exception.", 0) == 0 && bracket != std::string::npos) {
      what.erase(0, bracket + 2);
    }
    if (what.rfind("parse error", 0) == 0) {
      const std::size_t colon = what.find(": ");
      if (colon != std::string::npos) what.erase(0, colon + 2);
    }
    const std::string where = AtLineColumn(text_, position == 0 ? 0 : position - 1);
    // 1xx are syntax errors; 406 is a literal beyond the range of a double (valid JSON grammar,
    // but not a value we can represent).
    if (error.id == 406)
      return Fail(CurrentPointer(), "number out of range " + where + ": " + what);
    malformed_ = true;
    return Fail("", "malformed JSON " + where + ": " + what);
  }

  bool failed() const { return failed_; }
  bool malformed() const { return malformed_; }
  const std::string& error_pointer() const { return error_pointer_; }
  const std::string& error_reason() const { return error_reason_; }
  json& result() { return root_; }

 private:
  struct Frame {
    json* value;
    std::string key;  // current member (objects)
  };

  bool Fail(std::string pointer, std::string reason) {
    failed_ = true;
    error_pointer_ = std::move(pointer);
    error_reason_ = std::move(reason);
    return false;
  }

  json* Insert(json&& value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    json& parent = *stack_.back().value;
    if (parent.is_array()) {
      parent.push_back(std::move(value));
      return &parent.back();
    }
    json& slot = parent[stack_.back().key];
    slot = std::move(value);
    return &slot;
  }

  // Counts one more value; false (and the error) past kMaxJsonValues.
  bool Count() {
    if (++values_ <= kMaxJsonValues) return true;
    return Fail(CurrentPointer(),
                "more than " + std::to_string(kMaxJsonValues) + " JSON values in one document");
  }

  bool Add(json&& value) {
    if (!Count()) return false;
    Insert(std::move(value));
    return true;
  }

  bool Open(json&& container) {
    if (!Count()) return false;
    const std::size_t container_index = containers_seen_++;
    if (stack_.size() >= static_cast<std::size_t>(kMaxJsonDepth)) {
      const std::size_t offset = FindNthToken(text_, TokenKind::kContainer, container_index);
      // The pointer of the container that would be one level too deep.
      return Fail(CurrentPointer(), "JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                                        " levels " + AtLineColumn(text_, offset));
    }
    json* slot = Insert(std::move(container));
    stack_.push_back(Frame{slot, {}});
    return true;
  }

  bool Close() {
    stack_.pop_back();
    return true;
  }

  // Pointer of the innermost open container.
  std::string ContainerPointer() const {
    std::string pointer;
    for (std::size_t i = 0; i + 1 < stack_.size(); ++i) {
      const json& value = *stack_[i].value;
      pointer = value.is_array() ? AppendPointer(pointer, value.size() - 1)
                                 : AppendPointer(pointer, stack_[i].key);
    }
    return pointer;
  }

  // Pointer of the value about to be added.
  std::string CurrentPointer() const {
    if (stack_.empty()) return "";
    const json& value = *stack_.back().value;
    return value.is_array() ? AppendPointer(ContainerPointer(), value.size())
                            : AppendPointer(ContainerPointer(), stack_.back().key);
  }

  std::string_view text_;
  json root_;
  std::vector<Frame> stack_;
  std::size_t keys_seen_ = 0;
  std::size_t containers_seen_ = 0;
  std::size_t values_ = 0;
  bool failed_ = false;
  bool malformed_ = false;
  std::string error_pointer_;
  std::string error_reason_;
};

// Parses into `out`. kMalformed: the text is not JSON; kRefused: it is JSON that breaks a limit or
// repeats a key. `pointer` and `reason` describe the failure.
ParseStatus RunParser(std::string_view text, json& out, std::string& pointer, std::string& reason) {
  StrictDomBuilder builder(text);
  const bool ok = json::sax_parse(text, &builder, json::input_format_t::json, /*strict=*/true,
                                  /*ignore_comments=*/false);
  if (ok && !builder.failed()) {
    out = std::move(builder.result());
    return ParseStatus::kOk;
  }
  if (!builder.failed()) {
    reason = "malformed JSON";
    return ParseStatus::kMalformed;
  }
  pointer = builder.error_pointer();
  reason = builder.error_reason();
  return builder.malformed() ? ParseStatus::kMalformed : ParseStatus::kRefused;
}

// ---------------------------------------------------------------------------------------------
// Files

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string TooLarge(std::size_t max_bytes) {
  return "file is larger than " + std::to_string(max_bytes >> 20) + " MiB";
}

}  // namespace json_internal

using namespace json_internal;

FileText ReadFileText(const std::filesystem::path& path, std::size_t max_bytes) {
  FileText out;
  // Non-blocking, so that a FIFO without a writer cannot hang the open; refused below unless it is
  // a regular file (a FIFO, a device or a socket could block or never end).
  FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0) {
    out.error = ErrnoMessage(errno);
    out.cannot_open = true;
    return out;
  }
  struct stat info {};
  if (::fstat(fd.get(), &info) != 0) {
    out.error = ErrnoMessage(errno);
    out.cannot_open = true;
    return out;
  }
  if (S_ISDIR(info.st_mode)) {
    out.error = ErrnoMessage(EISDIR);
    out.cannot_open = true;
    return out;
  }
  if (!S_ISREG(info.st_mode)) {
    out.error = S_ISFIFO(info.st_mode)   ? "not a regular file (a FIFO or pipe)"
                : S_ISSOCK(info.st_mode) ? "not a regular file (a socket)"
                                         : "not a regular file (a device)";
    out.cannot_open = true;
    return out;
  }
  if (static_cast<std::uintmax_t>(info.st_size) > max_bytes) {
    out.error = TooLarge(max_bytes);
    return out;
  }
  // Read at most one byte past the limit, so growing files are bounded too.
  std::array<char, 65536> buffer{};
  for (;;) {
    const ssize_t count = ::read(fd.get(), buffer.data(), buffer.size());
    if (count < 0) {
      if (errno == EINTR) continue;
      out.error = "cannot read file: " + ErrnoMessage(errno);
      return out;
    }
    if (count == 0) break;
    out.text.append(buffer.data(), static_cast<std::size_t>(count));
    if (out.text.size() > max_bytes) {
      out.error = TooLarge(max_bytes);
      return out;
    }
  }
  return out;
}

// The escaping is nlohmann's (json_pointer: "~" -> "~0", "/" -> "~1"); the pointers built here are
// always well formed, so they are appended to as text rather than parsed back.
std::string EscapePointerToken(std::string_view token) {
  return (json::json_pointer() / std::string(token)).to_string().substr(1);
}

std::string AppendPointer(std::string_view pointer, std::string_view key) {
  return std::string(pointer) + "/" + EscapePointerToken(key);
}

std::string AppendPointer(std::string_view pointer, std::size_t index) {
  return std::string(pointer) + "/" + std::to_string(index);
}

json ParseJson(std::string_view text, const std::string& file) {
  // UTF-16 (a byte-order mark, or the NUL bytes of ASCII in UTF-16) would read as "invalid
  // literal": say what it is.
  const bool bom16 = text.size() >= 2 && ((text[0] == '\xff' && text[1] == '\xfe') ||
                                          (text[0] == '\xfe' && text[1] == '\xff'));
  if (bom16 || (text.size() >= 2 && (text[0] == '\0' || text[1] == '\0'))) {
    throw InputError(file, "",
                     "not UTF-8 text: the file looks like UTF-16 (save it as UTF-8 JSON)");
  }
  json value;
  std::string pointer;
  std::string reason;
  if (RunParser(text, value, pointer, reason) != ParseStatus::kOk) {
    throw InputError(file, pointer, reason);
  }
  return value;
}

json LoadJsonFile(const std::filesystem::path& path) {
  const FileText file = ReadFileText(path);
  if (file.cannot_open) throw InputError(path.string(), "", "cannot open file: " + file.error);
  if (!file.error.empty()) throw InputError(path.string(), "", file.error);
  return ParseJson(file.text, path.string());
}

std::string ReadUserFile(const std::filesystem::path& path, std::size_t max_bytes) {
  FileText file = ReadFileText(path, max_bytes);
  if (file.cannot_open) throw InputError(path.string(), "", "cannot open file: " + file.error);
  if (!file.error.empty()) throw InputError(path.string(), "", file.error);
  return std::move(file.text);
}

}  // namespace cranebench
