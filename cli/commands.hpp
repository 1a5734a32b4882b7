// The one command pattern of the command line. Each subcommand registers its options on the
// application and returns the function that runs it once the whole command line has parsed; that
// function returns the exit code. main() parses, installs the signal handlers once, runs the chosen
// command, and maps every error to its exit code in one place:
//   0 every run ok, 1 a run failed (or a regression, for `check`; a training run of the best gain
//   set, for `tune`), 2 bad input, usage or output
//   error (InputError, OutputError, and any unexpected exception, with its message), 130
//   interrupted (SIGINT or SIGTERM: no new run starts, finished runs are kept).
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "controllers/law_table.hpp"

namespace cranebench {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInterrupted = 130;

// What every command may use: the flag the signal handlers raise.
struct CommandContext {
  const std::atomic<bool>* interrupted = nullptr;
};

struct Command {
  CLI::App* app = nullptr;  // the subcommand; parsed when *app is true
  std::function<int(const CommandContext&)> run;
};

// The help of a --gains option: "Gain set: shipped name (paper, ...) or JSON file", the names
// those of the data folder's gains/ (cli/run_command.cpp).
std::string GainsHelp();
// `--controllers a,b,...`: built-in names, law library paths (relative to the working directory)
// or installed law names (controllers/plugin_law.hpp); InputError naming --controllers.
std::vector<ControlLaw> ParseControllers(const std::string& list);  // cli/run_command.cpp

Command AddRunCommand(CLI::App& app);       // cli/run_command.cpp
Command AddValidateCommand(CLI::App& app);  // cli/run_command.cpp
Command AddListCommand(CLI::App& app);      // cli/run_command.cpp
Command AddSweepCommand(CLI::App& app);     // cli/sweep_command.cpp
Command AddMergeCommand(CLI::App& app);     // cli/sweep_command.cpp
Command AddCheckCommand(CLI::App& app);     // cli/check_command.cpp
Command AddAnalyzeCommand(CLI::App& app);   // cli/analyze_command.cpp
Command AddTuneCommand(CLI::App& app);      // cli/tune_command.cpp
Command AddSchemaCommand(CLI::App& app);    // cli/schema_command.cpp

// `--integrator NAME` (cli/integrator_option.cpp): an integrator preset
// (scenarios/reader/integrator_presets.hpp) by name; `applies_to` says what it replaces.
void AddIntegratorOption(CLI::App* command, std::string* name, const char* applies_to);
// `--isolate`, `--no-isolate` and `--run-timeout SECONDS` (cli/isolation_option.cpp): each run in
// a worker process (loaded laws' runs by default), and a wall-time limit per run (finite, > 0; a
// bad value is a usage error, exit 2).
// run_timeout_s 0: none.
struct IsolationOptions {
  bool isolate = false;
  bool in_process = false;  // --no-isolate
  double run_timeout_s = 0.0;
};
void AddIsolationOptions(CLI::App* command, IsolationOptions* options);
// `sets` with the preset's "/simulation/integrator=..." first, so a --set can refine it; `sets`
// itself for an empty name. Throws InputError naming --integrator for an unknown name.
std::vector<std::string> WithIntegratorPreset(const std::string& name,
                                              const std::vector<std::string>& sets);

}  // namespace cranebench
