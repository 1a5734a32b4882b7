#include "harness/batch/isolated_run.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <optional>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <utility>

#include "core/clock.hpp"
#include "core/format.hpp"

namespace cranebench {
namespace {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------
// The message. Sizes and counts are 8 bytes, a double its 8 bytes, an optional a flag byte and 8
// bytes, a string its size and its bytes.

constexpr unsigned char kMagic[8] = {'c', 'b', 'r', 'u', 'n', '0', '0', '1'};
constexpr std::size_t kHeaderBytes = sizeof kMagic + sizeof(std::uint64_t);

// SolverStats goes as its bytes: every member is a long or a double, for which any bytes are a
// value, so even a corrupt message cannot make one the parent cannot use.
static_assert(std::is_trivially_copyable_v<SolverStats>);

class MessageWriter {
 public:
  MessageWriter() { out_.resize(kHeaderBytes); }

  void Bytes(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    out_.insert(out_.end(), b, b + n);
  }
  template <typename T>
  void Raw(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    Bytes(&value, sizeof value);
  }
  void Size(std::size_t n) { Raw(static_cast<std::uint64_t>(n)); }
  void String(const std::string& s) {
    Size(s.size());
    Bytes(s.data(), s.size());
  }
  void Number(double v) { Raw(v); }
  void Number(const std::optional<double>& v) {
    Raw(static_cast<std::uint8_t>(v.has_value()));
    Raw(v.value_or(0.0));
  }

  std::vector<unsigned char> Finish() && {
    std::memcpy(out_.data(), kMagic, sizeof kMagic);
    const std::uint64_t payload = out_.size() - kHeaderBytes;
    std::memcpy(out_.data() + sizeof kMagic, &payload, sizeof payload);
    return std::move(out_);
  }

 private:
  std::vector<unsigned char> out_;
};

// Reads what MessageWriter wrote. The first read past the end or of an impossible value fails the
// reader (every later read returns zeros), so the decoder checks ok() where a value bounds work.
class MessageReader {
 public:
  explicit MessageReader(std::span<const unsigned char> bytes) : bytes_(bytes) {}

  bool ok() const { return ok_; }
  bool at_end() const { return pos_ == bytes_.size(); }
  const char* problem() const { return problem_; }

  void Bytes(void* data, std::size_t n) {
    if (!ok_ || n > bytes_.size() - pos_) return Fail("it ends inside a value");
    std::memcpy(data, bytes_.data() + pos_, n);
    pos_ += n;
  }
  template <typename T>
  T Raw() {
    T value{};
    Bytes(&value, sizeof value);
    return ok_ ? value : T{};
  }
  // A count of items of at least `item_bytes` each: never more than the bytes left could hold, so
  // a corrupt count cannot make the parent allocate without bound.
  std::size_t Count(std::size_t item_bytes) {
    const auto n = Raw<std::uint64_t>();
    if (n > (bytes_.size() - pos_) / std::max<std::size_t>(item_bytes, 1)) {
      Fail("a count beyond its bytes");
      return 0;
    }
    return static_cast<std::size_t>(n);
  }
  std::string String() {
    std::string s(Count(1), '\0');
    Bytes(s.data(), s.size());
    return s;
  }
  void Number(double* v) { *v = Raw<double>(); }
  void Number(std::optional<double>* v) {
    const auto engaged = Raw<std::uint8_t>();
    const auto value = Raw<double>();
    if (engaged > 1) return Fail("an optional value's flag is neither 0 nor 1");
    *v = engaged ? std::optional<double>(value) : std::nullopt;
  }
  void Fail(const char* problem) {
    if (ok_) problem_ = problem;
    ok_ = false;
  }

 private:
  std::span<const unsigned char> bytes_;
  std::size_t pos_ = 0;
  bool ok_ = true;
  const char* problem_ = "";
};

void WriteMetrics(MessageWriter& w, const RunMetrics& m) {
  w.Size(m.windows.size());
  VisitMetrics(m, [&](const std::string&, const auto& member) { w.Number(member); });
}

void ReadMetrics(MessageReader& r, RunMetrics* m) {
  m->windows.resize(r.Count(sizeof(double)));
  VisitMetrics(*m, [&](const std::string&, auto& member) { r.Number(&member); });
}

void WriteTrace(MessageWriter& w, const EncodedRun& trace) {
  w.String(trace.error);
  w.Number(trace.cpu_s);
  w.Size(trace.datasets.size());
  for (const EncodedDataset& d : trace.datasets) {
    w.Size(d.rows());
    w.Size(d.cols());
    w.Raw(static_cast<std::uint8_t>(d.as_vector()));
    w.Size(d.chunks().size());
    for (const std::vector<unsigned char>& chunk : d.chunks()) {
      w.Size(chunk.size());
      w.Bytes(chunk.data(), chunk.size());
    }
  }
}

// Throws std::invalid_argument (EncodedDataset::FromChunks) for parts that make no dataset.
void ReadTrace(MessageReader& r, EncodedRun* trace) {
  trace->error = r.String();
  r.Number(&trace->cpu_s);
  const std::size_t datasets = r.Count(3 * sizeof(std::uint64_t) + 1);  // rows, cols, flag, chunks
  for (std::size_t k = 0; k < datasets && r.ok(); ++k) {
    const auto rows = r.Raw<std::uint64_t>();
    const auto cols = r.Raw<std::uint64_t>();
    const auto as_vector = r.Raw<std::uint8_t>();
    std::vector<std::vector<unsigned char>> chunks(r.Count(sizeof(std::uint64_t)));
    for (std::vector<unsigned char>& chunk : chunks) {
      chunk.resize(r.Count(1));
      r.Bytes(chunk.data(), chunk.size());
    }
    if (as_vector > 1) r.Fail("a dataset's vector flag is neither 0 nor 1");
    if (!r.ok()) return;
    trace->datasets.push_back(
        EncodedDataset::FromChunks(rows, cols, as_vector == 1, std::move(chunks)));
  }
}

// ---------------------------------------------------------------------------------------------
// The worker process.

// Exit statuses of a worker that could not send its result (reported as "exited with status N").
constexpr int kWorkerCannotWrite = 120;
constexpr int kWorkerCannotEncode = 121;
constexpr int kWorkerOrphaned = 122;

bool WriteAll(int fd, const std::vector<unsigned char>& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// The child, right after fork(): it runs the run, sends it and ends, whatever happens.
[[noreturn]] void RunWorker(const RunSpec& run, const RunnerSettings& settings,
                            RunProgress* progress, int write_fd, pid_t parent) {
  // Dies with the parent (a SIGKILL of the batch must not leave runs going), and not at all when
  // the parent died before this line.
  (void)::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(kWorkerOrphaned);
  // Every inherited descriptor but stdin, stdout, stderr and the pipe is closed: the other
  // workers' pipes (their parent waits for the end of file), the output files and the folder
  // locks are none of this process's business.
  constexpr int kPipeFd = 3;
  if (write_fd != kPipeFd) {
    if (::dup2(write_fd, kPipeFd) < 0) ::_exit(kWorkerCannotWrite);
  }
  if (::close_range(kPipeFd + 1, ~0U, 0) != 0) {
    for (long fd = kPipeFd + 1, end = ::sysconf(_SC_OPEN_MAX); fd < end; ++fd) {
      ::close(static_cast<int>(fd));
    }
  }
  // A crash kills the worker with its own signal, which the parent reports: not a handler the
  // process installed (a sanitizer's SEGV handler would turn every crash into its report and an
  // abort).
  for (const int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::signal(signal, SIG_DFL);
  RunnerSettings in_child = settings;
  in_child.isolate = false;
  in_child.in_process = true;
  in_child.run_timeout_s = 0.0;
  in_child.progress = progress;
  try {
    const FinishedRun finished = SimulateRun(run, in_child);
    if (!WriteAll(kPipeFd, EncodeFinishedRun(finished))) ::_exit(kWorkerCannotWrite);
  } catch (...) {
    ::_exit(kWorkerCannotEncode);  // SimulateRun returns its failures: only the message can throw
  }
  ::_exit(0);
}

// ---------------------------------------------------------------------------------------------
// The parent.

// A descriptor, closed with the object.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { Close(); }
  int get() const { return fd_; }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

// The page the child keeps its RunProgress in.
class SharedProgress {
 public:
  SharedProgress() {
    void* page = ::mmap(nullptr, sizeof(RunProgress), PROT_READ | PROT_WRITE,
                        MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (page != MAP_FAILED) progress_ = new (page) RunProgress;
  }
  SharedProgress(const SharedProgress&) = delete;
  SharedProgress& operator=(const SharedProgress&) = delete;
  ~SharedProgress() {
    if (progress_ != nullptr) ::munmap(progress_, sizeof(RunProgress));
  }
  RunProgress* get() const { return progress_; }

 private:
  RunProgress* progress_ = nullptr;
};

enum class Ending { kExited, kTimedOut, kCancelled, kTooLarge };

struct WorkerEnd {
  Ending ending = Ending::kExited;
  int status = 0;  // waitpid's
  std::vector<unsigned char> message;
};

// The longest message a run can send: its encoded trace is at most its decimated trace (a stored
// block costs 5 bytes per 64 KiB) and the rest is small. A longer one is not a run's: the child
// is killed rather than read without bound.
std::size_t MessageLimit(const RunSpec& run, const RunnerSettings& settings) {
  const std::size_t estimate =
      EstimatedRunBytes(RunSamples(*run.scenario), settings.trace_every, LawOf(run.law).adaptive);
  return 2 * estimate + (std::size_t{16} << 20);
}

// Reads the child's message until the end of file and reaps it; kills it (SIGKILL) at the
// deadline, when the cancel flag rises or when it sends more than `limit` bytes.
WorkerEnd AwaitWorker(pid_t pid, int fd, std::optional<Clock::time_point> deadline,
                      const std::atomic<bool>* cancel, std::size_t limit) {
  WorkerEnd end;
  bool killed = false;
  const auto kill_for = [&](Ending why) {
    ::kill(pid, SIGKILL);
    end.ending = why;
    killed = true;
  };
  // Polled every 50 ms at most: a signal handler cannot wake this thread.
  const auto wait_ms = [&]() -> int {
    if (cancel != nullptr && cancel->load()) {
      kill_for(Ending::kCancelled);
      return -1;
    }
    if (!deadline) return 50;
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(*deadline - Clock::now());
    if (left.count() <= 0) {
      kill_for(Ending::kTimedOut);
      return -1;
    }
    return static_cast<int>(std::min<long long>(left.count(), 50));
  };
  constexpr std::size_t kReadBytes = 64 * 1024;
  while (true) {
    const int timeout_ms = wait_ms();
    if (timeout_ms < 0) break;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready == 0 || (ready < 0 && errno == EINTR)) continue;
    if (ready < 0) break;  // cannot happen for a valid descriptor; the wait below decides
    const std::size_t have = end.message.size();
    end.message.resize(have + kReadBytes);
    const ssize_t n = ::read(fd, end.message.data() + have, kReadBytes);
    end.message.resize(have + static_cast<std::size_t>(std::max<ssize_t>(n, 0)));
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) break;  // the end of file: the child closed its end, most likely by ending
    if (end.message.size() > limit) {
      kill_for(Ending::kTooLarge);
      break;
    }
  }
  // Reaped with the same deadline: a child that closed its pipe and went on is still killed.
  auto pause = std::chrono::microseconds(50);
  while (true) {
    const pid_t waited = ::waitpid(pid, &end.status, killed ? 0 : WNOHANG);
    if (waited == pid) break;
    if (waited < 0 && errno != EINTR) break;  // ECHILD: reaped elsewhere; nothing to report
    if (waited == 0) {
      if (wait_ms() < 0) continue;
      std::this_thread::sleep_for(pause);
      pause = std::min(2 * pause, std::chrono::microseconds(10000));
    }
  }
  return end;
}

std::string SignalText(int signal) {
  const char* abbreviation = ::sigabbrev_np(signal);
  return std::to_string(signal) + (abbreviation ? std::string(" (SIG") + abbreviation + ")" : "");
}

// A run that ended without a result of its own: cancelled, or failed at its last sample with what
// a run without samples records (metrics windows without values, empty traces).
FinishedRun EndedWithout(const RunSpec& run, const RunnerSettings& settings, RunStatus status,
                         const std::string& reason, const RunProgress* progress,
                         double wall_time_s) {
  FinishedRun r;
  r.summary.scenario = run.scenario->name;
  r.summary.controller = std::string(ControlLawName(run.law));
  r.summary.gains = run.gains->name;
  RunOutcome& o = r.summary.outcome;
  o.status = status;
  o.reason = reason;
  o.failure_time_s = progress ? progress->last_time_s.load() : 0.0;
  o.samples = progress ? progress->samples.load() : 0;
  o.wall_time_s = wall_time_s;
  if (status == RunStatus::kCancelled) return r;  // never written
  RunRecorder nothing(settings.trace_every, 0, LawOf(run.law).adaptive, run.law);
  try {
    r.summary.metrics = nothing.ComputeMetrics(run.scenario->window_starts_s, o.failure_time_s);
  } catch (const std::exception&) {
    r.summary.metrics = RunMetrics{};
  }
  if (settings.trace_every > 0) r.trace = EncodeTrace(nothing.TakeTrace());
  return r;
}

}  // namespace

std::vector<unsigned char> EncodeFinishedRun(const FinishedRun& run) {
  MessageWriter w;
  const RunSummary& s = run.summary;
  w.String(s.scenario);
  w.String(s.controller);
  w.String(s.gains);
  const RunOutcome& o = s.outcome;
  w.Raw(static_cast<std::uint8_t>(o.status));
  w.String(o.reason);
  w.Number(o.failure_time_s);
  w.Raw(o.samples);
  w.Raw(o.solver);
  w.Number(o.wall_time_s);
  WriteMetrics(w, s.metrics);
  WriteTrace(w, run.trace);
  return std::move(w).Finish();
}

bool DecodeFinishedRun(std::span<const unsigned char> message, FinishedRun* run,
                       std::string* error) {
  if (message.empty()) {
    *error = "sent no result";
    return false;
  }
  std::uint64_t payload = 0;
  if (message.size() >= kHeaderBytes) std::memcpy(&payload, message.data() + sizeof kMagic, 8);
  if (std::memcmp(message.data(), kMagic, std::min(message.size(), sizeof kMagic)) != 0) {
    *error = "sent a malformed result (no header)";
    return false;
  }
  if (message.size() < kHeaderBytes || message.size() - kHeaderBytes < payload) {
    *error = "sent a truncated result (" + std::to_string(message.size()) + " of " +
             (message.size() < kHeaderBytes ? "at least " + std::to_string(kHeaderBytes)
                                            : std::to_string(kHeaderBytes + payload)) +
             " bytes)";
    return false;
  }
  if (message.size() - kHeaderBytes > payload) {
    *error = "sent a malformed result (" + std::to_string(message.size()) + " bytes, " +
             std::to_string(kHeaderBytes + payload) + " announced)";
    return false;
  }
  MessageReader r(message.subspan(kHeaderBytes));
  FinishedRun f;
  RunSummary& s = f.summary;
  s.scenario = r.String();
  s.controller = r.String();
  s.gains = r.String();
  RunOutcome& o = s.outcome;
  const auto status = r.Raw<std::uint8_t>();
  if (status > static_cast<std::uint8_t>(RunStatus::kCancelled)) r.Fail("an unknown run status");
  o.status = static_cast<RunStatus>(std::min<std::uint8_t>(status, 2));
  o.reason = r.String();
  r.Number(&o.failure_time_s);
  o.samples = r.Raw<long>();
  o.solver = r.Raw<SolverStats>();
  r.Number(&o.wall_time_s);
  ReadMetrics(r, &s.metrics);
  try {
    ReadTrace(r, &f.trace);
  } catch (const std::invalid_argument& e) {
    *error = std::string("sent a malformed result (a trace dataset: ") + e.what() + ")";
    return false;
  }
  if (r.ok() && !r.at_end()) r.Fail("bytes after the run");
  if (!r.ok()) {
    *error = std::string("sent a malformed result (") + r.problem() + ")";
    return false;
  }
  *run = std::move(f);
  return true;
}

FinishedRun SimulateRunIsolated(const RunSpec& run, const RunnerSettings& settings) {
  const Clock::time_point start = Clock::now();
  std::optional<Clock::time_point> deadline;
  if (settings.run_timeout_s > 0.0) {
    deadline = start + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(settings.run_timeout_s));
  }
  const SharedProgress page;
  int fds[2];
  const auto cannot_start = [&](const char* what) {
    return EndedWithout(run, settings, RunStatus::kFailed,
                        std::string("internal error: cannot start a worker process: ") + what +
                            ": " + std::strerror(errno),
                        nullptr, SecondsSince(start));
  };
  if (page.get() == nullptr) return cannot_start("mmap");
  if (::pipe2(fds, O_CLOEXEC) != 0) return cannot_start("pipe");
  Fd read_end(fds[0]), write_end(fds[1]);
  const pid_t parent = ::getpid();
  // What the worker would otherwise make under a lock another thread may hold at the fork: the
  // trace layout of a loaded law (sim/run_recorder.cpp).
  (void)TraceDatasetsOf(run.law);
  const pid_t pid = ::fork();
  if (pid < 0) return cannot_start("fork");
  if (pid == 0) RunWorker(run, settings, page.get(), write_end.get(), parent);
  write_end.Close();  // so that the child's end is the last: its exit is the end of file

  WorkerEnd end =
      AwaitWorker(pid, read_end.get(), deadline, settings.cancel, MessageLimit(run, settings));
  const double wall_s = SecondsSince(start);
  const std::string at = "t = " + FormatNumber(page.get()->last_time_s.load()) + " s";
  const auto failed = [&](const std::string& reason) {
    return EndedWithout(run, settings, RunStatus::kFailed, reason, page.get(), wall_s);
  };
  const bool cancelled = settings.cancel != nullptr && settings.cancel->load();
  if (end.ending == Ending::kTimedOut) {
    return failed("run timed out after " + FormatNumber(settings.run_timeout_s) + " s (at " + at +
                  ") (--run-timeout)");
  }
  if (end.ending == Ending::kTooLarge) {
    return failed("worker process sent a malformed result (more than " +
                  std::to_string(MessageLimit(run, settings)) + " bytes) at " + at);
  }
  FinishedRun finished;
  std::string problem;
  const bool exited_ok = WIFEXITED(end.status) && WEXITSTATUS(end.status) == 0;
  if (end.ending == Ending::kExited && exited_ok &&
      DecodeFinishedRun(end.message, &finished, &problem)) {
    return finished;
  }
  // No result of its own: a run the cancel flag stopped is cancelled, whatever ended its process
  // (Ctrl-C reaches the workers too).
  if (end.ending == Ending::kCancelled || cancelled) {
    return EndedWithout(run, settings, RunStatus::kCancelled, "cancelled", page.get(), wall_s);
  }
  if (WIFSIGNALED(end.status)) {
    return failed("worker process killed by signal " + SignalText(WTERMSIG(end.status)) + " at " +
                  at);
  }
  if (WIFEXITED(end.status) && WEXITSTATUS(end.status) != 0) {
    return failed("worker process exited with status " + std::to_string(WEXITSTATUS(end.status)) +
                  " at " + at);
  }
  return failed("worker process " + problem + " at " + at);
}

}  // namespace cranebench
