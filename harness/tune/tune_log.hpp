// The log of a tune: `<out>/tune-log.jsonl`, JSON Lines, one line per evaluation, appended (and
// fdatasync'd) as each evaluation finishes, so that an interrupted tune keeps every finished
// evaluation and the same command resumes from it.
//
//   line 1:  {"cranebench_tune_log": 1, "version": "0.1.0", "tune_hash": "<16 hex>", "law": ...,
//             "parameters": ["k_smc_N/0", ...], "budget_evaluations": 300}
//   line n+1 (evaluation n, from 1):
//            {"evaluation": n, "stage": "start" | "global" | "local",
//             "u": ["0x1.8p-1", ...],            the point on the unit cube, as C99 hex floats
//             "gains": {"k_smc_N": [..], ...},   the gain-set patch of that point
//             "objective_s": .., "time_s": .., "chattering_s": .., "tracking_s": .., "failure_s":
//             .., "best_s": ..,                      the best objective up to this evaluation
//             "runs": [{"scenario", "status", "reason", "t_red_s": [..], "chattering_N_per_s",
//                       "tracking_error_m", "max_abs_u_N"}]}
//
// Everything in it is deterministic (no wall times): the same tune file gives the same bytes
// whatever --jobs is, and a resumed tune the bytes of an uninterrupted one. Numbers are written
// as nlohmann::json writes doubles (the shortest text that reads back to the same double), the
// point also as hex floats, so a resumed tune compares the point NLopt asks for bit for bit. A
// non-finite objective or term (an overflowing penalty) is written as the string "inf" ("-inf",
// "nan"), which JSON numbers cannot hold, and read back as that value. Reading checks every
// member's type and names the line and the member's pointer ("line 7: /u/0: expected the point as
// a C99 hex float string ..."); the replay (tune.hpp) checks that the rest of a line follows from
// its point and its runs.
//
// A line is written with one write(2) of the line and its newline; a crash can still leave a last
// line without its newline (a torn line): reading drops it, and the file is cut back to the last
// complete line before anything is appended.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/tune/objective.hpp"

namespace cranebench {

struct TuneEvaluation {
  std::size_t index = 0;  // 1-based
  std::string stage;      // "start", "global", "local"
  std::vector<double> u;  // the point on the unit cube
  nlohmann::json gains;   // TuneGainPatch of the point
  TuneScore score;
  double best_s = 0.0;  // the best objective of evaluations 1..index
};

// The first line for `tune` (without its newline).
std::string TuneLogHeader(const TuneDefinition& tune);

// One line (without its newline), and back. Parsing throws InputError(file, "", "line L: ...").
std::string TuneLogLine(const TuneEvaluation& evaluation);
TuneEvaluation ParseTuneLogLine(const std::string& text, const std::string& file, std::size_t line);

// "0x1.999999999999ap-4": the C99 hex text of a double, exact; and back (nullopt if malformed).
std::string HexDouble(double value);
std::optional<double> ParseHexDouble(const std::string& text);

// The log file of an output folder, open for appending. Opening reads what an earlier invocation
// left: a log whose header is not `header` (another tune file, or another cranebench version) is
// refused (InputError naming the file and both hashes); a torn last line is dropped (and the file
// cut back); a malformed complete line is refused (InputError naming the file and the line).
class TuneLog {
 public:
  TuneLog(std::filesystem::path file, const std::string& header);
  ~TuneLog();
  TuneLog(const TuneLog&) = delete;
  TuneLog& operator=(const TuneLog&) = delete;

  const std::filesystem::path& file() const { return file_; }
  // The evaluations read back when the log was opened, in order (index 1, 2, ...).
  const std::vector<TuneEvaluation>& earlier() const { return earlier_; }
  bool dropped_torn_line() const { return dropped_torn_line_; }

  // Appends one line and syncs it to disk. Throws OutputError naming the file.
  void Append(const std::string& line);

 private:
  std::filesystem::path file_;
  int fd_ = -1;
  std::vector<TuneEvaluation> earlier_;
  bool dropped_torn_line_ = false;
};

}  // namespace cranebench
