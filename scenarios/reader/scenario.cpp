#include "scenarios/reader/scenario.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>

#include "controllers/law_run.hpp"
#include "controllers/plugin_law.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "json/json_reader.hpp"
#include "json/json_support.hpp"
#include "plant/ship_spectrum.hpp"
#include "plant/ship_table.hpp"
#include "scenarios/reader/document_kind.hpp"
#include "scenarios/reader/field_reader.hpp"

namespace cranebench {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// JsonReader::Finish, its "unknown key" saying which kind the file holding the key looks like when
// it is not `expected`: a file of another kind reads as one with unknown keys.
void FinishWithKindHint(const JsonReader& root, const JsonDocument& doc, DocumentKind expected) {
  try {
    root.Finish();
  } catch (const InputError& e) {
    if (e.reason().rfind("unknown key", 0) != 0) throw;
    throw WithKindHint(e, doc, expected);
  }
}

template <int N>
Eigen::Matrix<double, N, 1> ReadVector(JsonReader& r, std::string_view key) {
  Eigen::Matrix<double, N, 1> out = Eigen::Matrix<double, N, 1>::Zero();
  if (!r.Has(key)) {
    r.Skip(key);
    return out;
  }
  const auto v = r.NumberArray<static_cast<std::size_t>(N)>(key);
  for (int i = 0; i < N; ++i) out[i] = v[static_cast<std::size_t>(i)];
  return out;
}

// A ship-motion channel in degrees (roll, pitch) or metres (heave): offset + harmonics.
MotionChannel ReadChannel(JsonReader r, double unit) {
  MotionChannel c;
  c.offset = unit * r.Number("offset", 0.0);
  if (!r.Has("harmonics")) {
    r.Skip("harmonics");
    return c;
  }
  // Each component costs a sine per sample: bounded like a spectrum's components, before a
  // reader is made for each of a hostile million.
  const nlohmann::json& list = r.value()["harmonics"];
  r.Require(!list.is_array() || list.size() <= 10000, "harmonics",
            "at most 10000 components, got " + std::to_string(list.size()));
  for (JsonReader h : r.Objects("harmonics")) {
    Harmonic harmonic;
    harmonic.amplitude = unit * h.Number("amplitude");
    harmonic.frequency_hz = h.NonNegative("frequency_hz", h.Number("frequency_hz"));
    harmonic.phase_rad = h.Number("phase_rad", 0.0);
    h.Require(harmonic.frequency_hz <= 1e3, "frequency_hz",
              "must be <= 1000 Hz (the controller samples at 1 kHz), got " +
                  FormatNumber(harmonic.frequency_hz));
    c.harmonics.push_back(harmonic);
  }
  return c;
}

// Ship model "spectrum" (plant/ship_spectrum.hpp): the spectrum, then one second-order response
// per channel; an absent response leaves its channel still. Gains in deg/m (roll, pitch), m/m
// (heave).
ShipMotion ReadSpectrumShip(JsonReader& r) {
  WaveSpectrumSettings s;
  if (auto o = r.OptionalObject("spectrum")) {
    JsonReader x = *o;
    ReadFields(x, s);
    x.Require(s.kind == WaveSpectrumKind::kJonswap || !x.Has("gamma"), "gamma",
              "applies to the jonswap spectrum only");
    if (s.kind == WaveSpectrumKind::kPiersonMoskowitz) s.peak_enhancement = 1.0;
    ValidateAt(x, [&] { s.Validate(); });
  }
  auto response = [](JsonReader x, double gain) {
    SecondOrderResponse out;
    ReadFields(x, out);
    out.gain = gain;
    ValidateAt(x, [&] { out.Validate(); });
    return out;
  };
  std::optional<SecondOrderResponse> roll, pitch, heave;
  if (auto c = r.OptionalObject("roll")) roll = response(*c, kDeg * c->Number("gain_deg_per_m"));
  if (auto c = r.OptionalObject("pitch")) pitch = response(*c, kDeg * c->Number("gain_deg_per_m"));
  if (auto c = r.OptionalObject("heave")) heave = response(*c, c->Number("gain_m_per_m"));
  ShipMotion ship = ShipMotionFromSpectrum(s, roll, pitch, heave);
  // Σ|A| bounds |φ| for all t: the reference mapping divides by cos φ, cos ψ
  // (docs/design.md#reference).
  auto bound = [](const MotionChannel& ch) {
    double b = 0.0;
    for (const Harmonic& h : ch.harmonics) b += std::abs(h.amplitude);
    return b;
  };
  r.Require(bound(ship.roll()) < 60.0 * kDeg, "roll",
            "roll amplitude bound (sum of the component amplitudes) " +
                FormatNumber(bound(ship.roll()) / kDeg) + " deg must stay below 60 deg");
  r.Require(bound(ship.pitch()) < 60.0 * kDeg, "pitch",
            "pitch amplitude bound (sum of the component amplitudes) " +
                FormatNumber(bound(ship.pitch()) / kDeg) + " deg must stay below 60 deg");
  return ship;
}

// Ship model "table" (plant/ship_table.hpp): a CSV file relative to the file that names it (or to
// the working directory for a --set value). Whether it covers the run is checked once the duration
// is known (CheckShipTableCoverage).
struct TableSource {
  std::string csv;      // the CSV path as opened
  std::string file;     // the scenario file that named it
  std::string pointer;  // of the "file" member
};

ShipMotion ReadTableShip(JsonReader& r, TableSource* source_out) {
  JsonReader x = r.Object("table");
  const std::string file = x.String("file");
  x.Require(!file.empty(), "file", "must name a CSV file");
  ShipTableOptions options;
  options.units =
      x.Enum("units", {"deg", "rad"}) == "deg" ? AngleUnit::kDegrees : AngleUnit::kRadians;
  options.max_gap_s = x.Positive("max_gap_s", x.Number("max_gap_s", options.max_gap_s));
  const std::string source = x.Error("file", "").file();
  const std::filesystem::path base =
      source == "--set" ? std::filesystem::path() : std::filesystem::path(source).parent_path();
  const std::filesystem::path path = std::filesystem::path(file).is_absolute() || base.empty()
                                         ? std::filesystem::path(file)
                                         : base / file;
  *source_out = TableSource{path.string(), x.Error("file", "").file(), x.PointerTo("file")};
  std::string text;
  try {
    text = ReadUserFile(path, std::size_t{64} << 20);
  } catch (const InputError& e) {
    // Named at the scenario's /ship/table/file: "cannot open 'rec.csv': No such file or
    // directory", "'rec.csv' is larger than 64 MiB".
    constexpr std::string_view kCannotOpen = "cannot open file: ";
    const std::string& reason = e.reason();
    x.Fail("file", reason.rfind(kCannotOpen, 0) == 0
                       ? "cannot open '" + path.string() + "': " + reason.substr(kCannotOpen.size())
                       : "'" + path.string() + "' " +
                             (reason.rfind("file is ", 0) == 0 ? reason.substr(5) : reason));
  }
  std::shared_ptr<const ShipTable> table;
  try {
    table = std::make_shared<const ShipTable>(ShipTable::FromCsv(text, options));
  } catch (const ShipTableError& e) {
    x.Fail("file", "'" + path.string() + "' " + e.what());
  }
  x.Require(table->max_abs_roll() < 60.0 * kDeg, "file",
            "'" + path.string() + "': |roll| reaches " +
                FormatNumber(table->max_abs_roll() / kDeg) + " deg, must stay below 60 deg");
  x.Require(table->max_abs_pitch() < 60.0 * kDeg, "file",
            "'" + path.string() + "': |pitch| reaches " +
                FormatNumber(table->max_abs_pitch() / kDeg) + " deg, must stay below 60 deg");
  return ShipMotion(std::move(table));
}

// The record must cover [0, duration]: the spline is not extrapolated into the run.
void CheckShipTableCoverage(const TableSource& source, const Scenario& sc) {
  const ShipTable* table = sc.ship.table();
  if (table == nullptr) return;
  if (table->start_time() > 0.0) {
    throw InputError(source.file, source.pointer,
                     "'" + source.csv + "' starts at t = " + FormatNumber(table->start_time()) +
                         " s (line " + std::to_string(table->line_of_row(0)) +
                         "), after the start of the run (t = 0)");
  }
  if (table->end_time() < sc.simulation.duration_s) {
    throw InputError(source.file, source.pointer,
                     "'" + source.csv + "' ends at t = " + FormatNumber(table->end_time()) +
                         " s (line " + std::to_string(table->line_of_row(table->rows() - 1)) +
                         "), before the end of the run (simulation/duration_s = " +
                         FormatNumber(sc.simulation.duration_s) + " s)");
  }
}

// The keys of each ship model but its own, for a precise message: a key of another model in the
// file that chose this one (an inherited one was dropped when the model changed, see
// ScenarioRules).
void RefuseOtherModelKeys(const JsonReader& r, const std::string& model) {
  struct ModelKeys {
    std::string_view model;
    std::initializer_list<std::string_view> keys;
  };
  static const ModelKeys kModels[] = {{"harmonics", {"roll_deg", "pitch_deg", "heave_m"}},
                                      {"spectrum", {"spectrum", "roll", "pitch", "heave"}},
                                      {"table", {"table"}}};
  for (const ModelKeys& other : kModels) {
    if (other.model == model) continue;
    for (std::string_view key : other.keys) {
      r.Require(!r.Has(key), key,
                "is a key of ship model '" + std::string(other.model) + "', not of '" + model +
                    "' (a model set in a file drops the inherited keys of the previous one)");
    }
  }
}

ShipMotion ReadShip(JsonReader r, TableSource* table_source) {
  const std::string model = r.Enum("model", {"still", "harmonics", "spectrum", "table"}, "still");
  RefuseOtherModelKeys(r, model);
  if (model == "still") return ShipMotion{};
  if (model == "spectrum") return ReadSpectrumShip(r);
  if (model == "table") return ReadTableShip(r, table_source);
  MotionChannel roll, pitch, heave;
  if (auto c = r.OptionalObject("roll_deg")) roll = ReadChannel(*c, kDeg);
  if (auto c = r.OptionalObject("pitch_deg")) pitch = ReadChannel(*c, kDeg);
  if (auto c = r.OptionalObject("heave_m")) heave = ReadChannel(*c, 1.0);
  // cos φ, cos ψ appear as divisors in the reference mapping (docs/design.md#reference).
  auto bound = [](const MotionChannel& ch) {
    double b = std::abs(ch.offset);
    for (const Harmonic& h : ch.harmonics) b += std::abs(h.amplitude);
    return b;
  };
  r.Require(bound(roll) < 60.0 * kDeg, "roll_deg", "roll amplitude must stay below 60 deg");
  r.Require(bound(pitch) < 60.0 * kDeg, "pitch_deg", "pitch amplitude must stay below 60 deg");
  return ShipMotion(std::move(roll), std::move(pitch), std::move(heave));
}

PulseShape ReadShape(JsonReader& r) {
  return r.Enum("shape", {"half-sine", "rectangular"}, "half-sine") == "rectangular"
             ? PulseShape::kRectangular
             : PulseShape::kHalfSine;
}

template <int N>
Pulse<N> ReadPulse(JsonReader& r, std::string_view peak_key) {
  Pulse<N> p;
  p.start_s = r.NonNegative("start_s", r.Number("start_s"));
  p.duration_s = r.Positive("duration_s", r.Number("duration_s"));
  p.shape = ReadShape(r);
  const auto v = r.NumberArray<static_cast<std::size_t>(N)>(peak_key);
  for (int i = 0; i < N; ++i) p.peak[i] = v[static_cast<std::size_t>(i)];
  return p;
}

Disturbances ReadDisturbances(JsonReader r) {
  Disturbances d;
  d.constant_generalized = ReadVector<4>(r, "constant_generalized");
  d.constant_payload_force_N = ReadVector<3>(r, "constant_payload_force_N");
  if (r.Has("generalized_pulses")) {
    for (JsonReader p : r.Objects("generalized_pulses")) {
      d.generalized_pulses.push_back(ReadPulse<4>(p, "peak"));
    }
  }
  if (r.Has("payload_pulses")) {
    for (JsonReader p : r.Objects("payload_pulses")) {
      d.payload_pulses.push_back(ReadPulse<3>(p, "peak_N"));
    }
  }
  return d;
}

std::vector<double> DefaultWindows(const Disturbances& d, double duration) {
  std::vector<double> starts = {0.0};
  for (const auto& p : d.payload_pulses) starts.push_back(p.start_s);
  for (const auto& p : d.generalized_pulses) starts.push_back(p.start_s);
  std::sort(starts.begin(), starts.end());
  starts.erase(std::unique(starts.begin(), starts.end()), starts.end());
  starts.erase(
      std::remove_if(starts.begin(), starts.end(), [&](double t) { return t >= duration; }),
      starts.end());
  return starts;
}

// The members of a scenario that mean something to another document (json_document.hpp):
// gain_overrides is a merge patch onto the gain set (its nulls are kept, they delete there), and a
// file that changes the ship model replaces the ship section, dropping the other model's keys.
MergeRules ScenarioRules() {
  return MergeRules{{"/gain_overrides"}, {"/ship/model"}};
}

// A bare extends name of a file of that kind is a shipped file of that kind; an unknown one says
// why (UnknownShippedReason) and which kind the file holding it looks like (a copy of a shipped
// gain set, extending "paper-saturated", given as a scenario).
LoadOptions NamedFiles(ShippedKind kind) {
  LoadOptions o;
  o.resolve_name = [kind](std::string_view name) { return FindShipped(name, kind); };
  o.unknown_name = [kind](std::string_view name, const std::string& file,
                          const nlohmann::json& own) {
    const DocumentKind expected =
        kind == ShippedKind::kGainSet ? DocumentKind::kGainSet : DocumentKind::kScenario;
    const std::optional<std::string> other = OtherKind(own, expected);
    return UnknownShippedReason(name, kind) + (other ? "; " + file + " looks like " + *other : "");
  };
  return o;
}

LoadOptions NamedScenarios() {
  LoadOptions o = NamedFiles(ShippedKind::kScenario);
  o.rules = ScenarioRules();
  return o;
}

// A scenario is named by its file name without ".json", and the name labels its runs everywhere:
// the HDF5 groups /runs/<scenario>/<controller>, metrics.json, metrics.csv. The rule for `validate`
// and `run` (and a sweep's bases, a tune's training scenarios) alike.
void RequireRunnableName(const std::filesystem::path& path, const std::string& name) {
  if (name == "." || name == "..") {
    throw InputError(path.string(), "",
                     "the scenario name '" + name +
                         "' (the file name without .json) cannot label runs (HDF5 groups "
                         "/runs/<scenario>): rename the file");
  }
  if (const std::optional<std::size_t> bad = InvalidUtf8At(name)) {
    throw InputError(path.string(), "",
                     "the scenario name (the file name without .json) " + NotUtf8(name, *bad) +
                         ": rename the file");
  }
}

// The scenario's document: the file with its `extends` resolved, then the --set overrides.
JsonDocument LoadScenarioDocument(const std::filesystem::path& path,
                                  const std::vector<std::string>& set_overrides) {
  JsonDocument doc = LoadJsonDocument(path, NamedScenarios());
  // A document that is not an object is the file's fault, whatever --set would do to it.
  if (!doc.root.is_object()) {
    throw InputError(path.string(), "",
                     std::string("expected an object, got ") + doc.root.type_name());
  }
  try {
    for (const std::string& s : set_overrides) ApplySetOverride(doc, s);
  } catch (const InputError& e) {
    // '/simulation' does not exist in a gain set, a sweep file or an old metrics.json: say so.
    throw WithKindHint(e, doc, DocumentKind::kScenario);
  }
  return doc;
}

// "metrics": the start of each window, replacing the default windows: 0 first, strictly
// increasing, inside the run.
void ReadMetricsSection(JsonReader& m, Scenario& sc) {
  if (!m.Has("window_starts_s")) return;
  std::vector<double> w = m.Numbers("window_starts_s");
  m.Require(!w.empty() && w.front() == 0.0, "window_starts_s", "must start with 0");
  m.Require(std::is_sorted(w.begin(), w.end()) && std::adjacent_find(w.begin(), w.end()) == w.end(),
            "window_starts_s", "must be strictly increasing");
  m.Require(
      w.back() < sc.simulation.duration_s, "window_starts_s",
      "must lie inside the run (duration_s = " + FormatNumber(sc.simulation.duration_s) + ")");
  sc.window_starts_s = w;
}

// "controllers": the laws the scenario runs, each once; absent, the paper's comparison.
std::vector<ControlLaw> ReadScenarioControllers(JsonReader& root, const JsonDocument& doc) {
  std::vector<ControlLaw> controllers = DefaultControllers();
  if (!root.Has("controllers")) return controllers;
  controllers.clear();
  // A law library's path is relative to the file that lists it.
  const std::filesystem::path base = doc.DirectoryOf("/controllers");
  for (const std::string& name : root.Strings("controllers")) {
    ControlLaw law;
    std::string reason;
    const bool found = ResolveControlLaw(name, base, &law, &reason);
    root.Require(found, "controllers", reason);
    // The message of RunBatch, so `validate` refuses what `run` refuses: two runs would need
    // the same /runs/<scenario>/<controller> group.
    root.Require(std::find(controllers.begin(), controllers.end(), law) == controllers.end(),
                 "controllers", RepeatedControllerReason(name));
    controllers.push_back(law);
  }
  root.Require(!controllers.empty(), "controllers", "must name at least one controller");
  return controllers;
}

// "gain_overrides": the object that patches the gain set, and the file that set each of its
// values (for the gain set's messages).
void ReadGainOverrides(JsonReader& root, const JsonDocument& doc, Scenario& sc) {
  sc.gain_overrides = nlohmann::json::object();
  if (!root.Has("gain_overrides")) return;
  sc.gain_overrides = root.Raw("gain_overrides");
  root.Require(sc.gain_overrides.is_object(), "gain_overrides", "must be an object");
  constexpr std::string_view kOverrides = "/gain_overrides";
  for (auto it = doc.sources.lower_bound(kOverrides); it != doc.sources.end(); ++it) {
    const std::string_view pointer = it->first;
    if (pointer.substr(0, kOverrides.size()) != kOverrides) break;
    if (pointer.size() == kOverrides.size() || pointer[kOverrides.size()] == '/') {
      sc.gain_override_sources.insert(*it);
    }
  }
  // Not listed: inherited from an ancestor, i.e. the file that set the whole document.
  sc.gain_override_sources.emplace(kOverrides, doc.SourceOf(kOverrides));
}

}  // namespace

Scenario LoadScenario(const std::filesystem::path& path,
                      const std::vector<std::string>& set_overrides) {
  const std::string scenario_name = path.stem().string();
  RequireRunnableName(path, scenario_name);
  JsonDocument doc = LoadScenarioDocument(path, set_overrides);

  Scenario sc;
  sc.name = scenario_name;
  sc.file = path.string();
  sc.resolved = doc.root;
  JsonReader root(doc);
  sc.description = root.String("description", "");
  sc.plant = CraneParameters{};
  if (auto r = root.OptionalObject("plant")) sc.plant = ReadValidated(*r, CraneParameters{});
  // The controllers' model defaults to the paper's rig (Sec. IV), never to the true plant:
  // c2-uncertainty changes the truth only.
  sc.nominal = CraneParameters{};
  if (auto r = root.OptionalObject("nominal")) sc.nominal = ReadValidated(*r, CraneParameters{});
  TableSource table_source;
  if (auto r = root.OptionalObject("ship")) sc.ship = ReadShip(*r, &table_source);
  sc.ship_table_file = table_source.csv;
  if (auto r = root.OptionalObject("reference")) sc.reference = ReadValidated(*r, sc.reference);
  if (auto r = root.OptionalObject("disturbances")) sc.disturbances = ReadDisturbances(*r);
  if (auto r = root.OptionalObject("initial")) {
    ReadTableFields(*r, sc.initial_state, InitialStateFields{});
    ValidateAt(*r, [&] { CheckTableRanges(sc.initial_state, InitialStateFields{}); });
  }

  if (auto r = root.OptionalObject("simulation")) {
    JsonReader sim = *r;
    ReadTableFields(sim, sc, SimulationSectionFields{});
    ValidateAt(sim, [&] {
      CheckFieldValue(kSamplePeriodField, std::string(kSamplePeriodField.key), sc.sample_period_s);
      sc.simulation.Validate(sc.sample_period_s);
    });
  }
  CheckShipTableCoverage(table_source, sc);
  if (auto r = root.OptionalObject("sensors")) {
    sc.sensors = ReadValidated(*r, SensorSettings{}, sc.sample_period_s);
  }
  if (auto r = root.OptionalObject("actuator")) sc.actuator = ReadValidated(*r, ActuatorSettings{});
  sc.window_starts_s = DefaultWindows(sc.disturbances, sc.simulation.duration_s);
  if (auto r = root.OptionalObject("metrics")) {
    JsonReader m = *r;
    ReadMetricsSection(m, sc);
  }

  sc.controllers = ReadScenarioControllers(root, doc);
  sc.gains_ref = root.String("gains", "paper-saturated");
  sc.gains_file = root.Has("gains") ? doc.SourceOf("/gains") : sc.file;
  ReadGainOverrides(root, doc, sc);
  FinishWithKindHint(root, doc, DocumentKind::kScenario);
  return sc;
}

namespace {

// Where a gain set is referenced from and what patches it, for the messages.
struct GainSetRequest {
  std::string ref;
  std::filesystem::path base_dir;  // for a relative path
  std::string ref_file;            // the file (or "--set") holding the reference; "" = command line
  std::string ref_pointer;         // "/gains" in a scenario
  const nlohmann::json* overrides = nullptr;
  const std::map<std::string, std::string, std::less<>>* override_sources = nullptr;
  std::string overrides_file;  // for overrides whose source is not listed
  // Applied before the overrides (LoadPatchedGainSet), its values located at patch_pointer.
  const nlohmann::json* patch = nullptr;
  std::string patch_file, patch_pointer;
};

// Loads and validates the gain set of a request.
GainSet LoadRequestedGainSet(const GainSetRequest& request);

// The sections of loaded laws: every object-valued key that names a law library (loaded, or found
// by name on the law search path) read through the law's field table, with the strict reader's
// messages. A key that names no law is left for Finish ("unknown key", did-you-mean); one that
// names a library the loader refuses is refused with the loader's reason.
void ReadLawSections(JsonReader& r, GainSet* gs) {
  for (const std::string& key : r.Keys()) {
    if (!r.value()[key].is_object()) continue;
    ControlLaw law;
    std::string reason;
    const LawLookup found = LookUpControlLaw(key, {}, &law, &reason);
    if (found == LawLookup::kRefused) throw r.Error(key, reason);
    if (found == LawLookup::kUnknown || LawOf(law).plugin == nullptr) continue;
    const PluginGainTable table{LawOf(law).plugin};
    std::vector<double> values = table.law->default_gains;
    JsonReader section = r.Object(key);
    ReadTableFields(section, values, table);
    ValidateAt(section, [&] { CheckTableRanges(values, table); });
    gs->law_gains.emplace(key, std::move(values));
  }
}

}  // namespace

GainSet LoadGainSet(const std::string& ref, const std::filesystem::path& base_dir,
                    const nlohmann::json& overrides) {
  GainSetRequest request;
  request.ref = ref;
  request.base_dir = base_dir;
  request.overrides = &overrides;
  return LoadRequestedGainSet(request);
}

namespace {

// The request of a scenario's gain set: its own "gains", or `gains` (`run --gains`) when not
// empty, patched with its gain_overrides.
GainSetRequest ScenarioRequest(const Scenario& scenario, const std::string& gains) {
  GainSetRequest request;
  if (gains.empty()) {
    request.ref = scenario.gains_ref;
    // Relative to the folder of the file that names it; a --set value to the working directory.
    if (scenario.gains_file != "--set") {
      request.base_dir = std::filesystem::path(scenario.gains_file).parent_path();
    }
    request.ref_file = scenario.gains_file;
    request.ref_pointer = "/gains";
  } else {
    request.ref = gains;  // --gains: relative to the working directory
    request.ref_file = "--gains";
  }
  request.overrides = &scenario.gain_overrides;
  request.override_sources = &scenario.gain_override_sources;
  request.overrides_file = scenario.file;
  return request;
}

}  // namespace

GainSet LoadGainSet(const Scenario& scenario, const std::string& gains) {
  return LoadRequestedGainSet(ScenarioRequest(scenario, gains));
}

GainSet LoadPatchedGainSet(const Scenario& scenario, const std::string& gains,
                           const nlohmann::json& patch, const std::string& patch_file,
                           const std::string& patch_pointer) {
  GainSetRequest request = ScenarioRequest(scenario, gains);
  request.patch = &patch;
  request.patch_file = patch_file;
  request.patch_pointer = patch_pointer;
  return LoadRequestedGainSet(request);
}

namespace {

GainSet LoadRequestedGainSet(const GainSetRequest& request) {
  const std::string& ref = request.ref;
  const bool bare = IsShippedName(ref);
  const std::filesystem::path path = ResolveReference(ref, request.base_dir, ShippedKind::kGainSet);
  const LoadOptions options = NamedFiles(ShippedKind::kGainSet);
  if (bare && !FindShipped(ref, ShippedKind::kGainSet)) {
    throw InputError(request.ref_file, request.ref_pointer,
                     UnknownShippedReason(ref, ShippedKind::kGainSet));
  }
  std::error_code missing;
  if (!bare && !request.ref_file.empty() && !std::filesystem::exists(path, missing)) {
    // Named where the reference is ("s.json:/gains", "--gains"), not as a file of its own.
    throw InputError(request.ref_file, request.ref_pointer,
                     "cannot open gain set '" + path.string() + "': No such file or directory");
  }
  JsonDocument doc = LoadJsonDocument(path, options);
  if (request.patch != nullptr && !request.patch->empty()) {
    ApplyMergePatch(doc, *request.patch, {}, request.patch_pointer, request.patch_file);
  }
  if (request.overrides != nullptr && !request.overrides->empty()) {
    // Each patched value stays located in the scenario: "s.json:/gain_overrides/alpha: ...".
    const std::map<std::string, std::string, std::less<>> none;
    ApplyMergePatch(doc, *request.overrides,
                    request.override_sources ? *request.override_sources : none, "/gain_overrides",
                    request.overrides_file);
  }

  GainSet gs;
  gs.name = bare ? ref : path.stem().string();
  gs.file = path.string();
  gs.resolved = doc.root;
  JsonReader r(doc);
  r.Skip("description");
  ReadFields(r, gs.gains);
  ValidateAt(r, [&] { gs.gains.Validate(); });
  ReadLawSections(r, &gs);
  FinishWithKindHint(r, doc, DocumentKind::kGainSet);
  return gs;
}

}  // namespace

std::vector<double> GainSet::LawGainsOf(ControlLaw law) const {
  const LawSpec& spec = LawOf(law);
  if (spec.plugin == nullptr) return {};
  const auto it = law_gains.find(spec.name);
  return it == law_gains.end() ? spec.plugin->default_gains : it->second;
}

void CheckLawStarts(const Scenario& sc, const GainSet& gains, ControlLaw law) {
  const LawSpec& spec = LawOf(law);
  if (spec.plugin == nullptr || !spec.plugin->shipped) return;
  ControllerGains common = gains.gains;
  common.nominal = sc.nominal;
  common.sample_period_s = sc.sample_period_s;
  const LawRun run(law, common, gains.LawGainsOf(law));
  if (run.ok()) return;
  // The key the message names first ("<key>: ..." or, for one axis, "<key>/0: ..."), when it is
  // one of the law's fields.
  const std::string& message = run.init_message();
  std::string key;
  for (const PluginField& f : spec.plugin->fields) {
    const std::string_view k = f.spec.key;
    if (message.size() <= k.size() || message.compare(0, k.size(), k) != 0) continue;
    if (message[k.size()] == ':') key = k;
    if (f.per_axis && message.size() > k.size() + 2 && message[k.size()] == '/' &&
        (message[k.size() + 1] == '0' || message[k.size() + 1] == '1') &&
        message[k.size() + 2] == ':') {
      key = message.substr(0, k.size() + 2);
    }
  }
  const std::string section = "/" + std::string(spec.name);
  const std::string pointer = key.empty() ? section : section + "/" + key;
  std::string file = gains.file;
  std::string at = pointer;
  // Set by the scenario's gain_overrides (or --set): the value, or the object above it, that did.
  for (std::string p = "/gain_overrides" + pointer;
       p.size() > std::string("/gain_overrides").size(); p.erase(p.rfind('/'))) {
    const auto source = sc.gain_override_sources.find(p);
    if (source != sc.gain_override_sources.end()) {
      file = source->second;
      at = "/gain_overrides" + pointer;
      break;
    }
  }
  throw InputError(file, at,
                   "law '" + std::string(spec.name) + "' refuses these gains for scenario '" +
                       sc.name + "' (its nominal crane, T_s = " + FormatNumber(sc.sample_period_s) +
                       " s): " + message);
}

ClosedLoopProblem MakeProblem(const Scenario& sc, const Plant& plant, ControlLaw law,
                              const GainSet& gains) {
  ClosedLoopProblem p;
  p.plant = &plant;
  p.law = law;
  p.gains = gains.gains;
  if (LawOf(law).plugin != nullptr) p.law_gains = gains.LawGainsOf(law);
  p.gains.nominal = sc.nominal;
  p.gains.sample_period_s = sc.sample_period_s;
  p.reference = sc.reference;
  p.simulation = sc.simulation;
  p.initial_state = sc.initial_state;
  p.sensors = sc.sensors;
  p.actuator = sc.actuator;
  return p;
}

}  // namespace cranebench
