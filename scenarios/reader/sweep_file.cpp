#include "scenarios/reader/sweep_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <span>
#include <system_error>
#include <utility>

#include "controllers/plugin_law.hpp"
#include "core/format.hpp"
#include "core/metrics.hpp"
#include "core/random.hpp"
#include "json/json_reader.hpp"
#include "scenarios/reader/field_reader.hpp"

namespace cranebench {

namespace fs = std::filesystem;
using nlohmann::json;

// Shards

std::string Shard::ToString() const {
  return std::to_string(index) + "/" + std::to_string(count);
}

Shard ParseShard(std::string_view text) {
  const auto fail = [&]() -> InputError {
    return InputError("--shard", "",
                      "expected K/N with 0 <= K < N (e.g. 0/4), got '" + std::string(text) + "'");
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) throw fail();
  const auto parse = [&](std::string_view part) {
    std::size_t value = 0;
    const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (part.empty() || ec != std::errc() || ptr != part.data() + part.size()) throw fail();
    return value;
  };
  Shard shard;
  shard.index = parse(text.substr(0, slash));
  shard.count = parse(text.substr(slash + 1));
  if (shard.count == 0 || shard.index >= shard.count) throw fail();
  return shard;
}

namespace {

// Upper bound on the points of one sweep: the plan lists every point.
constexpr std::size_t kMaxPoints = 1000000;

[[noreturn]] void FailAt(const JsonDocument& doc, const std::string& pointer, std::string reason) {
  throw InputError(doc.SourceOf(pointer), pointer, std::move(reason));
}

// The values of a JSON array member that must hold values of any type, non-empty.
std::vector<json> ReadValues(JsonReader& axis, const JsonDocument& doc, bool numbers_only) {
  const json& raw = axis.Raw("values");
  const std::string pointer = axis.PointerTo("values");
  if (!raw.is_array())
    FailAt(doc, pointer, "expected an array, got " + std::string(raw.type_name()));
  if (raw.empty()) FailAt(doc, pointer, "must not be empty");
  std::vector<json> values;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const json& v = raw[i];
    if (v.is_null()) FailAt(doc, AppendPointer(pointer, i), "null is not a sweep value");
    if (numbers_only && !v.is_number()) {
      FailAt(doc, AppendPointer(pointer, i),
             "a 'scale' axis multiplies numbers: expected a number, got " +
                 std::string(v.type_name()));
    }
    values.push_back(v);
  }
  return values;
}

std::vector<json> Linspace(JsonReader& axis, const JsonDocument& doc) {
  const std::vector<double> spec = axis.Numbers("linspace", 3);
  const std::string pointer = AppendPointer(axis.PointerTo("linspace"), 2);
  const double n = spec[2];
  if (n < 1 || n != std::floor(n) || n > static_cast<double>(kMaxPoints)) {
    FailAt(doc, pointer,
           "the number of values must be an integer in [1, 1000000], got " + FormatNumber(n));
  }
  const auto count = static_cast<std::size_t>(n);
  std::vector<json> values;
  for (std::size_t i = 0; i < count; ++i) {
    // The last value is `stop` exactly, not start + (stop − start)·1 with its rounding.
    const double v = i + 1 == count && count > 1
                         ? spec[1]
                         : spec[0] + (spec[1] - spec[0]) * static_cast<double>(i) /
                                         static_cast<double>(count > 1 ? count - 1 : 1);
    values.emplace_back(v);
  }
  return values;
}

RandomAxis ReadRandom(JsonReader random) {
  RandomAxis r;
  const std::string d = random.Enum("distribution", {"uniform", "log-uniform", "normal"});
  if (d == "normal") {
    r.distribution = Distribution::kNormal;
    r.mean = random.Number("mean");
    r.std_dev = random.Positive("std", random.Number("std"));
  } else {
    r.distribution = d == "uniform" ? Distribution::kUniform : Distribution::kLogUniform;
    r.low = random.Number("low");
    r.high = random.Number("high");
    if (r.distribution == Distribution::kLogUniform) random.Positive("low", r.low);
    random.Require(r.high > r.low, "high",
                   "must be > low (" + FormatNumber(r.low) + "), got " + FormatNumber(r.high));
  }
  const auto samples = random.Integer<std::int64_t>("samples");
  random.Require(samples >= 1 && samples <= static_cast<std::int64_t>(kMaxPoints), "samples",
                 "must be in [1, 1000000], got " + std::to_string(samples));
  r.samples = static_cast<std::size_t>(samples);
  return r;
}

SweepAxis ReadAxis(JsonReader axis, const JsonDocument& doc) {
  SweepAxis a;
  const bool one = axis.Has("pointer"), many = axis.Has("pointers");
  if (one && many) axis.Fail("pointers", "give 'pointer' or 'pointers', not both");
  if (!one && !many) axis.Fail("pointer", "missing required key 'pointer' (or 'pointers')");
  std::string list_pointer;
  if (one) {
    a.pointers = {axis.String("pointer")};
    list_pointer = axis.PointerTo("pointer");
  } else {
    a.pointers = axis.Strings("pointers");
    axis.Require(!a.pointers.empty(), "pointers", "must not be empty");
  }
  for (std::size_t k = 0; k < a.pointers.size(); ++k) {
    const std::string where = one ? list_pointer : AppendPointer(axis.PointerTo("pointers"), k);
    const std::string& p = a.pointers[k];
    bool valid = !p.empty() && p[0] == '/';
    if (valid) {
      try {
        (void)json::json_pointer(p);
      } catch (const json::exception&) {
        valid = false;
      }
    }
    if (!valid) {
      FailAt(doc, where,
             "'" + p + "' is not a JSON pointer (RFC 6901, e.g. /plant/payload_mass_kg)");
    }
  }
  a.name = axis.String("name", a.pointers.front());
  axis.Require(!a.name.empty(), "name", "must not be empty");
  ReadFields(axis, a);
  const int sources = int{axis.Has("values")} + int{axis.Has("linspace")} + int{axis.Has("random")};
  if (sources != 1) {
    axis.Fail(sources == 0 ? "values" : "random",
              sources == 0 ? "missing required key 'values' (or 'linspace' or 'random')"
                           : "give exactly one of 'values', 'linspace' and 'random'");
  }
  if (axis.Has("values")) {
    a.values = ReadValues(axis, doc, a.operation == AxisOperation::kScale);
  } else if (axis.Has("linspace")) {
    a.values = Linspace(axis, doc);
  } else {
    a.random = ReadRandom(axis.Object("random"));
  }
  return a;
}

// The same error mapped onto the sweep file: `where` is the sweep member behind the override.
[[noreturn]] void RethrowOverrideError(const InputError& e,
                                       const std::vector<std::string>& overrides,
                                       const JsonDocument& doc, const std::string& where,
                                       const std::string& context) {
  FailAt(doc, where, OverrideErrorText(e, overrides) + " (" + context + ")");
}

std::size_t GridSize(const SweepDefinition& s) {
  std::size_t g = 1;
  for (const SweepAxis& a : s.axes) {
    if (a.is_random()) continue;
    if (a.values.size() > kMaxPoints / g) return kMaxPoints + 1;
    g *= a.values.size();
  }
  return g;
}

std::size_t AxisLength(const SweepAxis& a) {
  return a.is_random() ? a.random->samples : a.values.size();
}

// Points per base (see the top of sweep.hpp).
std::size_t PointsPerBase(const SweepDefinition& s) {
  if (s.mode == SweepMode::kZip) return s.axes.empty() ? 1 : AxisLength(s.axes.front());
  std::size_t samples = 1;
  for (const SweepAxis& a : s.axes) {
    if (a.is_random()) samples = a.random->samples;
  }
  const std::size_t g = GridSize(s);
  return g > kMaxPoints / samples ? kMaxPoints + 1 : g * samples;
}

std::string FormatSetOverride(const std::string& pointer, const json& value) {
  return pointer + "=" + value.dump();
}

// The value at `pointer`, or nullptr when there is none. json::contains alone is not enough: it
// throws (out_of_range 404) for an array index beyond size_t (/controllers/99999999999999999999).
const json* ValueAt(const json& document, const json::json_pointer& pointer) {
  try {
    return document.contains(pointer) ? &document.at(pointer) : nullptr;
  } catch (const json::exception&) {
    return nullptr;
  }
}

// The value an axis writes at one pointer of one base.
json AxisValueAt(const SweepAxis& a, const SweepBase& base, const std::string& pointer,
                 const json& value) {
  if (a.operation == AxisOperation::kSet) return value;
  const json& original = base.resolved.at(json::json_pointer(pointer));
  return json(original.get<double>() * value.get<double>());
}

// What a sweep's metrics.csv already has a column named `name` for ("a fixed column of
// metrics.csv", "the name of a metric"), or "": an axis of that name would be a second column of
// the same name, and a reader by name would take one for the other.
std::string CsvColumnClash(const std::string& name) {
  for (const auto& columns : {std::span<const std::string_view>(kMetricsCsvRunColumns),
                              std::span<const std::string_view>(kMetricsCsvPointColumns)}) {
    if (std::find(columns.begin(), columns.end(), name) != columns.end()) {
      return "a fixed column of metrics.csv";
    }
  }
  return IsMetricName(name) ? "the name of a metric (a column of metrics.csv)" : "";
}

// Whether setting `a` and then `b` (or `b` then `a`) changes one value twice: the same pointer, or
// one inside the other's value.
bool PointersOverlap(const std::string& a, const std::string& b) {
  const auto inside = [](const std::string& outer, const std::string& inner) {
    return inner.size() > outer.size() && inner.compare(0, outer.size(), outer) == 0 &&
           inner[outer.size()] == '/';
  };
  return a == b || inside(a, b) || inside(b, a);
}

// The place of pointer k of axis i in the sweep file.
std::string AxisPointerPlace(const SweepAxis& a, std::size_t i, std::size_t k) {
  const std::string axis_pointer = AppendPointer("/axes", i);
  return a.pointers.size() == 1 ? AppendPointer(axis_pointer, "pointer")
                                : AppendPointer(AppendPointer(axis_pointer, "pointers"), k);
}

// Two axes (or two pointers of one axis) that set the same value: a point would run the last
// value written and still be labelled with both.
void RefuseOverlappingPointers(const SweepDefinition& s, const JsonDocument& doc) {
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    for (std::size_t k = 0; k < s.axes[i].pointers.size(); ++k) {
      const std::string& p = s.axes[i].pointers[k];
      for (std::size_t j = 0; j <= i; ++j) {
        const std::size_t count = j == i ? k : s.axes[j].pointers.size();
        for (std::size_t m = 0; m < count; ++m) {
          const std::string& q = s.axes[j].pointers[m];
          if (!PointersOverlap(p, q)) continue;
          FailAt(doc, AxisPointerPlace(s.axes[i], i, k),
                 "'" + p + "' " + (p == q ? "is" : "overlaps '" + q + "', which is") +
                     " also set by " + (j == i ? "this axis" : "axis '" + s.axes[j].name + "'") +
                     " (at " + AxisPointerPlace(s.axes[j], j, m) +
                     "): a point would run one value and be labelled with both");
        }
      }
    }
  }
}

// Axis names label the outputs: each once, and none a column metrics.csv already has.
void CheckAxisName(const SweepDefinition& s, const JsonDocument& doc, std::size_t i,
                   std::set<std::string>& names) {
  const SweepAxis& a = s.axes[i];
  const std::string axis_pointer = AppendPointer("/axes", i);
  if (!names.insert(a.name).second) {
    FailAt(doc, AppendPointer(axis_pointer, "name"),
           "axis name '" + a.name + "' given twice (names label the outputs)");
  }
  if (const std::string clash = CsvColumnClash(a.name); !clash.empty()) {
    FailAt(doc, AppendPointer(axis_pointer, "name"),
           "axis name '" + a.name + "' is " + clash +
               ": the axis columns follow it in metrics.csv, so name the axis otherwise" +
               (doc.root.at("axes").at(i).contains("name") ? "" : " (give the axis a 'name')"));
  }
}

// Every pointer of axis `i` on every base: a 'scale' axis needs a number there to multiply, any
// other axis a place its first value can be set (a random axis's, 0).
void CheckAxisPointers(const SweepDefinition& s, const JsonDocument& doc, std::size_t i) {
  const SweepAxis& a = s.axes[i];
  const std::string axis_pointer = AppendPointer("/axes", i);
  const std::string pointers_key = a.pointers.size() == 1 ? "pointer" : "pointers";
  for (const SweepBase& base : s.bases) {
    for (std::size_t k = 0; k < a.pointers.size(); ++k) {
      const std::string where = a.pointers.size() == 1
                                    ? AppendPointer(axis_pointer, pointers_key)
                                    : AppendPointer(AppendPointer(axis_pointer, "pointers"), k);
      const std::string& p = a.pointers[k];
      const json::json_pointer jp(p);
      if (a.operation == AxisOperation::kScale) {
        const json* original = ValueAt(base.resolved, jp);
        if (original == nullptr) {
          FailAt(doc, where,
                 "'" + p + "' does not exist in base '" + base.name +
                     "' (a 'scale' axis "
                     "multiplies the base's value)");
        }
        if (!original->is_number()) {
          FailAt(doc, where,
                 "'" + p + "' is a " + std::string(original->type_name()) + " in base '" +
                     base.name + "', a 'scale' axis multiplies a number");
        }
        continue;
      }
      json probe = base.resolved;
      try {
        ApplySetOverride(probe, FormatSetOverride(p, a.is_random() ? json(0.0) : a.values[0]));
      } catch (const InputError& e) {
        FailAt(doc, where, e.reason() + " (in base '" + base.name + "')");
      }
    }
  }
}

// Each grid value of axis `i` alone on each base: a non-physical value is named where it is
// written.
void CheckAxisValues(const SweepDefinition& s, const JsonDocument& doc, std::size_t i) {
  const SweepAxis& a = s.axes[i];
  if (a.is_random()) return;
  const std::string axis_pointer = AppendPointer("/axes", i);
  for (const SweepBase& base : s.bases) {
    for (std::size_t j = 0; j < a.values.size(); ++j) {
      std::vector<std::string> overrides = s.set;
      for (const std::string& p : a.pointers) {
        overrides.push_back(FormatSetOverride(p, AxisValueAt(a, base, p, a.values[j])));
      }
      const bool listed = doc.root.at("axes").at(i).contains("values");
      const std::string where = listed ? AppendPointer(AppendPointer(axis_pointer, "values"), j)
                                       : AppendPointer(axis_pointer, "linspace");
      try {
        (void)LoadPointScenario(s, base, overrides);
      } catch (const InputError& e) {
        RethrowOverrideError(e, overrides, doc, where,
                             "value " + a.values[j].dump() + " on base '" + base.name + "'");
      }
    }
  }
}

// A grid draws every random axis once per point, so they all give the same samples.
void CheckRandomSamplesAgree(const SweepDefinition& s, const JsonDocument& doc) {
  const SweepAxis* first_random = nullptr;
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    const SweepAxis& a = s.axes[i];
    if (!a.is_random()) continue;
    if (first_random == nullptr) {
      first_random = &a;
    } else if (a.random->samples != first_random->random->samples) {
      FailAt(doc, AppendPointer(AppendPointer(AppendPointer("/axes", i), "random"), "samples"),
             "every random axis of a grid sweep draws once per point, so all give the same "
             "samples: axis '" +
                 first_random->name + "' gives " + std::to_string(first_random->random->samples) +
                 ", this one " + std::to_string(a.random->samples));
    }
  }
}

// A zip takes the i-th value of every axis, so they all have the same length.
void CheckZipLengthsAgree(const SweepDefinition& s, const JsonDocument& doc) {
  for (std::size_t i = 1; i < s.axes.size(); ++i) {
    if (AxisLength(s.axes[i]) != AxisLength(s.axes[0])) {
      FailAt(doc, AppendPointer("/axes", i),
             "a zip sweep takes the i-th value of every axis, so all have the same length: "
             "axis '" +
                 s.axes[0].name + "' has " + std::to_string(AxisLength(s.axes[0])) + ", this one " +
                 std::to_string(AxisLength(s.axes[i])));
    }
  }
}

void ValidateAxes(const SweepDefinition& s, const JsonDocument& doc) {
  // The size first, in closed form (the product of the axis lengths): a 10^10-point grid is refused
  // before its values are tried one by one.
  const std::size_t per_base = PointsPerBase(s);
  if (per_base > kMaxPoints / s.bases.size()) {
    FailAt(doc, "/axes", "the sweep has more than " + std::to_string(kMaxPoints) + " points");
  }
  RefuseOverlappingPointers(s, doc);
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    CheckAxisName(s, doc, i, names);
    CheckAxisPointers(s, doc, i);
    CheckAxisValues(s, doc, i);
  }
  if (s.mode == SweepMode::kGrid) {
    CheckRandomSamplesAgree(s, doc);
  } else {
    CheckZipLengthsAgree(s, doc);
  }
}

}  // namespace

fs::path ResolveScenarioFile(const std::string& ref, const JsonDocument& doc,
                             const std::string& pointer) {
  if (IsShippedName(ref)) {
    if (const auto shipped = FindShipped(ref, ShippedKind::kScenario)) return *shipped;
    FailAt(doc, pointer, UnknownShippedReason(ref, ShippedKind::kScenario));
  }
  std::error_code ec;
  const fs::path path = ResolveReference(ref, doc.DirectoryOf(pointer), ShippedKind::kScenario);
  if (!fs::exists(path, ec)) FailAt(doc, pointer, "cannot open '" + path.string() + "'");
  return path;
}

IntegratorRule ReadIntegratorRule(JsonReader& root, const JsonDocument& doc,
                                  std::string_view file_kind, std::string_view each,
                                  std::string_view preset) {
  if (!preset.empty()) {
    (void)ReadIntegratorRule(root, doc, file_kind, each);
    return {IntegratorPreset(preset), "--integrator " + std::string(preset)};
  }
  const std::string each_own = "each " + std::string(each) + "'s";
  IntegratorRule rule{SweepDefaultIntegrator(),
                      "the " + std::string(file_kind) +
                          " default (\"integrator\": \"scenario\" keeps " + each_own + ")"};
  if (!root.Has("integrator")) return rule;
  const json& given = root.Raw("integrator");
  if (given.is_string() && given.get<std::string>() == "scenario") {
    rule.integrator = nullptr;
    rule.note = each_own + " own (\"integrator\": \"scenario\")";
  } else if (given.is_object()) {
    rule.integrator = given;
    rule.note = "the " + std::string(file_kind) + " file's";
  } else {
    FailAt(doc, "/integrator",
           "expected \"scenario\" (" + each_own + " own integrator) or an integrator object, got " +
               (given.is_string() ? "'" + given.get<std::string>() + "'"
                                  : std::string(given.type_name())));
  }
  return rule;
}

std::vector<std::string> ReadSetOverrides(JsonReader& root, const JsonDocument& doc) {
  if (!root.Has("set")) return {};
  std::vector<std::string> set = root.Strings("set");
  for (std::size_t k = 0; k < set.size(); ++k) {
    try {
      CheckSetOverride(set[k]);
    } catch (const InputError& e) {
      FailAt(doc, AppendPointer("/set", k),
             (e.pointer().empty() ? "" : e.pointer() + ": ") + e.reason());
    }
  }
  return set;
}

Scenario LoadScenarioWithSet(const fs::path& path, const std::vector<std::string>& set,
                             bool integrator_first, const JsonDocument& doc,
                             const std::string& context) {
  try {
    return LoadScenario(path, set);
  } catch (const InputError& e) {
    std::string where;
    const std::size_t first_set = integrator_first ? 1 : 0;  // after the injected one
    for (std::size_t k = first_set; k < set.size(); ++k) {
      if (set[k].rfind(e.pointer() + "=", 0) == 0) where = AppendPointer("/set", k - first_set);
    }
    if (where.empty() && integrator_first && e.pointer().rfind(kIntegratorPointer, 0) == 0) {
      // A bad key or value in the file's integrator object.
      FailAt(doc, "/integrator" + e.pointer().substr(std::string(kIntegratorPointer).size()),
             e.reason() + " (" + context + ")");
    }
    if (where.empty() && e.file() != "--set") throw;  // the scenario itself is at fault
    RethrowOverrideError(e, set, doc, where.empty() ? "/set" : where, context);
  }
}

std::string OverrideErrorText(const InputError& e, const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    if (!e.pointer().empty() && o.rfind(e.pointer() + "=", 0) == 0) {
      return e.pointer() + ": " + e.reason();
    }
  }
  return e.file() == "--set" ? e.pointer() + ": " + e.reason() : e.what();
}

Scenario LoadPointScenario(const SweepDefinition& s, const SweepBase& base,
                           const std::vector<std::string>& overrides) {
  Scenario sc = LoadScenario(base.path, overrides);
  (void)LoadGainSet(sc, s.gains);
  return sc;
}

namespace {

// "base": one scenario or a non-empty list of them, each with the pointer it is written at.
std::vector<std::pair<std::string, std::string>> ReadBaseRefs(JsonReader& root,
                                                              const JsonDocument& doc) {
  std::vector<std::pair<std::string, std::string>> base_refs;  // ref, pointer
  const json& base = root.Raw("base");
  if (base.is_string()) {
    base_refs.emplace_back(base.get<std::string>(), "/base");
  } else if (base.is_array() && !base.empty()) {
    for (std::size_t i = 0; i < base.size(); ++i) {
      const std::string pointer = AppendPointer("/base", i);
      if (!base[i].is_string())
        FailAt(doc, pointer, "expected a string, got " + std::string(base[i].type_name()));
      base_refs.emplace_back(base[i].get<std::string>(), pointer);
    }
  } else {
    FailAt(doc, "/base",
           "expected a scenario (shipped name or file) or a non-empty list of them, got " +
               (base.is_array() ? std::string("an empty array") : std::string(base.type_name())));
  }
  return base_refs;
}

// "controllers": the laws every base runs, each once; empty when absent (each base's own list).
std::vector<ControlLaw> ReadSweepControllers(JsonReader& root, const JsonDocument& doc) {
  std::vector<ControlLaw> controllers;
  if (!root.Has("controllers")) return controllers;
  const std::vector<std::string> names = root.Strings("controllers");
  root.Require(!names.empty(), "controllers", "must not be empty (omit it for each base's list)");
  for (std::size_t i = 0; i < names.size(); ++i) {
    ControlLaw law;
    const std::string pointer = AppendPointer("/controllers", i);
    std::string reason;
    if (!ResolveControlLaw(names[i], doc.DirectoryOf(pointer), &law, &reason)) {
      FailAt(doc, pointer, reason);
    }
    if (std::find(controllers.begin(), controllers.end(), law) != controllers.end()) {
      FailAt(doc, AppendPointer("/controllers", i), RepeatedControllerReason(names[i]));
    }
    controllers.push_back(law);
  }
  return controllers;
}

// Loads base `b` with the sweep's --set: its resolved document, the laws it runs and the hashes
// of its scenario and of its gain set.
void LoadBaseScenario(const SweepDefinition& s, const JsonDocument& doc,
                      const std::vector<ControlLaw>& controllers, SweepBase& b) {
  const Scenario sc =
      LoadScenarioWithSet(b.path, s.set, !s.integrator.is_null(), doc, "base '" + b.name + "'");
  b.resolved = sc.resolved;
  b.controllers = controllers.empty() ? sc.controllers : controllers;
  // A table ship's record is named, not contained, in the resolved document: its bytes go into
  // the hash too, so a resume or a merge cannot mix points of two different records.
  std::string hashed = sc.resolved.dump();
  if (!sc.ship_table_file.empty()) {
    hashed += '\0';
    hashed += ReadUserFile(sc.ship_table_file, std::size_t{64} << 20);  // read by the loader too
  }
  b.scenario_hash = Fnv1a64Hex(hashed);
  GainSet gains;
  try {
    gains = LoadGainSet(sc, s.gains);
  } catch (const InputError& e) {
    if (s.gains.empty()) throw;
    FailAt(doc, "/gains", e.what());
  }
  b.gains_hash = Fnv1a64Hex(gains.resolved.dump());
  // On the base's own values: a point that changes the nominal crane or the gains so that a
  // shipped law refuses them fails that point's run, as data.
  for (ControlLaw law : b.controllers) CheckLawStarts(sc, gains, law);
}

// The bases in the order given, each named by its file stem (once) and loaded.
void LoadBases(SweepDefinition& s, const JsonDocument& doc,
               const std::vector<std::pair<std::string, std::string>>& base_refs,
               const std::vector<ControlLaw>& controllers) {
  std::set<std::string> base_names;
  for (const auto& [ref, pointer] : base_refs) {
    SweepBase b;
    b.ref = ref;
    b.path = ResolveScenarioFile(ref, doc, pointer);
    b.name = b.path.stem().string();
    if (!base_names.insert(b.name).second) {
      FailAt(doc, pointer, "base '" + b.name + "' given twice (bases are named by file stem)");
    }
    LoadBaseScenario(s, doc, controllers, b);
    s.bases.push_back(std::move(b));
  }
}

}  // namespace

SweepDefinition LoadSweep(const fs::path& path, std::string_view integrator_preset) {
  const JsonDocument doc = LoadJsonDocument(path);
  JsonReader root(doc);
  SweepDefinition s;
  s.file = path.string();
  s.description = root.String("description", "");
  const std::vector<std::pair<std::string, std::string>> base_refs = ReadBaseRefs(root, doc);
  s.set = ReadSetOverrides(root, doc);
  // The integrator of every point: a sweep is batch work, so by default it runs on the fast path.
  IntegratorRule rule = ReadIntegratorRule(root, doc, "sweep", "base", integrator_preset);
  nlohmann::json integrator = rule.integrator;
  s.integrator_note = std::move(rule.note);
  if (!integrator.is_null()) {
    s.set.insert(s.set.begin(), std::string(kIntegratorPointer) + "=" + integrator.dump());
  }
  s.integrator = integrator;
  const std::vector<ControlLaw> controllers = ReadSweepControllers(root, doc);
  s.gains_ref = root.String("gains", "");
  if (!s.gains_ref.empty()) {
    // RunBatch resolves a bare name itself (and names it in messages as written).
    s.gains = IsShippedName(s.gains_ref)
                  ? s.gains_ref
                  : ResolveReference(s.gains_ref, doc.DirectoryOf("/gains"), ShippedKind::kGainSet)
                        .string();
  }
  const SweepFileSettings settings = ReadRanged(root, SweepFileSettings{});
  s.seed = static_cast<std::uint64_t>(settings.seed);
  s.mode = settings.mode;
  if (root.Has("axes")) {
    for (JsonReader axis : root.Objects("axes")) s.axes.push_back(ReadAxis(axis, doc));
  }
  root.Finish();

  LoadBases(s, doc, base_refs, controllers);
  ValidateAxes(s, doc);
  return s;
}

std::string PointName(std::size_t index, std::size_t total) {
  const std::size_t width = std::max<std::size_t>(4, std::to_string(total - 1).size());
  const std::string digits = std::to_string(index);
  return "p" + std::string(width - std::min(width, digits.size()), '0') + digits;
}

std::vector<SweepPoint> ExpandSweep(const SweepDefinition& s) {
  const std::size_t per_base = PointsPerBase(s);
  std::size_t samples = 1;
  for (const SweepAxis& a : s.axes) {
    if (a.is_random()) samples = a.random->samples;
  }
  const std::size_t total = s.bases.size() * per_base;
  std::vector<SweepPoint> points;
  points.reserve(total);
  for (std::size_t b = 0; b < s.bases.size(); ++b) {
    for (std::size_t k = 0; k < per_base; ++k) {
      SweepPoint pt;
      pt.index = b * per_base + k;
      pt.name = PointName(pt.index, total);
      pt.base = b;
      pt.values.resize(s.axes.size());
      // Grid: the last grid axis varies fastest, the replicate index fastest of all.
      std::size_t g = s.mode == SweepMode::kGrid ? k / samples : k;
      for (std::size_t a = s.axes.size(); a-- > 0;) {
        const SweepAxis& axis = s.axes[a];
        if (axis.is_random()) {
          std::mt19937_64 rng = StreamGenerator(s.seed, pt.index, static_cast<std::uint32_t>(a));
          const RandomAxis& r = *axis.random;
          const double v =
              r.distribution == Distribution::kNormal    ? DrawNormal(rng, r.mean, r.std_dev)
              : r.distribution == Distribution::kUniform ? DrawUniform(rng, r.low, r.high)
                                                         : DrawLogUniform(rng, r.low, r.high);
          pt.values[a] = v;
        } else if (s.mode == SweepMode::kZip) {
          pt.values[a] = axis.values[k];
        } else {
          pt.values[a] = axis.values[g % axis.values.size()];
          g /= axis.values.size();
        }
      }
      pt.overrides = s.set;
      for (std::size_t a = 0; a < s.axes.size(); ++a) {
        for (const std::string& p : s.axes[a].pointers) {
          pt.overrides.push_back(
              FormatSetOverride(p, AxisValueAt(s.axes[a], s.bases[b], p, pt.values[a])));
        }
      }
      points.push_back(std::move(pt));
    }
  }
  return points;
}

// ---------------------------------------------------------------------------------------------
// Point files

}  // namespace cranebench
