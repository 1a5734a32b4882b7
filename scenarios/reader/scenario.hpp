// Scenario files and gain sets (docs/design.md#scenarios): JSON documents, resolved through
// `extends` (RFC 7386 merge patch) and read strictly: every key known, every value typed and
// range-checked, every error an InputError naming the file, the JSON pointer and the reason.
// scenarios/README.md lists every key with its unit and default; scenarios/scenario.schema.json is
// the JSON Schema.
#pragma once

#include <concepts>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/fields.hpp"
#include "scenarios/reader/shipped_data.hpp"
#include "sim/closed_loop.hpp"

namespace cranebench {

struct GainSet {
  std::string name;  // file stem, or "<inline>"
  std::string file;
  nlohmann::json resolved;  // after extends and overrides, for the trace attributes
  ControllerGains gains;    // nominal parameters and T_s come from the scenario
  // The gains of loaded laws (controllers/plugin_law.hpp), by law name: the gain set's section
  // under the law's name, one value per slot (PluginGainTable), checked. A loaded law without a
  // section runs with its declared defaults.
  std::map<std::string, std::vector<double>, std::less<>> law_gains;
  // The gain vector of a loaded law: its section, else its defaults.
  std::vector<double> LawGainsOf(ControlLaw law) const;
};

struct Scenario {
  std::string name;  // file stem
  std::string file;
  std::string description;
  nlohmann::json resolved;  // after extends and --set

  CraneParameters plant;    // the truth
  CraneParameters nominal;  // what every controller believes
  ShipMotion ship;
  std::string ship_table_file;  // model "table": the CSV file as opened (else empty)
  ReferenceSettings reference;
  Disturbances disturbances;
  Vec8 initial_state = (Vec8() << 0.3, 0, 0, 0, 0, 0, 0, 0).finished();  // (36)
  double sample_period_s = 1e-3;
  SimulationSettings simulation;
  SensorSettings sensors;               // "sensors" (sim/sensors.hpp); default: exact measurement
  ActuatorSettings actuator;            // "actuator"; the force limit and delay are in the gain set
  std::vector<double> window_starts_s;  // metric windows: 0 and each perturbation time

  std::vector<ControlLaw> controllers;  // the scenario's default controller list
  std::string gains_ref;                // gain set name or path, resolved against gains_file
  std::string gains_file;               // the file (or "--set") that set "gains"; else `file`
  // Merge patch onto the gain set ({} if none). Its nulls are kept: they delete gain-set keys.
  nlohmann::json gain_overrides;
  // "/gain_overrides/..." -> the file (or "--set") that set the value (JsonDocument::sources).
  std::map<std::string, std::string, std::less<>> gain_override_sources;
};

// The keys of "initial" over the state y = [q; q̇] (core/fields.hpp); a swing may start short of
// the divergence bound.
struct InitialStateFields {
  template <class Self, class Visitor>
  requires std::same_as<std::remove_const_t<Self>, Vec8>
  void operator()(Self& y, Visitor&& visit) const {
    const FieldRule swing = InRange(-kDivergenceSwingRad, kDivergenceSwingRad);
    visit(Field("x_m", "trolley position x").Unit("m"), y[kX]);
    visit(Field("y_m", "trolley position y").Unit("m"), y[kY]);
    visit(Field("delta_rad", "swing angle δ").Unit("rad").Range(swing), y[kDelta]);
    visit(Field("theta_rad", "swing angle θ").Unit("rad").Range(swing), y[kTheta]);
    visit(Field("x_rate_mps", "ẋ").Unit("m/s"), y[4 + kX]);
    visit(Field("y_rate_mps", "ẏ").Unit("m/s"), y[4 + kY]);
    visit(Field("delta_rate_radps", "δ̇").Unit("rad/s"), y[4 + kDelta]);
    visit(Field("theta_rate_radps", "θ̇").Unit("rad/s"), y[4 + kTheta]);
  }
};

// The keys of "simulation" (core/fields.hpp): the simulation's table and the controllers' T_s.
struct SimulationSectionFields {
  template <class Self, class Visitor>
  requires std::same_as<std::remove_const_t<Self>, Scenario>
  void operator()(Self& sc, Visitor&& visit) const {
    VisitFields(sc.simulation, visit);
    visit(kSamplePeriodField, sc.sample_period_s);
  }
};

// Loads, resolves extends, applies the --set overrides (each "/pointer=value"), and validates.
Scenario LoadScenario(const std::filesystem::path& path,
                      const std::vector<std::string>& set_overrides = {});

// `ref` is a shipped name ("paper-saturated") or a path to a JSON file. `base_dir` resolves
// relative paths. The overrides are a merge patch (null deletes a key); errors in them name
// "<input>:/gain_overrides/...". An unknown name: "<input>:/: unknown gain set 'x' (shipped: ...)".
GainSet LoadGainSet(const std::string& ref, const std::filesystem::path& base_dir = {},
                    const nlohmann::json& overrides = nlohmann::json::object());

// The gain set of `scenario` (its "gains", relative to the folder of the file that set it, or
// `gains` when not empty, e.g. `run --gains`, relative to the working directory) patched with its
// gain_overrides. Messages name the scenario file that holds the reference or the override:
// "s.json:/gains: unknown gain set 'x' (shipped: ...)", "s.json:/gain_overrides/alpha: must be > 0,
// got -3".
GainSet LoadGainSet(const Scenario& scenario, const std::string& gains = {});

// LoadGainSet(scenario, gains) with `patch` (a merge patch: the gains of a point of a tune's
// search) applied to the gain set before the scenario's gain_overrides, as if `gains` were a file
// holding it. Messages about a value the patch sets name `patch_file` at `patch_pointer` + its key.
GainSet LoadPatchedGainSet(const Scenario& scenario, const std::string& gains,
                           const nlohmann::json& patch, const std::string& patch_file,
                           const std::string& patch_pointer);

// A law shipped with cranebench (controllers/plugin_law.hpp: PluginLaw::shipped) started once on
// the scenario's nominal crane and T_s with the gain set's gains, before any run: an init refusal
// (the LQR's weights without a stabilising solution, say) is bad input, an InputError at the gain
// set's section of the law, or at the key the law's message names first ("<key>: ..."), or at the
// gain_overrides value that set that key. Other laws are not started here: a loaded law runs in a
// worker process by default, and a crash in its init must fail that run alone, so its refusal is a
// run failed at t = 0, recorded as data. Built-in laws have no init.
void CheckLawStarts(const Scenario& scenario, const GainSet& gains, ControlLaw law);

// The closed-loop problem for one (scenario, law, gains) triple. The plant must outlive it.
ClosedLoopProblem MakeProblem(const Scenario& scenario, const Plant& plant, ControlLaw law,
                              const GainSet& gains);

}  // namespace cranebench
