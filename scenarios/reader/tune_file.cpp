#include "scenarios/reader/tune_file.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <span>
#include <type_traits>
#include <utility>

#include "controllers/plugin_law.hpp"
#include "core/format.hpp"
#include "json/json_document.hpp"
#include "json/json_reader.hpp"
#include "json/json_support.hpp"
#include "scenarios/reader/field_reader.hpp"
#include "scenarios/reader/sweep_file.hpp"

namespace cranebench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// At most this many training runs per evaluation: each evaluation is one batch of them.
constexpr std::size_t kMaxTrainingRuns = 10000;

// A gain-set key a tune may search: the gain table's tunable keys (controllers/controller.hpp)
// with the laws that use them. Its value in the starting gain set starts the search when the tune
// file gives none.
struct TunableGain {
  std::string_view key;
  bool pair;
  LawMask laws;
  // A loaded law's field (controllers/plugin_law.hpp): its gain-set section (the law's name) and
  // its first slot in the law's gain vector. Empty for a built-in gain.
  std::string_view section;
  std::size_t slot = 0;

  // The key's value in `gs` for `law`: a pair, or a number in [0] (NaN in [1]).
  Vec2 Value(const GainSet& gs, ControlLaw law) const {
    Vec2 value = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
    if (!section.empty()) {
      const std::vector<double> gains = gs.LawGainsOf(law);
      value[0] = gains[slot];
      if (pair) value[1] = gains[slot + 1];
      return value;
    }
    VisitFields(gs.gains, [&](const FieldSpec& spec, const auto& member) {
      using T = std::remove_cvref_t<decltype(member)>;
      if (spec.key != key) return;
      if constexpr (std::is_same_v<T, Vec2>) {
        value = member;
      } else if constexpr (std::is_same_v<T, double>) {
        value[0] = member;
      }
    });
    return value;
  }
};

const std::vector<TunableGain>& TunableGains() {
  static const std::vector<TunableGain> gains = [] {
    std::vector<TunableGain> out;
    const ControllerGains defaults;
    VisitFields(defaults, [&](const FieldSpec& spec, const auto& member) {
      using T = std::remove_cvref_t<decltype(member)>;
      // A tunable gain is a number or a per-axis pair (the table test checks none is left out).
      if constexpr (std::is_same_v<T, double> || std::is_same_v<T, Vec2>) {
        if (spec.tunable) out.push_back({spec.key, std::is_same_v<T, Vec2>, spec.laws, {}, 0});
      }
    });
    return out;
  }();
  return gains;
}

// Gain-set keys that are not gains of a law, and why (the table's reason; a bool is a switch).
const std::map<std::string, std::string, std::less<>>& UntunableKeys() {
  static const std::map<std::string, std::string, std::less<>> keys = [] {
    std::map<std::string, std::string, std::less<>> out;
    const ControllerGains defaults;
    VisitFields(defaults, [&](const FieldSpec& spec, const auto& member) {
      using T = std::remove_cvref_t<decltype(member)>;
      if (spec.tunable) return;
      if constexpr (std::is_same_v<T, bool>) {
        out.emplace(spec.key, "is a switch, not a number: set it in the gain set");
      } else {
        out.emplace(spec.key, std::string(spec.not_tunable_because) +
                                  ": not a gain to tune (set it in the starting gain set)");
      }
    });
    return out;
  }();
  return keys;
}

// The keys a tune of `law` may search: the gain table's for a built-in law, the law's tunable
// fields for a loaded one (made once per law; the table's rows never move).
const std::vector<TunableGain>& TunableGainsOf(ControlLaw law) {
  const PluginLaw* plugin = LawOf(law).plugin;
  if (plugin == nullptr) return TunableGains();
  static std::mutex mutex;
  static std::map<const PluginLaw*, std::vector<TunableGain>> tables;
  std::lock_guard<std::mutex> lock(mutex);
  auto [it, added] = tables.try_emplace(plugin);
  if (added) {
    for (const PluginField& f : plugin->fields) {
      if (f.spec.tunable)
        it->second.push_back({f.spec.key, f.per_axis, 0, LawOf(law).name, f.slot});
    }
  }
  return it->second;
}

// A loaded law's fields that are not tunable, and why (UntunableKeys for the built-in laws).
std::map<std::string, std::string, std::less<>> UntunableKeysOf(ControlLaw law) {
  const PluginLaw* plugin = LawOf(law).plugin;
  if (plugin == nullptr) return UntunableKeys();
  std::map<std::string, std::string, std::less<>> out;
  for (const PluginField& f : plugin->fields) {
    if (!f.spec.tunable) {
      out.emplace(f.spec.key, std::string(f.spec.not_tunable_because) +
                                  ": not a gain to tune (set it in the starting gain set)");
    }
  }
  return out;
}

bool UsedBy(const TunableGain& gain, ControlLaw law) {
  return !gain.section.empty() || (law.built_in() && (gain.laws & LawBits({law})) != 0);
}

std::string KeysOf(ControlLaw law) {
  std::string out;
  for (const TunableGain& g : TunableGainsOf(law)) {
    if (UsedBy(g, law)) out += (out.empty() ? "" : ", ") + std::string(g.key);
  }
  return out;
}

[[noreturn]] void FailAt(const JsonDocument& doc, const std::string& pointer, std::string reason) {
  throw InputError(doc.SourceOf(pointer), pointer, std::move(reason));
}

std::string OneOf(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "'" : ", '") + n + "'";
  return out;
}

// A bound or start: one number (every searched axis), or for a pair searched on both axes [x, y].
// Returns one value per parameter of the key and the pointer of each.
std::vector<std::pair<double, std::string>> ReadPerAxis(JsonReader& r, std::string_view key,
                                                        std::size_t parameters) {
  const std::string pointer = r.PointerTo(key);
  if (r.Has(key) && r.value().at(std::string(key)).is_array()) {
    if (parameters != 2) {
      r.Fail(key, "expected a number (one value for this key), got array");
    }
    const std::vector<double> v = r.Numbers(key, 2);
    return {{v[0], AppendPointer(pointer, 0)}, {v[1], AppendPointer(pointer, 1)}};
  }
  const double v = r.Number(key);
  return std::vector<std::pair<double, std::string>>(parameters, {v, pointer});
}

struct KeyEntry {
  const TunableGain* gain;
  std::vector<TuneParameter> parameters;
  std::vector<std::string> min_pointers, max_pointers, start_pointers;
  bool start_given = false;
};

// The row of `name` among the keys a tune of `law` may search. Refuses a gain-set key that is not
// tunable (with the table's reason), a name that is no tunable key (with the nearest one) and a
// gain of another law.
const TunableGain& FindTunableGain(const JsonReader& keys, const std::string& name,
                                   ControlLaw law) {
  const auto& table = TunableGainsOf(law);
  const auto it =
      std::find_if(table.begin(), table.end(), [&](const TunableGain& g) { return name == g.key; });
  if (it == table.end()) {
    const auto untunable = UntunableKeysOf(law);
    if (const auto why = untunable.find(name); why != untunable.end()) {
      keys.Fail(name, "'" + name + "' " + why->second);
    }
    std::vector<std::string> known;
    for (const TunableGain& g : table) known.emplace_back(g.key);
    keys.Fail(name, "unknown gain-set key '" + name + "' (tunable: " + OneOf(known) + ")" +
                        Suggestion(name, known));
  }
  if (!UsedBy(*it, law)) {
    keys.Fail(name, "'" + name + "' is not a gain of " + std::string(ControlLawName(law)) +
                        " (its keys: " + KeysOf(law) + ")");
  }
  return *it;
}

// The parameters one key searches, by its "axes" and "scale": a number is one parameter; a pair
// is one per axis ("both"), one value on both ("tied") or one axis, the other kept at its value in
// the starting gain set. Bounds and start are read after.
std::vector<TuneParameter> ParametersOf(JsonReader& k, const TunableGain& gain,
                                        const std::string& name, const std::string& pointer,
                                        const GainSet& start_gains, ControlLaw law) {
  const std::string axes = gain.pair ? k.Enum("axes", {"both", "tied", "x", "y"}, "both") : "";
  if (!gain.pair && k.Has("axes")) k.Fail("axes", "'" + name + "' is one number, not a pair");
  const std::string scale = k.Enum("scale", {"linear", "log"}, "linear");
  std::vector<TuneParameter> ps;
  const auto make = [&](int axis, bool tied, std::string pname) {
    TuneParameter p;
    p.key = name;
    p.section = std::string(gain.section);
    p.axis = axis;
    p.tied = tied;
    p.name = std::move(pname);
    p.pointer = pointer;
    p.scale = scale == "log" ? TuneScale::kLog : TuneScale::kLinear;
    ps.push_back(std::move(p));
  };
  if (!gain.pair) {
    make(-1, false, name);
  } else if (axes == "both") {
    make(0, false, name + "/0");
    make(1, false, name + "/1");
  } else if (axes == "tied") {
    make(-1, true, name);
  } else {
    const int axis = axes == "x" ? 0 : 1;
    make(axis, false, name + "/" + std::to_string(axis));
  }
  if (ps.size() == 1 && ps[0].axis >= 0)
    ps[0].other_axis = gain.Value(start_gains, law)[1 - ps[0].axis];
  return ps;
}

// Each parameter's "min" and "max", with where each is written; refuses empty bounds and a log
// scale whose bounds reach 0.
void ReadBounds(JsonReader& k, const JsonDocument& doc, KeyEntry& entry) {
  std::vector<TuneParameter>& ps = entry.parameters;
  const auto mins = ReadPerAxis(k, "min", ps.size());
  const auto maxs = ReadPerAxis(k, "max", ps.size());
  for (std::size_t j = 0; j < ps.size(); ++j) {
    ps[j].min = mins[j].first;
    ps[j].max = maxs[j].first;
    entry.min_pointers.push_back(mins[j].second);
    entry.max_pointers.push_back(maxs[j].second);
    if (!(ps[j].max > ps[j].min)) {
      FailAt(doc, maxs[j].second,
             "must be > min (" + FormatNumber(ps[j].min) + "): the bounds of '" + ps[j].name +
                 "' are empty, got " + FormatNumber(ps[j].max));
    }
    if (ps[j].scale == TuneScale::kLog && !(ps[j].min > 0.0)) {
      FailAt(doc, mins[j].second,
             "a log scale needs min > 0, got " + FormatNumber(ps[j].min) +
                 " (use \"scale\": \"linear\" for bounds that reach 0 or below)");
    }
  }
}

// The start of `p` when the tune file gives none: the key's value in the starting gain set, which
// must be finite and, for tied axes, one value.
double StartFromGainSet(const JsonReader& keys, const std::string& name, const TunableGain& gain,
                        const TuneParameter& p, ControlLaw law, const GainSet& start_gains,
                        const std::string& gains_ref) {
  double v = 0.0;
  if (!gain.pair) {
    v = gain.Value(start_gains, law)[0];
  } else {
    const Vec2 pair = gain.Value(start_gains, law);
    if (p.tied && pair[0] != pair[1]) {
      keys.Fail(name, "tied axes search one value, and the starting gain set '" + gains_ref +
                          "' has two (" + FormatNumber(pair[0]) + ", " + FormatNumber(pair[1]) +
                          "): give 'start'");
    }
    v = pair[p.tied ? 0 : p.axis];
  }
  if (!std::isfinite(v)) {
    keys.Fail(name, "the starting gain set '" + gains_ref + "' has no finite '" + name + "' (" +
                        FormatNumber(v) + ": absent there): give 'start'");
  }
  return v;
}

// Each parameter's start: the key's "start", else the starting gain set's value (then a message
// about the start points at the key).
void ReadStarts(JsonReader& k, const JsonReader& keys, const std::string& name, ControlLaw law,
                const GainSet& start_gains, const std::string& gains_ref, KeyEntry& entry) {
  std::vector<TuneParameter>& ps = entry.parameters;
  if (k.Has("start")) {
    entry.start_given = true;
    const auto starts = ReadPerAxis(k, "start", ps.size());
    for (std::size_t j = 0; j < ps.size(); ++j) {
      ps[j].start = starts[j].first;
      entry.start_pointers.push_back(starts[j].second);
    }
    return;
  }
  for (TuneParameter& p : ps) {
    entry.start_pointers.push_back(p.pointer);
    p.start = StartFromGainSet(keys, name, *entry.gain, p, law, start_gains, gains_ref);
  }
}

// Refuses a start outside its bounds; a start taken from the starting gain set says so.
void CheckStartsInBounds(const JsonDocument& doc, const KeyEntry& entry,
                         const std::string& gains_ref) {
  for (std::size_t j = 0; j < entry.parameters.size(); ++j) {
    const TuneParameter& p = entry.parameters[j];
    if (!(p.start >= p.min && p.start <= p.max)) {
      FailAt(doc, entry.start_pointers[j],
             "the start of '" + p.name + "' (" + FormatNumber(p.start) +
                 (entry.start_given ? "" : ", from the starting gain set '" + gains_ref + "'") +
                 ") is outside its bounds [" + FormatNumber(p.min) + ", " + FormatNumber(p.max) +
                 "]" + (entry.start_given ? "" : ": give 'start' or widen the bounds"));
    }
  }
}

// One key of "keys": its parameters, their bounds and starts, checked against each other.
KeyEntry ReadKey(JsonReader keys, const JsonDocument& doc, const std::string& name, ControlLaw law,
                 const GainSet& start_gains, const std::string& gains_ref) {
  KeyEntry entry;
  entry.gain = &FindTunableGain(keys, name, law);
  JsonReader k = keys.Object(name);
  entry.parameters = ParametersOf(k, *entry.gain, name, keys.PointerTo(name), start_gains, law);
  ReadBounds(k, doc, entry);
  ReadStarts(k, keys, name, law, start_gains, gains_ref, entry);
  CheckStartsInBounds(doc, entry, gains_ref);
  return entry;
}

// The value of each parameter at the starting point.
std::vector<double> StartValues(const std::vector<TuneParameter>& parameters) {
  std::vector<double> v;
  for (const TuneParameter& p : parameters) v.push_back(p.start);
  return v;
}

// Every bound is a value the gain set accepts, and so is every corner of every pair of
// parameters: the loader's Validate decides (see the top of tune_file.hpp).
void CheckBoundsWithTheLoader(const TuneDefinition& t, const std::vector<KeyEntry>& entries,
                              const std::string& file) {
  struct Bound {
    std::size_t parameter;
    bool max;
    std::string pointer;
  };
  std::vector<Bound> bounds;
  std::size_t index = 0;
  for (const KeyEntry& e : entries) {
    for (std::size_t j = 0; j < e.parameters.size(); ++j, ++index) {
      bounds.push_back({index, false, e.min_pointers[j]});
      bounds.push_back({index, true, e.max_pointers[j]});
    }
  }
  const std::vector<double> start = StartValues(t.parameters);
  const auto reason_at = [&](const std::vector<double>& values) -> std::optional<std::string> {
    try {
      (void)LoadGainSet(t.gains, {}, TuneGainPatch(t, values));
    } catch (const InputError& e) {
      // The value sits at /gain_overrides/<key> of the patched document: name the key alone.
      std::string key = e.pointer();
      if (key.rfind("/gain_overrides", 0) == 0)
        key = key.substr(std::string("/gain_overrides").size());
      return (key.empty() ? std::string() : key.substr(1) + ": ") + e.reason();
    }
    return std::nullopt;
  };
  for (const Bound& b : bounds) {
    const TuneParameter& p = t.parameters[b.parameter];
    std::vector<double> values = start;
    values[b.parameter] = b.max ? p.max : p.min;
    if (const auto why = reason_at(values)) {
      throw InputError(file, b.pointer,
                       "'" + p.name + "' = " + FormatNumber(values[b.parameter]) +
                           " is refused by the gain set: " + *why);
    }
  }
  for (std::size_t a = 0; a < t.parameters.size(); ++a) {
    for (std::size_t b = a + 1; b < t.parameters.size(); ++b) {
      for (int corner = 0; corner < 4; ++corner) {
        const TuneParameter& pa = t.parameters[a];
        const TuneParameter& pb = t.parameters[b];
        std::vector<double> values = start;
        values[a] = (corner & 1) ? pa.max : pa.min;
        values[b] = (corner & 2) ? pb.max : pb.min;
        if (const auto why = reason_at(values)) {
          throw InputError(file, pb.pointer,
                           "the gain set is invalid at a corner of the bounds, '" + pa.name +
                               "' = " + FormatNumber(values[a]) + " with '" + pb.name +
                               "' = " + FormatNumber(values[b]) + ": " + *why);
        }
      }
    }
  }
}

TuneObjective ReadObjective(std::optional<JsonReader> r) {
  TuneObjective o;
  if (!r) return o;
  o = ReadRanged(*r, o);
  o.threshold_name = std::string(ChoiceName(kTuneThresholdNames, o.threshold));
  return o;
}

// Training scenarios: names or files, or {"sweep": file}.
void ReadTraining(JsonReader& root, const JsonDocument& doc, TuneDefinition& t) {
  const json& raw = root.Raw("training");
  const bool integrator_first = !t.integrator.is_null();
  std::vector<std::string> set = t.set;
  if (integrator_first) {
    set.insert(set.begin(), std::string(kIntegratorPointer) + "=" + t.integrator.dump());
  }
  if (raw.is_object()) {
    JsonReader training = root.Object("training");
    const std::string ref = training.String("sweep");
    const fs::path path =
        ResolveReference(ref, doc.DirectoryOf("/training/sweep"), ShippedKind::kScenario);
    std::error_code ec;
    if (!fs::exists(path, ec))
      FailAt(doc, "/training/sweep", "cannot open '" + path.string() + "'");
    const SweepDefinition sweep = LoadSweep(path);
    if (!sweep.gains_ref.empty()) {
      FailAt(doc, "/training/sweep",
             "the sweep '" + path.string() + "' sets \"gains\" ('" + sweep.gains_ref +
                 "'): a training sweep runs the tuned gain set, remove it there");
    }
    t.training_sweep = path.string();
    const std::vector<SweepPoint> points = ExpandSweep(sweep);
    if (points.size() > kMaxTrainingRuns) {
      FailAt(doc, "/training/sweep",
             "the sweep has " + std::to_string(points.size()) + " points, more than " +
                 std::to_string(kMaxTrainingRuns) + " training runs per evaluation");
    }
    for (const SweepPoint& p : points) {
      std::vector<std::string> overrides = p.overrides;
      overrides.insert(overrides.end(), set.begin(), set.end());
      const SweepBase& base = sweep.bases[p.base];
      try {
        t.training.push_back(LoadScenario(base.path, overrides));
      } catch (const InputError& e) {
        FailAt(
            doc, "/training/sweep",
            "point " + p.name + " (base '" + base.name + "'): " + OverrideErrorText(e, overrides));
      }
      t.training.back().name = base.name + "." + p.name;
    }
    return;
  }
  std::vector<std::pair<std::string, std::string>> refs;  // ref, pointer
  if (raw.is_string()) {
    refs.emplace_back(raw.get<std::string>(), "/training");
  } else if (raw.is_array() && !raw.empty()) {
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const std::string pointer = AppendPointer("/training", i);
      if (!raw[i].is_string()) {
        FailAt(doc, pointer, "expected a string, got " + std::string(raw[i].type_name()));
      }
      refs.emplace_back(raw[i].get<std::string>(), pointer);
    }
  } else {
    FailAt(doc, "/training",
           "expected a scenario (shipped name or file), a non-empty list of them or {\"sweep\": "
           "file}, got " +
               (raw.is_array() ? std::string("an empty array") : std::string(raw.type_name())));
  }
  if (refs.size() > kMaxTrainingRuns) {
    FailAt(doc, "/training",
           "more than " + std::to_string(kMaxTrainingRuns) + " training runs per evaluation");
  }
  std::set<std::string> names;
  for (const auto& [ref, pointer] : refs) {
    const fs::path path = ResolveScenarioFile(ref, doc, pointer);
    const std::string name = path.stem().string();
    if (!names.insert(name).second) {
      FailAt(doc, pointer,
             "training scenario '" + name + "' given twice (scenarios are named by file stem)");
    }
    t.training.push_back(
        LoadScenarioWithSet(path, set, integrator_first, doc, "training scenario '" + name + "'"));
  }
}

// The "search" section against the budget and the number of parameters: the seed and the two
// stages.
void ReadSearch(std::optional<JsonReader> r, TuneDefinition& t) {
  TuneSearchSection search;
  // 60 % of the budget after the start point to the global stage, the rest to the local one.
  search.global.evaluations = static_cast<std::int64_t>((t.evaluations - 1) * 3 / 5);
  if (r) {
    const nlohmann::json& raw = r->value();
    const bool population_given = raw.contains("global") && raw.at("global").is_object() &&
                                  raw.at("global").contains("population");
    ReadFields(*r, search);
    ValidateAt(*r, [&] {
      search.Validate(static_cast<std::int64_t>(t.evaluations), t.parameters.size(),
                      population_given);
    });
  }
  t.seed = static_cast<std::uint64_t>(search.seed);
  t.global.algorithm = ChoiceName(kGlobalTuneAlgorithmNames, search.global.algorithm);
  t.global.evaluations = static_cast<std::size_t>(search.global.evaluations);
  t.global.population = static_cast<std::size_t>(search.global.population);
  t.local.algorithm = ChoiceName(kLocalTuneAlgorithmNames, search.local.algorithm);
  t.local.xtol = search.local.xtol;
  t.local.initial_step = search.local.initial_step;
}

void ReadBudget(std::optional<JsonReader> r, TuneDefinition& t) {
  if (!r) return;
  const TuneBudgetSection budget = ReadRanged(*r, TuneBudgetSection{});
  t.evaluations = static_cast<std::size_t>(budget.evaluations);
  if (!std::isnan(budget.wall_time_s)) t.wall_time_s = budget.wall_time_s;
}

nlohmann::ordered_json ResolvedDefinition(const TuneDefinition& t) {
  nlohmann::ordered_json r;
  r["law"] = ControlLawName(t.law);
  // A loaded law: which library (a log of another library's law is not this tune's).
  if (const PluginLaw* plugin = LawOf(t.law).plugin) r["law_library"] = plugin->path.string();
  r["gains"] = t.start_gains;
  r["training"] = nlohmann::ordered_json::array();
  for (const Scenario& sc : t.training) {
    nlohmann::ordered_json s;
    s["name"] = sc.name;
    s["scenario"] = sc.resolved;
    if (!sc.ship_table_file.empty()) {
      // The record is named, not contained, in the resolved document: its bytes count too.
      s["ship_table_hash"] = Fnv1a64Hex(ReadUserFile(sc.ship_table_file, std::size_t{64} << 20));
    }
    r["training"].push_back(std::move(s));
  }
  r["parameters"] = nlohmann::ordered_json::array();
  for (const TuneParameter& p : t.parameters) {
    r["parameters"].push_back({{"name", p.name},
                               {"min", p.min},
                               {"max", p.max},
                               {"scale", p.scale == TuneScale::kLog ? "log" : "linear"},
                               {"start", p.start}});
  }
  const TuneObjective& o = t.objective;
  r["objective"] = {{"threshold", o.threshold_name},
                    {"chattering_limit_N_per_s", o.chattering_limit_N_per_s},
                    {"chattering_weight_s", o.chattering_weight_s},
                    {"tracking_limit_m", o.tracking_limit_m},
                    {"tracking_weight_s", o.tracking_weight_s},
                    {"failure_weight_s", o.failure_weight_s}};
  r["search"] = {{"seed", t.seed},
                 {"global",
                  {{"algorithm", t.global.algorithm},
                   {"evaluations", t.global.evaluations},
                   {"population", t.global.population}}},
                 {"local",
                  {{"algorithm", t.local.algorithm},
                   {"xtol", t.local.xtol},
                   {"initial_step", t.local.initial_step}}}};
  r["budget"] = {{"evaluations", t.evaluations}};
  return r;
}

}  // namespace

double TuneParameter::ValueAt(double u) const {
  // The start point is the start value exactly, not its image through exp and log.
  if (u == UnitOf(start)) return start;
  if (u <= 0.0) return min;
  if (u >= 1.0) return max;
  const double v = scale == TuneScale::kLog
                       ? std::exp(std::log(min) + u * (std::log(max) - std::log(min)))
                       : min + u * (max - min);
  return std::clamp(v, min, max);
}

double TuneParameter::UnitOf(double value) const {
  const double u = scale == TuneScale::kLog
                       ? (std::log(value) - std::log(min)) / (std::log(max) - std::log(min))
                       : (value - min) / (max - min);
  return std::clamp(u, 0.0, 1.0);
}

namespace {

std::vector<std::string> NamesOf(std::span<const FieldChoice> choices) {
  std::vector<std::string> names;
  for (const FieldChoice& c : choices) names.emplace_back(c.name);
  return names;
}

}  // namespace

const std::vector<std::string>& GlobalTuneAlgorithms() {
  static const std::vector<std::string> names = NamesOf(kGlobalTuneAlgorithmNames);
  return names;
}

const std::vector<std::string>& LocalTuneAlgorithms() {
  static const std::vector<std::string> names = NamesOf(kLocalTuneAlgorithmNames);
  return names;
}

void TuneSearchSection::Validate(std::int64_t budget, std::size_t parameters,
                                 bool population_given) const {
  CheckFieldRanges(*this);
  if (global.evaluations < 0 || global.evaluations > budget - 1) {
    throw ParameterError("global/evaluations",
                         "must be in [0, " + std::to_string(budget - 1) +
                             "] (the budget less the start point's evaluation), got " +
                             std::to_string(global.evaluations));
  }
  const std::string_view algorithm = ChoiceName(kGlobalTuneAlgorithmNames, global.algorithm);
  if (population_given && algorithm.rfind("GN_DIRECT", 0) == 0) {
    throw ParameterError("global/population",
                         std::string(algorithm) + " has no population: remove 'population'");
  }
  const std::int64_t floor = static_cast<std::int64_t>(parameters) + 1;
  if (global.population != 0 && (global.population < floor || global.population > 100000)) {
    throw ParameterError("global/population",
                         "must be 0 (NLopt's default) or in [parameters + 1, 100000] = [" +
                             std::to_string(floor) + ", 100000], got " +
                             std::to_string(global.population));
  }
  // NLopt's BOBYQA refuses a first step of more than half the width of the bounds ("insufficient
  // space between the bounds"), 1 on the unit cube; the other local algorithms take up to 1.
  if (local.algorithm == LocalTuneAlgorithm::kBobyqa && local.initial_step > 0.5) {
    throw ParameterError("local/initial_step",
                         "LN_BOBYQA needs initial_step <= 0.5 (half the unit cube's width), got " +
                             FormatNumber(local.initial_step));
  }
}

json TuneGainPatch(const TuneDefinition& t, const std::vector<double>& values) {
  json patch = json::object();
  for (std::size_t j = 0; j < t.parameters.size(); ++j) {
    const TuneParameter& p = t.parameters[j];
    const double v = values[j];
    // A loaded law's gain lives in the law's section.
    json& target = p.section.empty() ? patch : patch[p.section];
    if (p.axis < 0 && !p.tied) {
      target[p.key] = v;
    } else if (p.tied) {
      target[p.key] = json::array({v, v});
    } else {
      // The axis not searched keeps the starting gain set's value (a pair searched on both axes
      // sets it with its other parameter).
      if (!target.contains(p.key)) target[p.key] = json::array({p.other_axis, p.other_axis});
      target[p.key][static_cast<std::size_t>(p.axis)] = v;
    }
  }
  return patch;
}

GainSet LoadTuneGainSet(const TuneDefinition& t, const Scenario& scenario, const json& patch) {
  return LoadPatchedGainSet(scenario, t.gains, patch, t.file, "/keys");
}

namespace {

// The tune's `law`: a built-in law's name, or a law library (path relative to the file that names
// it, or an installed name: controllers/plugin_law.hpp); refused when `tune` cannot search it.
ControlLaw ReadTuneLaw(JsonReader& root, const JsonDocument& doc) {
  ControlLaw law;
  bool resolved = false;
  if (root.Has("law") && root.value().at("law").is_string()) {
    const std::string name = root.value().at("law").get<std::string>();
    std::string reason;
    const LawLookup found = LookUpControlLaw(name, doc.DirectoryOf("/law"), &law, &reason);
    if (found == LawLookup::kRefused) root.Fail("law", reason);
    if (found == LawLookup::kFound) {
      if (!LawOf(law).untunable_reason.empty()) {
        root.Fail("law", std::string(LawOf(law).untunable_reason));
      }
      root.Skip("law");
      resolved = true;
    }
  }
  if (!resolved) {
    // Missing, not a string, or no law of that name: the reader's message, listing the built-in
    // laws a tune may search.
    (void)ParseControlLaw(root.Enum("law", TunableLawNames()), &law);
  }
  return law;
}

}  // namespace

TuneDefinition LoadTune(const fs::path& path, std::string_view integrator_preset) {
  const JsonDocument doc = LoadJsonDocument(path);
  JsonReader root(doc);
  TuneDefinition t;
  t.file = path.string();
  t.description = root.String("description", "");
  t.law = ReadTuneLaw(root, doc);
  t.gains_ref = root.String("gains", "paper-saturated");
  root.Require(!t.gains_ref.empty(), "gains", "must not be empty");
  const bool bare = IsShippedName(t.gains_ref);
  // From the folder of the file that set it: a parent's "gains" is the parent's file.
  const std::string gains_path =
      ResolveReference(t.gains_ref, doc.DirectoryOf("/gains"), ShippedKind::kGainSet).string();
  std::error_code missing;
  if (bare && !FindShipped(t.gains_ref, ShippedKind::kGainSet)) {
    root.Fail("gains", UnknownShippedReason(t.gains_ref, ShippedKind::kGainSet));
  }
  if (!bare && !fs::exists(gains_path, missing)) {
    root.Fail("gains", "cannot open gain set '" + gains_path + "'");
  }
  t.gains = bare ? t.gains_ref : gains_path;
  const GainSet start = LoadGainSet(t.gains);
  t.start_gains = start.resolved;

  t.set = ReadSetOverrides(root, doc);
  IntegratorRule rule =
      ReadIntegratorRule(root, doc, "tune", "training scenario", integrator_preset);
  t.integrator = std::move(rule.integrator);
  t.integrator_note = std::move(rule.note);

  // Keys, in key order (nlohmann's objects are sorted).
  JsonReader keys = root.Object("keys");
  // A null may delete a key the file extends (tune all but it); a null for a name that is no
  // tunable key of the law stays an unknown key.
  for (const TunableGain& g : TunableGainsOf(t.law)) {
    if (UsedBy(g, t.law)) (void)keys.Has(std::string(g.key));
  }
  const std::vector<std::string> names = keys.Keys();
  if (names.empty()) root.Fail("keys", "must name at least one gain-set key to tune");
  std::vector<KeyEntry> entries;
  for (const std::string& name : names) {
    entries.push_back(ReadKey(keys, doc, name, t.law, start, t.gains_ref));
    for (const TuneParameter& p : entries.back().parameters) t.parameters.push_back(p);
  }

  t.objective = ReadObjective(root.OptionalObject("objective"));
  ReadBudget(root.OptionalObject("budget"), t);
  ReadSearch(root.OptionalObject("search"), t);
  t.local.evaluations = t.evaluations - 1 - t.global.evaluations;
  // The training set last: the keys are checked against it.
  ReadTraining(root, doc, t);
  root.Finish();

  CheckBoundsWithTheLoader(t, entries, doc.SourceOf("/keys"));
  for (const Scenario& sc : t.training) {
    for (const KeyEntry& e : entries) {
      const std::string key(e.gain->key);
      const json& overrides = e.gain->section.empty()
                                  ? sc.gain_overrides
                                  : sc.gain_overrides.value(std::string(e.gain->section), json());
      if (overrides.is_object() && overrides.contains(key)) {
        FailAt(doc, AppendPointer("/keys", key),
               "training scenario '" + sc.name + "' (" + sc.file + ") sets gain_overrides/" + key +
                   ": the tuned value would not reach its runs");
      }
    }
    (void)LoadTuneGainSet(t, sc, TuneGainPatch(t, StartValues(t.parameters)));
  }
  t.resolved = ResolvedDefinition(t);
  t.hash = Fnv1a64Hex(t.resolved.dump());
  return t;
}

}  // namespace cranebench
