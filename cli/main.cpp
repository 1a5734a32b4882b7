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

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace {

// Every run allocates its sample buffers (~15 MB for 100 s: the full-rate metric channels, the
// trace, the metrics' work arrays) and frees them when it is written. glibc hands blocks that big
// back to the kernel (mmap above its threshold, heap trimming), so the next run on that worker
// page-faults them in again: ~1/6 of a fast-path batch's CPU was kernel page-fault time on this
// VM. Keeping freed memory in the process makes the later runs reuse it; the peak stays that of
// the runs in flight.
void KeepFreedMemoryForReuse() {
#ifdef __GLIBC__
  (void)mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);  // the largest glibc accepts
  (void)mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
#endif
}

std::atomic<bool> g_interrupted{false};
extern "C" void OnSignal(int) {
  g_interrupted.store(true);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cranebench;
  KeepFreedMemoryForReuse();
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
      "  cranebench schema gain-set                   # the JSON Schema of a file kind\n"
      "  cranebench <command> --help                  # each command's options and examples\n"
      "Exit codes: 0 all runs ok, 1 a run failed, 2 bad input or usage, 130 interrupted.");
  const std::vector<Command> commands = {
      AddRunCommand(app),  AddSweepCommand(app),   AddMergeCommand(app),
      AddTuneCommand(app), AddCheckCommand(app),   AddValidateCommand(app),
      AddListCommand(app), AddAnalyzeCommand(app), AddSchemaCommand(app)};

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
