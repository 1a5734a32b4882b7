// `cranebench run`, `validate` and `list`.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "controllers/plugin_law.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "harness/batch/batch.hpp"
#include "json/json_document.hpp"
#include "scenarios/reader/shipped_data.hpp"

namespace cranebench {

std::vector<ControlLaw> ParseControllers(const std::string& list) {
  std::vector<ControlLaw> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = list.find(',', start);
    const std::string name =
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    ControlLaw law;
    std::string reason;  // a law library's path is relative to the working directory
    if (!ResolveControlLaw(name, {}, &law, &reason)) throw InputError("--controllers", "", reason);
    out.push_back(law);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

namespace {

namespace fs = std::filesystem;

fs::path ShippedScenario(const std::string& name) {
  const auto shipped = FindShipped(name, ShippedKind::kScenario);
  if (!shipped) throw InputError(name, "", UnknownShippedReason(name, ShippedKind::kScenario));
  return *shipped;
}

// Scenario arguments: files, or directories meaning every *.json entry directly inside them
// (sorted), each read as if it were named: a FIFO, a dangling link or a folder named *.json is
// refused as the loader refuses it, not skipped. No argument: the shipped paper set.
std::vector<fs::path> ExpandScenarioArgs(const std::vector<std::string>& args) {
  std::vector<fs::path> out;
  if (args.empty()) {
    for (const std::string& name : PaperScenarioNames()) out.push_back(ShippedScenario(name));
    return out;
  }
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<fs::path> files;
      fs::directory_iterator listing(a, ec);
      if (ec) throw InputError(a, "", "cannot read the folder: " + ec.message());
      for (const auto& e : listing) {
        if (e.path().extension() == ".json") files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
      if (files.empty()) throw InputError(a, "", "directory holds no *.json scenario file");
      out.insert(out.end(), files.begin(), files.end());
    } else if (IsShippedName(a)) {
      out.push_back(ShippedScenario(a));
    } else {
      out.emplace_back(a);  // LoadScenario names the file if it cannot be opened
    }
  }
  return out;
}

void PrintProgress(const BatchProgress& p) {
  const double per_run = p.done > 0 ? p.elapsed_s / static_cast<double>(p.done) : 0.0;
  const double eta = per_run * static_cast<double>(p.total - p.done);
  std::fprintf(stderr, "\r  runs %zu/%zu  elapsed %.1f s  ETA %.1f s   ", p.done, p.total,
               p.elapsed_s, eta);
  if (p.done == p.total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

struct RunOptions {
  std::vector<std::string> scenarios, sets;
  std::string controllers, gains, integrator, out_dir = "out";
  unsigned jobs = 0;
  int trace_every = 10;
  IsolationOptions isolation;
  bool quiet = false;
};

int CommandRun(const RunOptions& o, const CommandContext& context) {
  std::vector<Scenario> scenarios;
  const std::vector<std::string> sets = WithIntegratorPreset(o.integrator, o.sets);
  for (const fs::path& p : ExpandScenarioArgs(o.scenarios))
    scenarios.push_back(LoadScenario(p, sets));
  BatchSettings settings;
  if (!o.controllers.empty()) settings.controllers = ParseControllers(o.controllers);
  settings.gains = o.gains;
  settings.jobs = o.jobs;
  settings.out_dir = o.out_dir;
  settings.trace_every = o.trace_every;
  settings.write_traces_file = o.trace_every > 0;
  settings.cancel = context.interrupted;
  settings.isolate = o.isolation.isolate;
  settings.in_process = o.isolation.in_process;
  settings.run_timeout_s = o.isolation.run_timeout_s;
  const bool tty = isatty(STDERR_FILENO) == 1 && !o.quiet;
  const BatchResult result = RunBatch(scenarios, settings, tty ? PrintProgress : nullptr);
  if (!result.committed) {
    std::cerr << "cranebench: interrupted before any run finished: nothing written, the earlier "
                 "outputs in '"
              << o.out_dir << "' are as they were\n";
    return kExitInterrupted;
  }
  // Where the output time went (README "Output cost and parallel scaling"; scripts/time_matrix.sh).
  if (const char* env = std::getenv("CRANEBENCH_OUTPUT_TIMING"); env != nullptr && *env != '\0') {
    std::cerr << OutputTimingLine(result);
  }
  std::cout << MetricsTable(result.runs);
  std::cout << "\nwrote " << result.metrics_json.string() << ", " << result.metrics_csv.string();
  if (settings.write_traces_file) std::cout << ", " << result.traces_file.string();
  std::cout << "\n";
  if (result.interrupted) {
    std::cerr << "cranebench: interrupted: " << result.runs.size() << " finished run(s) kept\n";
    return kExitInterrupted;
  }
  return result.all_ok() ? kExitOk : kExitRunFailed;
}

bool LooksLikeGainSet(const fs::path& p) {
  return p.parent_path().filename() == "gains";
}

struct ValidateOptions {
  std::vector<std::string> files, sets;
  std::string integrator;
  bool print_resolved = false;
};

// With --print-resolved, one JSON document per line and file (JSON Lines), for scripts:
//   {"file": ..., "kind": "scenario", "name": ..., "scenario": <resolved>, "gains": <resolved>}
//   {"file": ..., "kind": "gain-set", "name": ..., "gains": <resolved>}
int CommandValidate(const ValidateOptions& o) {
  const std::vector<std::string> sets = WithIntegratorPreset(o.integrator, o.sets);
  for (const std::string& f : o.files) {
    // A shipped name is a file too: a scenario ("harsh"), as for `run`, or a gain set ("retuned").
    fs::path path = f;
    if (IsShippedName(f)) {
      auto shipped = FindShipped(f, ShippedKind::kScenario);
      if (!shipped) shipped = FindShipped(f, ShippedKind::kGainSet);
      if (!shipped) throw InputError(f, "", UnknownShippedReason(f, ShippedKind::kScenario));
      path = *shipped;
    }
    nlohmann::ordered_json line;
    line["file"] = path.string();
    if (LooksLikeGainSet(path)) {
      const GainSet g = LoadGainSet(path.string());
      if (!o.print_resolved) std::cout << f << ": ok (gain set '" << g.name << "')\n";
      line["kind"] = "gain-set";
      line["name"] = g.name;
      line["gains"] = g.resolved;
    } else {
      const Scenario s = LoadScenario(path, sets);
      const GainSet g = LoadGainSet(s);
      if (!o.print_resolved) {
        std::cout << f << ": ok (scenario '" << s.name << "', " << s.simulation.duration_s
                  << " s, gains '" << g.name << "')\n";
      }
      line["kind"] = "scenario";
      line["name"] = s.name;
      line["scenario"] = s.resolved;
      line["gains"] = g.resolved;
    }
    if (o.print_resolved) std::cout << line.dump() << "\n";
  }
  return kExitOk;
}

// A loaded law's library, gain fields and traced signals, under its row in `cranebench list`.
void PrintLawLibrary(const PluginLaw& law) {
  std::cout << "      library " << law.path.string()
            << (law.shipped ? " (shipped with cranebench: runs in process unless --isolate)" : "")
            << "\n";
  for (const PluginField& f : law.fields) {
    const std::size_t width = f.per_axis ? 2 : 1;
    std::string value;
    for (std::size_t k = 0; k < width; ++k) {
      value += (k == 0 ? "" : ", ") + FormatNumber(law.default_gains[f.slot + k]);
    }
    if (f.per_axis) value = "[" + value + "]";
    std::cout << "      gain " << f.spec.key << " = " << value << " (" << f.spec.unit << ", "
              << FieldRuleText(f.spec.rule) << (f.spec.tunable ? ", tunable" : ", not tunable")
              << "): " << f.spec.doc << "\n";
  }
  for (const PluginSignal& signal : law.signals) {
    std::cout << "      signal law_signals/" << signal.name << " (" << signal.columns.size()
              << (signal.columns.size() == 1 ? " column, " : " columns, ") << signal.unit
              << "): " << signal.doc << "\n";
  }
}

int CommandList() {
  for (const ShippedKind kind : {ShippedKind::kScenario, ShippedKind::kGainSet}) {
    if (const auto problem = ShippedFolderProblem(kind)) {
      throw InputError(ShippedDataDir().string(), "", "cannot list the shipped files: " + *problem);
    }
  }
  std::cout << "scenarios (" << ShippedDataDir().string() << "):\n";
  for (const std::string& name : ShippedScenarioNames()) {
    const Scenario s = LoadScenario(ShippedScenario(name));
    std::cout << "  " << name << "\n      " << s.description << "\n";
  }
  // The law libraries on the search path are loaded first, so that they are listed with the
  // built-in laws; a library the loader refuses is listed with the reason.
  const std::vector<FoundLaw> found = DiscoverLaws();
  std::cout << "controllers:\n";
  for (const LawSpec& law : ControlLaws()) {
    std::cout << "  " << law.name << "\n      " << law.description << "\n";
    if (law.plugin != nullptr) PrintLawLibrary(*law.plugin);
  }
  std::string folders;
  for (const std::filesystem::path& dir : LawSearchPath()) {
    folders += (folders.empty() ? "" : ", ") + dir.string();
  }
  std::cout << "law libraries searched in: " << folders << "\n";
  for (const FoundLaw& law : found) {
    if (law.spec == nullptr) std::cout << "  refused: " << law.error << "\n";
  }
  std::cout << "gain sets (" << (ShippedDataDir() / "gains").string() << "):\n";
  for (const std::string& name : ShippedGainSetNames()) {
    const GainSet g = LoadGainSet(name);
    std::cout << "  " << name << "\n      " << g.resolved.value("description", "") << "\n";
  }
  return kExitOk;
}

}  // namespace

std::string GainsHelp() {
  const std::string names = ShippedNameList(ShippedKind::kGainSet);
  return "Gain set: shipped name" + (names.empty() ? "" : " (" + names + ")") + " or JSON file";
}

Command AddRunCommand(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* run =
      app.add_subcommand("run", "Run scenarios x controllers; write traces and metrics");
  run->add_option("scenarios", o->scenarios,
                  "Scenario files, directories of them, or shipped names (default: the paper set)");
  run->add_option("--controllers", o->controllers,
                  "Comma-separated: " + ControlLawNames(",") +
                      " (default: each scenario's list), or a law library: its path, or the "
                      "name of one on CRANEBENCH_LAW_PATH or in <prefix>/lib/cranebench/laws");
  run->add_option("--gains", o->gains, GainsHelp());
  run->add_option("--jobs,-j", o->jobs, "Parallel runs (default: hardware threads)");
  run->add_option("--out,-o", o->out_dir, "Output directory (default: out)");
  run->add_option("--trace-every", o->trace_every,
                  "Trace every N-th sample (1 = full 1 kHz, 0 = no HDF5 file; default 10). "
                  "Metrics always use every sample")
      ->check(CLI::Range(0, 1000000));
  AddIntegratorOption(run, &o->integrator, "each scenario's /simulation/integrator");
  run->add_option("--set", o->sets, "Override a scenario value: /json/pointer=value (repeatable)");
  AddIsolationOptions(run, &o->isolation);
  run->add_flag("--quiet,-q", o->quiet, "No progress line");

  run->footer(
      "Examples:\n"
      "  cranebench run                               # the paper set: 5 scenarios x 3 "
      "controllers\n"
      "  cranebench run harsh --controllers proposed-asmc --gains paper\n"
      "  cranebench run scenarios/ --jobs 2 --out out/ --trace-every 1\n"
      "  cranebench run c2-uncertainty --set /plant/payload_mass_kg=2.0\n"
      "  cranebench run harsh --integrator erk          # the fast path of sweeps\n"
      "  cranebench run c3-initial-swing --controllers ngo-hong-smc,./pd-swing.so  # a law "
      "library\n"
      "  cranebench run harsh --isolate --run-timeout 60  # a crash or a hang fails one run\n"
      "  cranebench run harsh --integrator adams --set "
      "/simulation/integrator/relative_tolerance=1e-10");
  return {run, [o](const CommandContext& context) { return CommandRun(*o, context); }};
}

Command AddValidateCommand(CLI::App& app) {
  auto v = std::make_shared<ValidateOptions>();
  CLI::App* validate = app.add_subcommand("validate", "Check scenario or gain-set files");
  validate->add_option("files", v->files, "Files to check")->required();
  AddIntegratorOption(validate, &v->integrator, "each scenario's /simulation/integrator");
  validate->add_option("--set", v->sets, "Override a scenario value: /json/pointer=value");
  validate->add_flag("--print-resolved", v->print_resolved,
                     "Print each file as the run would see it (extends and --set applied, with its "
                     "gain set), one JSON document per line");

  validate->footer(
      "Examples:\n"
      "  cranebench validate my-scenario.json\n"
      "  cranebench validate scenarios/gains/retuned.json\n"
      "  cranebench validate harsh --set /plant/payload_mass_kg=2\n"
      "  cranebench validate rig-harsh --print-resolved   # the resolved scenario as JSON");
  return {validate, [v](const CommandContext&) { return CommandValidate(*v); }};
}

Command AddListCommand(CLI::App& app) {
  CLI::App* list = app.add_subcommand("list", "List shipped scenarios, controllers and gain sets");
  list->footer(
      "The folder of the shipped files, printed in the headings: $CRANEBENCH_DATA_DIR if set, "
      "else\n"
      "../share/cranebench beside an installed binary, else the source tree's scenarios/.\n\n"
      "Examples:\n"
      "  cranebench list\n"
      "  CRANEBENCH_DATA_DIR=$HOME/crane-data cranebench list   # a copy of share/cranebench\n"
      "  cranebench run c4-impact --gains retuned              # names it lists");
  return {list, [](const CommandContext&) { return CommandList(); }};
}

}  // namespace cranebench
