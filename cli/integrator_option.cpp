// `--integrator NAME` of run, validate, sweep and tune.
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "scenarios/reader/integrator_presets.hpp"
#include "scenarios/reader/sweep_file.hpp"

namespace cranebench {

void AddIntegratorOption(CLI::App* command, std::string* name, const char* applies_to) {
  std::string names;
  for (const std::string& n : IntegratorPresetNames()) names += (names.empty() ? "" : ", ") + n;
  command->add_option("--integrator", *name,
                      std::string("Integrator by name, replacing ") + applies_to + ": " + names +
                          " (README \"Accuracy bar\"; tolerances by --set "
                          "/simulation/integrator/relative_tolerance=...)");
}

std::vector<std::string> WithIntegratorPreset(const std::string& name,
                                              const std::vector<std::string>& sets) {
  if (name.empty()) return sets;
  std::vector<std::string> out = {std::string(kIntegratorPointer) + "=" +
                                  IntegratorPreset(name).dump()};
  out.insert(out.end(), sets.begin(), sets.end());
  return out;
}

}  // namespace cranebench
