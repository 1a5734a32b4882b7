// Running the cranebench binary of this build (CRANEBENCH_BINARY, defined for tests/cli only):
//
//   const CliResult r = RunCranebench("run c1-waves --out " + Quote(out), capture_dir, work_dir);
//   EXPECT_EQ(r.exit_code, 2) << r.err;
//
//   const pid_t pid = Spawn({kCranebench, "sweep", file, "--out", out}, out_path, err_path);
#pragma once

#ifndef CRANEBENCH_BINARY
#error "support/binary.hpp needs CRANEBENCH_BINARY (tests/CMakeLists.txt defines it for tests/cli)"
#endif

#include <fcntl.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "support/output_files.hpp"

extern char** environ;

namespace cranebench::test_support {

inline const std::string kCranebench = CRANEBENCH_BINARY;

// Shell-quotes one argument.
inline std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The exit code in a std::system or waitpid status; -1 when the process did not exit (a signal).
inline int ExitCode(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

// `cranebench ARGS` through /bin/sh, in `cwd` unless it is empty. ARGS is shell text: quote what
// needs it with Quote. stdout and stderr are captured in capture_dir/stdout and capture_dir/stderr
// (created when missing, overwritten by the next run) and returned.
inline CliResult RunCranebench(const std::string& args, const std::filesystem::path& capture_dir,
                               const std::filesystem::path& cwd = {}) {
  std::filesystem::create_directories(capture_dir);
  const std::filesystem::path out = capture_dir / "stdout";
  const std::filesystem::path err = capture_dir / "stderr";
  std::string command = cwd.empty() ? std::string() : "cd " + Quote(cwd.string()) + " && ";
  command +=
      Quote(kCranebench) + " " + args + " >" + Quote(out.string()) + " 2>" + Quote(err.string());
  const int status = std::system(command.c_str());
  CliResult r;
  r.exit_code = ExitCode(status);
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

// Starts `argv` (argv[0] the program's path, e.g. kCranebench) without a shell, stdout and stderr
// opened (created, truncated) on the given paths; stderr read-write and not as the controlling
// terminal, so that it may be a pseudo terminal's. Returns the pid, or -1.
inline pid_t Spawn(const std::vector<std::string>& argv, const std::string& out,
                   const std::string& err) {
  std::vector<char*> pointers;
  for (const std::string& a : argv) pointers.push_back(const_cast<char*>(a.c_str()));
  pointers.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_NOCTTY,
                                   0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, pointers[0], &actions, nullptr, pointers.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

}  // namespace cranebench::test_support
