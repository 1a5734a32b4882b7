#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "harness/check/regression_check.hpp"
#include "json/json_document.hpp"
#include "output/atomic_file.hpp"

namespace cranebench {
namespace {

struct CheckOptions {
  std::string metrics;
  std::string baseline;
  bool update = false;
  std::optional<std::string> description;  // default: the earlier baseline's, else a generic one
  std::string command;
  CheckPolicy policy;
};

int RunCheck(const CheckOptions& o) {
  const nlohmann::json metrics = LoadJsonFile(o.metrics);
  if (o.update) {
    // An existing baseline lends its tolerances, description and command.
    const nlohmann::json previous =
        std::filesystem::exists(o.baseline) ? LoadJsonFile(o.baseline) : nlohmann::json();
    WriteFileAtomically(o.baseline, MakeBaseline(metrics, o.metrics, previous, o.baseline,
                                                 o.description, o.command));
    std::cout << "wrote baseline " << o.baseline << "\n";
    return kExitOk;
  }
  const nlohmann::json baseline = LoadJsonFile(o.baseline);
  const CheckReport report =
      CheckAgainstBaseline(metrics, o.metrics, baseline, o.baseline, o.policy);
  std::cout << FormatCheckReport(report);
  return report.regressions == 0 ? kExitOk : kExitRunFailed;
}

}  // namespace

Command AddCheckCommand(CLI::App& app) {
  auto options = std::make_shared<CheckOptions>();
  CLI::App* check = app.add_subcommand(
      "check", "Compare a metrics.json with a baseline (exit 1 on regression, 2 on bad input)");
  check->add_option("metrics", options->metrics, "metrics.json of the candidate run")->required();
  check->add_option("--baseline", options->baseline, "Baseline file (results/baseline.json)")
      ->required();
  check->add_flag("--update", options->update,
                  "Write the baseline from METRICS instead (keeps its tolerances)");
  check->add_flag("--allow-extra", options->policy.allow_extra,
                  "Candidate runs and metrics the baseline lacks are reported, not regressions");
  check->add_flag("--allow-missing", options->policy.allow_missing,
                  "Baseline runs and metrics the candidate lacks are reported, not regressions");
  check->add_option("--description", options->description, "Baseline description (--update)");
  check->add_option("--command", options->command, "Command that made the baseline (--update)");
  check->footer(
      "Examples:\n"
      "  cranebench check out/metrics.json --baseline results/baseline.json\n"
      "  cranebench check out/metrics.json --baseline results/baseline.json --update \\\n"
      "      --command 'bash scripts/update_baseline.sh'\n"
      "Exit codes: 0 pass, 1 regression, 2 bad input.");
  return {check, [options](const CommandContext&) { return RunCheck(*options); }};
}

}  // namespace cranebench
