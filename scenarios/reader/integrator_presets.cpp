#include "scenarios/reader/integrator_presets.hpp"

#include <utility>

#include "core/error.hpp"
#include "json/json_support.hpp"

namespace cranebench {

using nlohmann::json;

json SweepDefaultIntegrator() {
  // The fast path chosen by the integrator study: the cheapest one-step setting that meets the
  // accuracy bar on every shipped scenario (tests/harness/test_integrator_accuracy.cpp).
  // Dormand–Prince 5(4), not Bogacki–Shampine 3(2): at one step per sample the 3(2) pair lets the
  // passive crane drift 1.7e-3 rad over 100 s of harsh (its error estimate passes at rtol 1e-6,
  // and 1e-8 still leaves 6e-4 at twice the cost), the 5(4) pair 2e-12 at 1.5x the cost of 3(2).
  return {{"method", "erk"},
          {"tableau", "dormand-prince-5-4"},
          {"relative_tolerance", 1e-6},
          {"absolute_tolerance", 1e-8}};
}

namespace {

json WithMember(json j, const char* key, json value) {
  j[key] = std::move(value);
  return j;
}

const std::vector<std::pair<std::string, json>>& Presets() {
  static const std::vector<std::pair<std::string, json>> presets = {
      {"adams", {{"method", "adams"}}},
      {"bdf", {{"method", "bdf"}}},
      {"erk", SweepDefaultIntegrator()},
      {"erk-dp54", WithMember(SweepDefaultIntegrator(), "tableau", "dormand-prince-5-4")},
      {"erk-bs32", WithMember(SweepDefaultIntegrator(), "tableau", "bogacki-shampine-3-2")},
      {"arkode-erk", WithMember(SweepDefaultIntegrator(), "method", "arkode-erk")},
      {"rk4", {{"method", "rk4"}}},
      {"reference",
       {{"method", "erk"},
        {"tableau", "dormand-prince-5-4"},
        {"relative_tolerance", 1e-12},
        {"absolute_tolerance", 1e-14},
        {"max_steps_per_interval", 1000000}}},
  };
  return presets;
}

}  // namespace

const std::vector<std::string>& IntegratorPresetNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, integrator] : Presets()) n.push_back(name);
    return n;
  }();
  return names;
}

json IntegratorPreset(std::string_view name) {
  for (const auto& [preset, integrator] : Presets()) {
    if (preset == name) return integrator;
  }
  std::string known;
  for (const std::string& n : IntegratorPresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("--integrator", "",
                   "unknown integrator '" + std::string(name) + "' (known: " + known + ")" +
                       Suggestion(name, IntegratorPresetNames()));
}

}  // namespace cranebench
