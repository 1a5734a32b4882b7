// One run in a worker process of its own (`--isolate`, `--run-timeout`): a run that segfaults,
// aborts, exits or loops forever fails alone, as data, and the batch goes on. For every law,
// built-in ones included, so that it only has to be switched on for the plugin laws.
//
// The worker is a fork() of the process on the worker thread that would have run it: the child
// runs the same SimulateRun (metrics and trace encoding included), writes the FinishedRun to a pipe
// as raw bytes (EncodeFinishedRun: every double as its 8 bytes, so the result is bit for bit that
// of the run in process) and _exit(0)s: it never returns into the caller's code, runs no atexit
// handler or destructor and never touches HDF5 or an output file (it closes every inherited
// descriptor but its pipe and stderr). The parent reads the message (poll, with the deadline and
// the cancel flag), waitpid()s and rebuilds the FinishedRun. A page shared with the child
// (MAP_SHARED | MAP_ANONYMOUS) holds its RunProgress, so the parent knows the time of the last
// sample when the child dies.
//
// Failures, each a failed run (RunStatus::kFailed) with the last sample's time as failure_time_s
// and the samples recorded up to it; nothing the child recorded survives it, so its metrics are
// those of a run without samples (windows without values) and its trace is empty:
//   worker process killed by signal 11 (SIGSEGV) at t = 12.345 s
//   worker process exited with status 3 at t = 12.345 s
//   worker process wrote a truncated result (4096 of 10240 bytes) at t = 20 s
//   run timed out after 5 s (at t = 3.2 s) (--run-timeout)      [killed with SIGKILL]
//   internal error: cannot start a worker process: fork: Resource temporarily unavailable
// The cancel flag (SIGINT): a child inherits the handlers and the flag, so when the signal reaches
// it too (Ctrl-C reaches the whole process group) it stops as cancelled as a run in process does;
// when the flag is raised in the parent alone (kill PID) the parent kills the child and the run
// is cancelled. Either way a cancelled run is never written.
//
// Caveat of fork() in a threaded process: the child holds only the forking thread. glibc makes
// malloc usable in such a child; a lock another thread held at the fork (none that a run takes, as
// far as cranebench goes) would make the child hang, which --run-timeout turns into a failed run.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "harness/batch/runner.hpp"

namespace cranebench {

// SimulateRun (which calls this when settings.Isolates(run.law)) in a worker process.
FinishedRun SimulateRunIsolated(const RunSpec& run, const RunnerSettings& settings);

// The worker's message: a header (magic, payload bytes) and the FinishedRun. The child is a fork of
// the parent, the same binary, so the bytes need no portable encoding.
std::vector<unsigned char> EncodeFinishedRun(const FinishedRun& run);

// Rebuilds a FinishedRun from a whole message; false, with why in *error ("truncated result (N of M
// bytes)", "malformed result (...)"), for anything else, whatever its bytes.
bool DecodeFinishedRun(std::span<const unsigned char> message, FinishedRun* run,
                       std::string* error);

}  // namespace cranebench
