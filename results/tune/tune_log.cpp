#include "results/tune/tune_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <system_error>
#include <utility>

#include "core/error.hpp"
#include "results/output/atomic_file.hpp"
#include "scenarios/reader/json_text.hpp"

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

std::optional<double> OptionalFrom(const json& v) {
  return v.is_null() ? std::nullopt : std::optional<double>(v.get<double>());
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
  line["objective_s"] = s.objective_s;
  line["time_s"] = s.time_s;
  line["chattering_s"] = s.chattering_s;
  line["tracking_s"] = s.tracking_s;
  line["failure_s"] = s.failure_s;
  line["best_s"] = e.best_s;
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
  const auto fail = [&](const std::string& why) {
    return InputError(file, "", "line " + std::to_string(line) + ": " + why);
  };
  TuneEvaluation e;
  try {
    const json j = ParseJson(text, file);
    e.index = j.at("evaluation").get<std::size_t>();
    e.stage = j.at("stage").get<std::string>();
    for (const json& u : j.at("u")) {
      const auto v = ParseHexDouble(u.get<std::string>());
      if (!v) throw fail("'" + u.get<std::string>() + "' is not a hex float");
      e.u.push_back(*v);
    }
    e.gains = j.at("gains");
    TuneScore& s = e.score;
    s.objective_s = j.at("objective_s").get<double>();
    s.time_s = j.at("time_s").get<double>();
    s.chattering_s = j.at("chattering_s").get<double>();
    s.tracking_s = j.at("tracking_s").get<double>();
    s.failure_s = j.at("failure_s").get<double>();
    e.best_s = j.at("best_s").get<double>();
    for (const json& run : j.at("runs")) {
      TuneRunScore r;
      r.scenario = run.at("scenario").get<std::string>();
      r.status = run.at("status").get<std::string>();
      r.reason = run.at("reason").is_null() ? "" : run.at("reason").get<std::string>();
      for (const json& t : run.at("t_red_s")) r.t_red_s.push_back(OptionalFrom(t));
      r.chattering_N_per_s = OptionalFrom(run.at("chattering_N_per_s"));
      r.tracking_error_m = OptionalFrom(run.at("tracking_error_m"));
      r.max_abs_u_N = OptionalFrom(run.at("max_abs_u_N"));
      s.runs.push_back(std::move(r));
    }
  } catch (const InputError& error) {
    if (error.reason().rfind("line ", 0) == 0) throw;
    throw fail("not a tune log line: " + error.reason());
  } catch (const json::exception& error) {
    throw fail("not a tune log line: " + std::string(error.what()));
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
      if (current != header) {
        throw InputError(
            file_.string(), "",
            "this log was written for another tune file or cranebench version (its first line: " +
                current.substr(0, 300) + "; this tune's: " + header.substr(0, 300) +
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
