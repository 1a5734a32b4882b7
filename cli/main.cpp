// cranebench command line (CLI11): parses, installs the signal handlers, runs the chosen command
// (cli/commands.hpp) and maps its errors to exit codes, once, here.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "core/error.hpp"

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void OnSignal(int) {
  g_interrupted.store(true);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cranebench;
  CLI::App app{
      "cranebench: experiments and benchmarks on anti-sway control of offshore container "
      "cranes (adaptive sliding-mode control, Ngo-Hong SMC, Zhu-Khayati ASMC)."};
  app.set_version_flag("--version", std::string("cranebench ") + CRANEBENCH_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Examples:\n"
      "  cranebench run                               # the paper set: 5 scenarios x 3 "
      "controllers\n"
      "  cranebench run harsh --controllers proposed-asmc --gains paper\n"
      "  cranebench sweep scenarios/sweeps/payload-rope.json --jobs 2\n"
      "  cranebench tune scenarios/tune/ngo-hong-smc.json --jobs 2 --out out/tune-smc\n"
      "  cranebench check out/metrics.json --baseline results/baseline.json\n"
      "  cranebench validate my-scenario.json\n"
      "  cranebench list\n"
      "  cranebench <command> --help                  # each command's options and examples\n"
      "Exit codes: 0 all runs ok, 1 a run failed, 2 bad input or usage, 130 interrupted.");
  const std::vector<Command> commands = {
      AddRunCommand(app),   AddSweepCommand(app),    AddMergeCommand(app), AddTuneCommand(app),
      AddCheckCommand(app), AddValidateCommand(app), AddListCommand(app),  AddAnalyzeCommand(app)};

  // CLI11 would say "A subcommand is required" for a mistyped one.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const Command& command : commands) {
      names += (names.empty() ? "" : ", ") + command.app->get_name();
      known = known || command.app->get_name() == argv[1];
    }
    if (!known) {
      std::cerr << "cranebench: error: unknown command '" << argv[1] << "' (commands: " << names
                << "; see cranebench --help)\n";
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  // SIGINT, SIGTERM and SIGHUP (a closed terminal) only raise the flag: no new run starts, running
  // ones stop within ~1000 samples, and the command exits 130 with its finished runs kept.
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGHUP, &action, nullptr);
  const CommandContext context{&g_interrupted};
  try {
    for (const Command& command : commands) {
      if (*command.app) return command.run(context);
    }
  } catch (const InputError& e) {
    std::cerr << "cranebench: error: " << e.what() << "\n";
  } catch (const OutputError& e) {
    std::cerr << "cranebench: error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "cranebench: internal error: " << e.what() << "\n";
  }
  return kExitBadInput;
}
