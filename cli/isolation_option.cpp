// `--isolate` and `--run-timeout SECONDS` of run, sweep and tune (harness/batch/isolated_run.hpp).
#include <cmath>
#include <cstdlib>
#include <string>

#include "cli/commands.hpp"

namespace cranebench {

void AddIsolationOptions(CLI::App* command, IsolationOptions* options) {
  CLI::Option* isolate = command->add_flag(
      "--isolate", options->isolate,
      "Each run in a worker process of its own: a run that crashes (a signal), "
      "exits or hangs fails alone (status failed, reason and time) and the others go "
      "on (the default for the runs of a law loaded from a library)");
  CLI::Option* in_process = command->add_flag(
      "--no-isolate", options->in_process,
      "Run the laws loaded from libraries in this process too (faster; a crash in "
      "one ends the invocation)");
  in_process->excludes(isolate);
  command
      ->add_option("--run-timeout", options->run_timeout_s,
                   "Fail a run still going after SECONDS of wall time (its worker is killed); "
                   "implies --isolate, since only a process can be stopped inside a law")
      ->type_name("SECONDS")
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            char* end = nullptr;
            const double value = std::strtod(text.c_str(), &end);
            if (text.empty() || *end != '\0' || !std::isfinite(value) || value <= 0.0) {
              return "must be a finite number of seconds > 0, got '" + text + "'";
            }
            return "";
          },
          "SECONDS > 0"))
      ->excludes(in_process);
}

}  // namespace cranebench
