#include "harness/tune/tune_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <system_error>
#include <utility>

#include "core/error.hpp"
#include "json/json_text.hpp"
#include "output/atomic_file.hpp"

namespace cranebench {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

constexpr int kLogFormat = 1;
// A log of a million evaluations of a few training runs stays well below this.
constexpr std::size_t kMaxLogBytes = std::size_t{4} << 30;

ordered_json Optional(const std::optional<double>& v) {
  return v ? ordered_json(*v) : ordered_json(nullptr);
}

// A score: a number, or for a non-finite one (a limit so small or a weight so large that a
// penalty overflows) the text "inf", "-inf" or "nan", which JSON numbers cannot hold.
ordered_json ScoreNumber(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
}

// The members of one line, each read with its type checked: an error names the line and the
// JSON pointer of the value, "line 7: /u/0: expected a hex float string, got number 0.5".
class LineFields {
 public:
  LineFields(const std::string& file, std::size_t line) : file_(file), line_(line) {}

  InputError Fail(const std::string& pointer, const std::string& why) const {
    return InputError(
        file_, "",
        "line " + std::to_string(line_) + ": " + (pointer.empty() ? "/" : pointer) + ": " + why);
  }

  const json& Member(const json& object, const std::string& pointer, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) throw Fail(AppendPointer(pointer, key), "missing");
    return *it;
  }

  const json& Typed(const json& object, const std::string& pointer, const char* key,
                    json::value_t type, const char* expected) const {
    const json& v = Member(object, pointer, key);
    const bool number = type == json::value_t::number_float;
    if (number ? !v.is_number() : v.type() != type) {
      throw Fail(AppendPointer(pointer, key),
                 std::string("expected ") + expected + ", got " + Shown(v));
    }
    return v;
  }

  std::string String(const json& object, const std::string& pointer, const char* key) const {
    return Typed(object, pointer, key, json::value_t::string, "a string").get<std::string>();
  }

  std::size_t Index(const json& object, const std::string& pointer, const char* key) const {
    const json& v = Member(object, pointer, key);
    if (!v.is_number_unsigned()) {
      throw Fail(AppendPointer(pointer, key), "expected a positive integer, got " + Shown(v));
    }
    return v.get<std::size_t>();
  }

  // A number, or one of ScoreNumber's texts.
  double Score(const json& object, const std::string& pointer, const char* key) const {
    const json& v = Member(object, pointer, key);
    if (v.is_number()) return v.get<double>();
    if (v.is_string()) {
      const std::string& text = v.get_ref<const std::string&>();
      if (text == "inf") return std::numeric_limits<double>::infinity();
      if (text == "-inf") return -std::numeric_limits<double>::infinity();
      if (text == "nan") return std::numeric_limits<double>::quiet_NaN();
    }
    throw Fail(AppendPointer(pointer, key),
               "expected a number (or \"inf\", \"-inf\", \"nan\"), got " + Shown(v));
  }

  std::optional<double> Optional(const json& object, const std::string& pointer,
                                 const char* key) const {
    const json& v = Member(object, pointer, key);
    if (v.is_null()) return std::nullopt;
    return OptionalNumber(v, AppendPointer(pointer, key));
  }

  std::optional<double> OptionalNumber(const json& v, const std::string& pointer) const {
    if (v.is_null()) return std::nullopt;
    if (!v.is_number()) throw Fail(pointer, "expected a number or null, got " + Shown(v));
    return v.get<double>();
  }

  static std::string Shown(const json& v) {
    const std::string text = v.dump(-1, ' ', true, json::error_handler_t::replace);
    return std::string(v.type_name()) + " " +
           (text.size() > 60 ? text.substr(0, 60) + "..." : text);
  }

 private:
  const std::string& file_;
  std::size_t line_;
};

constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

// `text` with every byte outside printable ASCII written as \xHH, so a message shows what differs
// (a carriage return, a non-breaking space).
std::string Visible(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) {
      out += c;
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02X", byte);
      out += hex;
    }
  }
  return out;
}

std::string ErrnoText(int error_number) {
  return std::generic_category().message(error_number);
}

}  // namespace

std::string HexDouble(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", value);
  return buffer;
}

std::optional<double> ParseHexDouble(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || HexDouble(v) != text) return std::nullopt;
  return v;
}

std::string TuneLogHeader(const TuneDefinition& tune) {
  ordered_json h;
  h["cranebench_tune_log"] = kLogFormat;
  h["version"] = CRANEBENCH_VERSION;
  h["tune_hash"] = tune.hash;
  h["law"] = ControlLawName(tune.law);
  h["parameters"] = ordered_json::array();
  for (const TuneParameter& p : tune.parameters) h["parameters"].push_back(p.name);
  h["budget_evaluations"] = tune.evaluations;
  return h.dump();
}

std::string TuneLogLine(const TuneEvaluation& e) {
  ordered_json line;
  line["evaluation"] = e.index;
  line["stage"] = e.stage;
  line["u"] = ordered_json::array();
  for (const double u : e.u) line["u"].push_back(HexDouble(u));
  line["gains"] = ordered_json::parse(e.gains.dump());
  const TuneScore& s = e.score;
  line["objective_s"] = ScoreNumber(s.objective_s);
  line["time_s"] = ScoreNumber(s.time_s);
  line["chattering_s"] = ScoreNumber(s.chattering_s);
  line["tracking_s"] = ScoreNumber(s.tracking_s);
  line["failure_s"] = ScoreNumber(s.failure_s);
  line["best_s"] = ScoreNumber(e.best_s);
  line["runs"] = ordered_json::array();
  for (const TuneRunScore& r : s.runs) {
    ordered_json run;
    run["scenario"] = r.scenario;
    run["status"] = r.status;
    run["reason"] = r.reason.empty() ? ordered_json(nullptr) : ordered_json(r.reason);
    run["t_red_s"] = ordered_json::array();
    for (const auto& t : r.t_red_s) run["t_red_s"].push_back(Optional(t));
    run["chattering_N_per_s"] = Optional(r.chattering_N_per_s);
    run["tracking_error_m"] = Optional(r.tracking_error_m);
    run["max_abs_u_N"] = Optional(r.max_abs_u_N);
    line["runs"].push_back(std::move(run));
  }
  return line.dump();
}

TuneEvaluation ParseTuneLogLine(const std::string& text, const std::string& file,
                                std::size_t line) {
  const LineFields f(file, line);
  json j;
  try {
    j = ParseJson(text, file);
  } catch (const InputError& error) {
    throw InputError(file, "",
                     "line " + std::to_string(line) + ": not a tune log line: " + error.reason());
  }
  if (!j.is_object()) throw f.Fail("", "expected an object, got " + LineFields::Shown(j));
  TuneEvaluation e;
  e.index = f.Index(j, "", "evaluation");
  e.stage = f.String(j, "", "stage");
  const json& u = f.Typed(j, "", "u", json::value_t::array, "an array");
  for (std::size_t i = 0; i < u.size(); ++i) {
    const std::string pointer = AppendPointer("/u", i);
    const auto v = u[i].is_string() ? ParseHexDouble(u[i].get<std::string>()) : std::nullopt;
    if (!v) {
      throw f.Fail(pointer,
                   "expected the point as a C99 hex float string (\"0x1.8p-1\", as "
                   "written), got " +
                       LineFields::Shown(u[i]));
    }
    e.u.push_back(*v);
  }
  e.gains = f.Typed(j, "", "gains", json::value_t::object, "an object");
  TuneScore& s = e.score;
  s.objective_s = f.Score(j, "", "objective_s");
  s.time_s = f.Score(j, "", "time_s");
  s.chattering_s = f.Score(j, "", "chattering_s");
  s.tracking_s = f.Score(j, "", "tracking_s");
  s.failure_s = f.Score(j, "", "failure_s");
  e.best_s = f.Score(j, "", "best_s");
  const json& runs = f.Typed(j, "", "runs", json::value_t::array, "an array");
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const std::string pointer = AppendPointer("/runs", k);
    const json& run = runs[k];
    if (!run.is_object())
      throw f.Fail(pointer, "expected an object, got " + LineFields::Shown(run));
    TuneRunScore r;
    r.scenario = f.String(run, pointer, "scenario");
    r.status = f.String(run, pointer, "status");
    const json& reason = f.Member(run, pointer, "reason");
    if (!reason.is_null() && !reason.is_string()) {
      throw f.Fail(AppendPointer(pointer, "reason"),
                   "expected a string or null, got " + LineFields::Shown(reason));
    }
    r.reason = reason.is_null() ? "" : reason.get<std::string>();
    const json& t_red = f.Typed(run, pointer, "t_red_s", json::value_t::array, "an array");
    for (std::size_t i = 0; i < t_red.size(); ++i) {
      r.t_red_s.push_back(
          f.OptionalNumber(t_red[i], AppendPointer(AppendPointer(pointer, "t_red_s"), i)));
    }
    r.chattering_N_per_s = f.Optional(run, pointer, "chattering_N_per_s");
    r.tracking_error_m = f.Optional(run, pointer, "tracking_error_m");
    r.max_abs_u_N = f.Optional(run, pointer, "max_abs_u_N");
    s.runs.push_back(std::move(r));
  }
  return e;
}

TuneLog::TuneLog(fs::path file, const std::string& header) : file_(std::move(file)) {
  std::error_code ec;
  // The log is appended to and may be cut short: never through a link planted in a shared --out
  // (it would write into the file the link names).
  if (fs::is_symlink(fs::symlink_status(file_, ec))) {
    throw OutputError("cannot open output file '" + file_.string() +
                      "': it is a symbolic link, not a tune log of cranebench: remove it");
  }
  std::string text;
  if (fs::exists(file_, ec)) text = ReadUserFile(file_, kMaxLogBytes);
  // Complete lines only: a last line without its newline was cut short by a crash.
  const std::size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  dropped_torn_line_ = complete < text.size();
  std::size_t line = 0, begin = 0;
  while (begin < complete) {
    const std::size_t end = text.find('\n', begin);
    const std::string current = text.substr(begin, end - begin);
    ++line;
    if (line == 1) {
      if (current.rfind(kUtf8Bom, 0) == 0) {
        // An editor's mark, invisible when the line is quoted: name it.
        throw InputError(file_.string(), "",
                         "line 1: starts with a UTF-8 byte-order mark (bytes EF BB BF), which a "
                         "tune log never holds (was it saved by an editor?): remove it, or delete "
                         "the log to start over");
      }
      if (current != header) {
        throw InputError(
            file_.string(), "",
            "line 1: this log was written for another tune file or cranebench version (its first "
            "line: " +
                Visible(current.substr(0, 300)) + "; this tune's: " + header.substr(0, 300) +
                "): use another --out, or delete the log to start over");
      }
    } else {
      TuneEvaluation e = ParseTuneLogLine(current, file_.string(), line);
      if (e.index != earlier_.size() + 1) {
        throw InputError(file_.string(), "",
                         "line " + std::to_string(line) + ": evaluation " +
                             std::to_string(e.index) + " where " +
                             std::to_string(earlier_.size() + 1) + " belongs");
      }
      earlier_.push_back(std::move(e));
    }
    begin = end + 1;
  }
  do {
    fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC | O_NOFOLLOW, 0666);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) {
    throw OutputError("cannot open output file '" + file_.string() + "': " + ErrnoText(errno));
  }
  if (complete < text.size() && ::ftruncate(fd_, static_cast<off_t>(complete)) != 0) {
    const int error_number = errno;
    ::close(fd_);
    throw OutputError("cannot cut the torn last line of '" + file_.string() +
                      "': " + ErrnoText(error_number));
  }
  if (complete == 0) Append(header);
}

TuneLog::~TuneLog() {
  if (fd_ >= 0) ::close(fd_);
}

void TuneLog::Append(const std::string& line) {
  if (const int error_number = WriteAll(fd_, line + "\n"); error_number != 0) {
    throw OutputError("cannot write output file '" + file_.string() +
                      "': " + ErrnoText(error_number));
  }
  if (::fdatasync(fd_) != 0 && errno != EINVAL) {
    throw OutputError("cannot write output file '" + file_.string() +
                      "': fdatasync: " + ErrnoText(errno));
  }
}

}  // namespace cranebench
