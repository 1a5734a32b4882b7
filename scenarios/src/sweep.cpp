#include "scenarios/src/sweep.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/parallel.hpp"
#include "scenarios/src/atomic_file.hpp"
#include "scenarios/src/batch.hpp"
#include "scenarios/src/json_document.hpp"
#include "scenarios/src/scenario.hpp"

namespace cranebench {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

// ---------------------------------------------------------------------------------------------
// Random draws

double UniformUnit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

double DrawUniform(std::mt19937_64& rng, double low, double high) {
  return low + (high - low) * UniformUnit(rng);
}

double DrawLogUniform(std::mt19937_64& rng, double low, double high) {
  const double a = std::log(low), b = std::log(high);
  return std::exp(a + (b - a) * UniformUnit(rng));
}

double DrawNormal(std::mt19937_64& rng, double mean, double std_dev) {
  const double u1 = UniformUnit(rng);
  const double u2 = UniformUnit(rng);
  // 1 − u1 ∈ (0, 1]: the logarithm is finite.
  return mean +
         std_dev * std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::mt19937_64 PointAxisGenerator(std::uint64_t seed, std::size_t point, std::size_t axis) {
  const auto p = static_cast<std::uint64_t>(point);
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(p), static_cast<std::uint32_t>(p >> 32),
                         static_cast<std::uint32_t>(axis)};
  return std::mt19937_64(sequence);
}

// ---------------------------------------------------------------------------------------------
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

std::string Fnv1a64(std::string_view text) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(hash));
  return buffer;
}

std::string TypeName(const json& value) {
  return value.type_name();
}

[[noreturn]] void FailAt(const JsonDocument& doc, const std::string& pointer, std::string reason) {
  throw InputError(doc.SourceOf(pointer), pointer, std::move(reason));
}

// "c1-waves" → the shipped scenario; anything with a '/' or a ".json" suffix → a path relative to
// the sweep file's folder.
fs::path ResolveBase(const std::string& ref, const fs::path& sweep_dir, const JsonDocument& doc,
                     const std::string& pointer) {
  const bool bare = ref.find('/') == std::string::npos &&
                    !(ref.size() > 5 && ref.compare(ref.size() - 5, 5, ".json") == 0);
  std::error_code ec;
  if (bare) {
    const fs::path shipped = ShippedDataDir() / (ref + ".json");
    if (!ref.empty() && fs::exists(shipped, ec)) return shipped;
    std::string known;
    for (const std::string& name : ShippedScenarioNames())
      known += (known.empty() ? "" : ", ") + name;
    FailAt(doc, pointer,
           "unknown shipped scenario '" + ref + "' (shipped: " + known +
               "; a file needs a '/' or a .json suffix)");
  }
  const fs::path path = fs::path(ref).is_absolute() ? fs::path(ref) : sweep_dir / ref;
  if (!fs::exists(path, ec)) FailAt(doc, pointer, "cannot open '" + path.string() + "'");
  return path;
}

// The values of a JSON array member that must hold values of any type, non-empty.
std::vector<json> ReadValues(JsonReader& axis, const JsonDocument& doc, bool numbers_only) {
  const json& raw = axis.Raw("values");
  const std::string pointer = axis.PointerTo("values");
  if (!raw.is_array()) FailAt(doc, pointer, "expected an array, got " + TypeName(raw));
  if (raw.empty()) FailAt(doc, pointer, "must not be empty");
  std::vector<json> values;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const json& v = raw[i];
    if (v.is_null()) FailAt(doc, AppendPointer(pointer, i), "null is not a sweep value");
    if (numbers_only && !v.is_number()) {
      FailAt(doc, AppendPointer(pointer, i),
             "a 'scale' axis multiplies numbers: expected a number, got " + TypeName(v));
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
    FailAt(doc, pointer, "the number of values must be an integer in [1, 1000000], got " + Fmt(n));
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
                   "must be > low (" + Fmt(r.low) + "), got " + Fmt(r.high));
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
  a.operation = axis.Enum("operation", {"set", "scale"}, "set") == "scale" ? AxisOperation::kScale
                                                                           : AxisOperation::kSet;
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

// An InputError of LoadScenario caused by an override, mapped onto the sweep file: `where` is the
// sweep member that produced the override.
// The message of a LoadScenario error caused by one of `overrides`: "pointer: reason" when the
// error is at an overridden value (whichever file the loader names), else the whole message.
std::string OverrideErrorText(const InputError& e, const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    if (!e.pointer().empty() && o.rfind(e.pointer() + "=", 0) == 0) {
      return e.pointer() + ": " + e.reason();
    }
  }
  return e.file() == "--set" ? e.pointer() + ": " + e.reason() : e.what();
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

// A point's scenario and its gain set (RunBatch loads the gain set again, with the same inputs):
// every input error surfaces here, before any run.
Scenario LoadPointScenario(const SweepDefinition& s, const SweepBase& base,
                           const std::vector<std::string>& overrides) {
  Scenario sc = LoadScenario(base.path, overrides);
  (void)LoadGainSet(sc, s.gains);
  return sc;
}

void ValidateAxes(const SweepDefinition& s, const JsonDocument& doc) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    const SweepAxis& a = s.axes[i];
    const std::string axis_pointer = AppendPointer("/axes", i);
    if (!names.insert(a.name).second) {
      FailAt(doc, AppendPointer(axis_pointer, "name"),
             "axis name '" + a.name + "' given twice (names label the outputs)");
    }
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
                   "'" + p + "' is a " + TypeName(*original) + " in base '" + base.name +
                       "', a 'scale' axis multiplies a number");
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
    // Each grid value alone on each base: a non-physical value is named where it is written.
    if (a.is_random()) continue;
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
  if (s.mode == SweepMode::kGrid) {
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
  } else {
    for (std::size_t i = 1; i < s.axes.size(); ++i) {
      if (AxisLength(s.axes[i]) != AxisLength(s.axes[0])) {
        FailAt(doc, AppendPointer("/axes", i),
               "a zip sweep takes the i-th value of every axis, so all have the same length: "
               "axis '" +
                   s.axes[0].name + "' has " + std::to_string(AxisLength(s.axes[0])) +
                   ", this one " + std::to_string(AxisLength(s.axes[i])));
      }
    }
  }
  const std::size_t per_base = PointsPerBase(s);
  if (per_base > kMaxPoints / s.bases.size()) {
    FailAt(doc, "/axes", "the sweep has more than " + std::to_string(kMaxPoints) + " points");
  }
}

}  // namespace

nlohmann::json SweepDefaultIntegrator() {
  // The fast path chosen by the integrator study (README "Integrator study"): one Bogacki–Shampine
  // step per sample, swing metrics within 0.01 % of CVODE at rtol 1e-12 for the SMC and the
  // Zhu–Khayati ASMC on harsh, at 4 RHS evaluations per sample.
  return {{"method", "erk"},
          {"tableau", "bogacki-shampine-3-2"},
          {"relative_tolerance", 1e-6},
          {"absolute_tolerance", 1e-8}};
}

SweepDefinition LoadSweep(const fs::path& path) {
  const JsonDocument doc = LoadJsonDocument(path);
  JsonReader root(doc);
  SweepDefinition s;
  s.file = path.string();
  const fs::path dir = path.parent_path();
  s.description = root.String("description", "");

  std::vector<std::pair<std::string, std::string>> base_refs;  // ref, pointer
  const json& base = root.Raw("base");
  if (base.is_string()) {
    base_refs.emplace_back(base.get<std::string>(), "/base");
  } else if (base.is_array() && !base.empty()) {
    for (std::size_t i = 0; i < base.size(); ++i) {
      const std::string pointer = AppendPointer("/base", i);
      if (!base[i].is_string()) FailAt(doc, pointer, "expected a string, got " + TypeName(base[i]));
      base_refs.emplace_back(base[i].get<std::string>(), pointer);
    }
  } else {
    FailAt(doc, "/base",
           "expected a scenario (shipped name or file) or a non-empty list of them, got " +
               (base.is_array() ? std::string("an empty array") : TypeName(base)));
  }
  if (root.Has("set")) s.set = root.Strings("set");
  // The integrator of every point: a sweep is batch work, so by default it runs on the fast path
  // (SweepDefaultIntegrator); "scenario" keeps each base's own, an object replaces it.
  nlohmann::json integrator = SweepDefaultIntegrator();
  s.integrator_note = "the sweep default (\"integrator\": \"scenario\" keeps each base's)";
  if (root.Has("integrator")) {
    const json& given = root.Raw("integrator");
    if (given.is_string() && given.get<std::string>() == "scenario") {
      integrator = nullptr;
      s.integrator_note = "each base's own (\"integrator\": \"scenario\")";
    } else if (given.is_object()) {
      integrator = given;
      s.integrator_note = "the sweep file's";
    } else {
      FailAt(doc, "/integrator",
             "expected \"scenario\" (each base's own integrator) or an integrator object, got " +
                 (given.is_string() ? "'" + given.get<std::string>() + "'" : TypeName(given)));
    }
  }
  if (!integrator.is_null()) {
    s.set.insert(s.set.begin(), std::string(kIntegratorPointer) + "=" + integrator.dump());
  }
  s.integrator = integrator;
  std::vector<ControlLaw> controllers;
  if (root.Has("controllers")) {
    const std::vector<std::string> names = root.Strings("controllers");
    root.Require(!names.empty(), "controllers", "must not be empty (omit it for each base's list)");
    for (std::size_t i = 0; i < names.size(); ++i) {
      ControlLaw law;
      if (!ParseControlLaw(names[i], &law)) {
        FailAt(doc, AppendPointer("/controllers", i),
               "unknown controller '" + names[i] +
                   "' (known: proposed-asmc, zhu-khayati-asmc, ngo-hong-smc, passive)");
      }
      if (std::find(controllers.begin(), controllers.end(), law) != controllers.end()) {
        FailAt(doc, AppendPointer("/controllers", i), "controller '" + names[i] + "' given twice");
      }
      controllers.push_back(law);
    }
  }
  s.gains_ref = root.String("gains", "");
  if (!s.gains_ref.empty()) {
    const bool bare =
        s.gains_ref.find('/') == std::string::npos &&
        !(s.gains_ref.size() > 5 && s.gains_ref.compare(s.gains_ref.size() - 5, 5, ".json") == 0);
    s.gains =
        bare || fs::path(s.gains_ref).is_absolute() ? s.gains_ref : (dir / s.gains_ref).string();
  }
  const std::int64_t seed = root.Integer<std::int64_t>("seed", 1);
  root.Require(seed >= 0, "seed", "must be >= 0, got " + std::to_string(seed));
  s.seed = static_cast<std::uint64_t>(seed);
  s.mode = root.Enum("mode", {"grid", "zip"}, "grid") == "zip" ? SweepMode::kZip : SweepMode::kGrid;
  if (root.Has("axes")) {
    for (JsonReader axis : root.Objects("axes")) s.axes.push_back(ReadAxis(axis, doc));
  }
  root.Finish();

  std::set<std::string> base_names;
  for (const auto& [ref, pointer] : base_refs) {
    SweepBase b;
    b.ref = ref;
    b.path = ResolveBase(ref, dir, doc, pointer);
    b.name = b.path.stem().string();
    if (!base_names.insert(b.name).second) {
      FailAt(doc, pointer, "base '" + b.name + "' given twice (bases are named by file stem)");
    }
    Scenario sc;
    try {
      sc = LoadScenario(b.path, s.set);
    } catch (const InputError& e) {
      std::string where;
      const std::size_t first_set = integrator.is_null() ? 0 : 1;  // after the injected one
      for (std::size_t k = first_set; k < s.set.size(); ++k) {
        if (s.set[k].rfind(e.pointer() + "=", 0) == 0) {
          where = AppendPointer("/set", k - first_set);
        }
      }
      if (where.empty() && !integrator.is_null() && e.pointer().rfind(kIntegratorPointer, 0) == 0) {
        // A bad key or value in the sweep's integrator object.
        FailAt(doc, "/integrator" + e.pointer().substr(std::string(kIntegratorPointer).size()),
               e.reason() + " (base '" + b.name + "')");
      }
      if (where.empty() && e.file() != "--set") throw;  // the base itself is at fault
      RethrowOverrideError(e, s.set, doc, where.empty() ? "/set" : where, "base '" + b.name + "'");
    }
    b.resolved = sc.resolved;
    b.controllers = controllers.empty() ? sc.controllers : controllers;
    // A table ship's record is named, not contained, in the resolved document: its bytes go into
    // the hash too, so a resume or a merge cannot mix points of two different records.
    std::string hashed = sc.resolved.dump();
    if (!sc.ship_table_file.empty()) {
      std::ifstream record(sc.ship_table_file,
                           std::ios::binary);  // read once already by the loader
      hashed += '\0';
      hashed.append(std::istreambuf_iterator<char>(record), std::istreambuf_iterator<char>());
    }
    b.scenario_hash = Fnv1a64(hashed);
    GainSet gains;
    try {
      gains = LoadGainSet(sc, s.gains);
    } catch (const InputError& e) {
      if (s.gains.empty()) throw;
      FailAt(doc, "/gains", e.what());
    }
    b.gains_hash = Fnv1a64(gains.resolved.dump());
    s.bases.push_back(std::move(b));
  }
  ValidateAxes(s, doc);
  return s;
}

namespace {

// "p" and the index, zero-padded to at least four digits and to the digits of the last index, so
// the names sort in point order.
std::string PointName(std::size_t index, std::size_t total) {
  const std::size_t width = std::max<std::size_t>(4, std::to_string(total - 1).size());
  const std::string digits = std::to_string(index);
  return "p" + std::string(width - std::min(width, digits.size()), '0') + digits;
}

}  // namespace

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
          std::mt19937_64 rng = PointAxisGenerator(s.seed, pt.index, a);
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

namespace {

// A finished point, as read back from its file (fresh points too: every output is derived from
// the files' content).
struct PointRecord {
  std::size_t index = 0;
  std::string name, base;
  json values;  // array, one per axis
  std::vector<RunSummary> runs;
};

// The runs of a record as MetricsJson writes them, without the wall times.
json RunsWithoutTiming(const PointRecord& rec) {
  json runs = json::parse(MetricsJson(rec.runs)).at("runs");
  for (json& run : runs) run.erase("timing");
  return runs;
}

std::optional<double> OptionalNumber(JsonReader& r, const std::string& key) {
  const json& v = r.Raw(key);
  if (v.is_null()) return std::nullopt;
  if (!v.is_number()) r.Fail(key, "expected a number or null, got " + TypeName(v));
  return v.get<double>();
}

// The inverse of ListMetrics (core/metrics.hpp): strict, so a name this build does not write, or
// one it writes that is missing, is an error.
RunMetrics MetricsFromJson(JsonReader m) {
  RunMetrics out;
  static const std::array<std::string, 2> kThreshold = {"0.02rad", "0.05rad"};
  static_assert(kSwingThresholdsRad.size() == 2, "metric names below list two thresholds");
  for (std::size_t i = 0;; ++i) {
    const std::string p = "w" + std::to_string(i) + ".";
    if (!m.Has(p + "start_s")) break;
    WindowMetrics w;
    w.start_s = m.Number(p + "start_s");
    w.end_s = m.Number(p + "end_s");
    w.peak_swing_rad = OptionalNumber(m, p + "peak_swing_rad");
    w.rms_swing_rad = OptionalNumber(m, p + "rms_swing_rad");
    w.decay_time_constant_s = OptionalNumber(m, p + "decay_time_constant_s");
    for (std::size_t j = 0; j < 2; ++j) {
      w.t_red_swing_s[j] = OptionalNumber(m, p + "t_red_" + kThreshold[j] + "_s");
      w.t_red_delta_s[j] = OptionalNumber(m, p + "t_red_delta_" + kThreshold[j] + "_s");
      w.t_red_theta_s[j] = OptionalNumber(m, p + "t_red_theta_" + kThreshold[j] + "_s");
    }
    w.t_red_peak_fraction_s = OptionalNumber(m, p + "t_red_10pct_s");
    out.windows.push_back(w);
  }
  out.rms_tracking_error_m = OptionalNumber(m, "rms_tracking_error_m");
  out.max_tracking_error_m = OptionalNumber(m, "max_tracking_error_m");
  out.rms_tracking_error_after_5s_m = OptionalNumber(m, "rms_tracking_error_after_5s_m");
  out.max_tracking_error_after_5s_m = OptionalNumber(m, "max_tracking_error_after_5s_m");
  out.rms_ux_N = OptionalNumber(m, "rms_ux_N");
  out.rms_uy_N = OptionalNumber(m, "rms_uy_N");
  out.max_abs_ux_N = OptionalNumber(m, "max_abs_ux_N");
  out.max_abs_uy_N = OptionalNumber(m, "max_abs_uy_N");
  out.chattering_ux_N_per_s = OptionalNumber(m, "chattering_ux_N_per_s");
  out.chattering_uy_N_per_s = OptionalNumber(m, "chattering_uy_N_per_s");
  out.final_k_star_N = OptionalNumber(m, "final_k_star_N");
  out.max_k_N = OptionalNumber(m, "max_k_N");
  return out;
}

// One entry of MetricsJson's "runs", read back.
RunSummary RunSummaryFromJson(JsonReader run) {
  RunSummary s;
  s.scenario = run.String("scenario");
  s.controller = run.String("controller");
  s.gains = run.String("gains");
  const std::string status = run.Enum("status", {"ok", "failed", "cancelled"});
  s.outcome.status = status == "ok"       ? RunStatus::kOk
                     : status == "failed" ? RunStatus::kFailed
                                          : RunStatus::kCancelled;
  const json& reason = run.Raw("reason");
  if (!reason.is_null() && !reason.is_string()) {
    run.Fail("reason", "expected a string or null, got " + TypeName(reason));
  }
  s.outcome.reason = reason.is_string() ? reason.get<std::string>() : "";
  s.outcome.failure_time_s = OptionalNumber(run, "failure_time_s").value_or(0.0);
  s.outcome.samples = run.Integer<long>("samples");
  JsonReader solver = run.Object("solver");
  SolverStats& st = s.outcome.solver;
  st.steps = solver.Integer<long>("steps");
  st.rhs_evaluations = solver.Integer<long>("rhs_evaluations");
  st.error_test_failures = solver.Integer<long>("error_test_failures");
  st.nonlinear_iterations = solver.Integer<long>("nonlinear_iterations");
  st.nonlinear_convergence_failures = solver.Integer<long>("nonlinear_convergence_failures");
  st.reinits = solver.Integer<long>("reinits");
  st.recovery_reinits = solver.Integer<long>("recovery_reinits");
  st.model_evaluations = solver.Integer<long>("model_evaluations", 0L);
  st.local_error_max = OptionalNumber(solver, "local_error_max").value_or(NAN);
  st.local_error_mean = OptionalNumber(solver, "local_error_mean").value_or(NAN);
  s.metrics = MetricsFromJson(run.Object("metrics"));
  s.outcome.wall_time_s = run.Object("timing").Number("wall_time_s");
  return s;
}

// The plan's view of one point: what its file must say.
struct PlannedPoint {
  std::size_t index = 0;
  std::string name, base;
  json values;
  std::vector<std::string> controllers;
};

PointRecord ParsePointRecord(const std::string& text, const std::string& file,
                             const PlannedPoint& expected) {
  PointRecord rec;
  const json doc = ParseJson(text, file);
  JsonReader r(doc, file);
  rec.index = r.Integer<std::size_t>("point");
  rec.name = r.String("name");
  rec.base = r.String("base");
  rec.values = r.Raw("values");
  (void)r.Strings("overrides");
  const auto mismatch = [&](const std::string& key, const std::string& got,
                            const std::string& want) {
    r.Fail(key, "this file belongs to another sweep: " + key + " is " + got + ", the plan says " +
                    want + " (delete it, or use another output directory)");
  };
  if (rec.index != expected.index) {
    mismatch("point", std::to_string(rec.index), std::to_string(expected.index));
  }
  if (rec.name != expected.name) mismatch("name", rec.name, expected.name);
  if (rec.base != expected.base) mismatch("base", rec.base, expected.base);
  if (rec.values != expected.values) mismatch("values", rec.values.dump(), expected.values.dump());
  const std::vector<JsonReader> runs = r.Objects("runs");
  if (runs.size() != expected.controllers.size()) {
    r.Fail("runs", "expected " + std::to_string(expected.controllers.size()) +
                       " runs (one per controller), got " + std::to_string(runs.size()));
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    rec.runs.push_back(RunSummaryFromJson(runs[i]));
    if (rec.runs.back().controller != expected.controllers[i]) {
      r.Fail("runs", "run " + std::to_string(i) + " is controller '" + rec.runs.back().controller +
                         "', the plan says '" + expected.controllers[i] + "'");
    }
  }
  r.Finish();
  return rec;
}

// A plan read back from disk (merge) is checked before any of it is used as an index or a file
// name: point i must be number i, its name "p" and at least four digits of i (so it names a file
// inside the output directory), and its base one of the plan's bases.
struct PlanError {
  std::string pointer;
  std::string reason;
};

std::string ClipForMessage(const std::string& text) {
  return text.size() <= 64 ? text : text.substr(0, 64) + "...";
}

std::vector<PlannedPoint> PlannedPoints(const json& plan) {
  std::map<std::string, std::vector<std::string>> controllers;
  for (const json& b : plan.at("bases")) {
    controllers[b.at("name").get<std::string>()] =
        b.at("controllers").get<std::vector<std::string>>();
  }
  std::vector<PlannedPoint> out;
  const json& points = plan.at("points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json& p = points[i];
    const std::string where = "/points/" + std::to_string(i);
    PlannedPoint pp;
    pp.index = p.at("point").get<std::size_t>();
    pp.name = p.at("name").get<std::string>();
    pp.base = p.at("base").get<std::string>();
    pp.values = p.at("values");
    if (pp.index != i) {
      throw PlanError{where + "/point",
                      "expected " + std::to_string(i) + ", got " + std::to_string(pp.index)};
    }
    const std::string expected = PointName(i, points.size());
    if (pp.name != expected) {
      throw PlanError{where + "/name",
                      "expected '" + expected + "', got '" + ClipForMessage(pp.name) + "'"};
    }
    const auto base = controllers.find(pp.base);
    if (base == controllers.end()) {
      throw PlanError{where + "/base",
                      "'" + ClipForMessage(pp.base) + "' is not a base of the plan"};
    }
    pp.controllers = base->second;
    out.push_back(std::move(pp));
  }
  return out;
}

// Reads a file's bytes (point files and plans are small).
std::string ReadText(const fs::path& path) {
  const json probe = LoadJsonFile(path);  // the size limit and a clear error for unreadable files
  (void)probe;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw InputError(path.string(), "", "cannot open file");
  std::string text;
  char buffer[65536];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) text.append(buffer, n);
  std::fclose(f);
  return text;
}

// ---------------------------------------------------------------------------------------------
// The plan

ordered_json MakePlan(const SweepDefinition& s, const std::vector<SweepPoint>& points) {
  ordered_json plan;
  plan["cranebench_sweep_format"] = 1;
  plan["cranebench_version"] = CRANEBENCH_VERSION;
  plan["description"] = s.description;
  plan["mode"] = s.mode == SweepMode::kZip ? "zip" : "grid";
  plan["seed"] = s.seed;
  plan["set"] = s.set;
  plan["gains"] = s.gains_ref.empty() ? ordered_json(nullptr) : ordered_json(s.gains_ref);
  plan["bases"] = ordered_json::array();
  for (const SweepBase& b : s.bases) {
    ordered_json base;
    base["ref"] = b.ref;
    base["name"] = b.name;
    base["controllers"] = ordered_json::array();
    for (ControlLaw law : b.controllers) base["controllers"].push_back(ControlLawName(law));
    base["scenario_hash"] = b.scenario_hash;
    base["gains_hash"] = b.gains_hash;
    plan["bases"].push_back(base);
  }
  plan["axes"] = ordered_json::array();
  for (const SweepAxis& a : s.axes) {
    ordered_json axis;
    axis["name"] = a.name;
    axis["pointers"] = a.pointers;
    axis["operation"] = a.operation == AxisOperation::kScale ? "scale" : "set";
    if (a.is_random()) {
      const RandomAxis& r = *a.random;
      ordered_json random;
      random["distribution"] = r.distribution == Distribution::kNormal    ? "normal"
                               : r.distribution == Distribution::kUniform ? "uniform"
                                                                          : "log-uniform";
      if (r.distribution == Distribution::kNormal) {
        random["mean"] = r.mean;
        random["std"] = r.std_dev;
      } else {
        random["low"] = r.low;
        random["high"] = r.high;
      }
      random["samples"] = r.samples;
      axis["random"] = random;
    } else {
      axis["values"] = ordered_json::parse(json(a.values).dump());
    }
    plan["axes"].push_back(axis);
  }
  plan["points"] = ordered_json::array();
  for (const SweepPoint& p : points) {
    ordered_json point;
    point["point"] = p.index;
    point["name"] = p.name;
    point["base"] = s.bases[p.base].name;
    point["values"] = ordered_json::parse(json(p.values).dump());
    plan["points"].push_back(point);
  }
  return plan;
}

// Where two plans first differ, as a pointer ("/points/3").
std::string FirstDifference(const json& a, const json& b, const std::string& pointer = "") {
  if (a.type() != b.type() || !(a.is_object() || a.is_array()))
    return pointer.empty() ? "/" : pointer;
  if (a.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key)) return AppendPointer(pointer, key);
      if (value != b.at(key)) return FirstDifference(value, b.at(key), AppendPointer(pointer, key));
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) return AppendPointer(pointer, key);
    }
  } else {
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
      if (a[i] != b[i]) return FirstDifference(a[i], b[i], AppendPointer(pointer, i));
    }
    return AppendPointer(pointer, std::min(a.size(), b.size()));
  }
  return pointer.empty() ? "/" : pointer;
}

void CreateDirectory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw OutputError("cannot create output directory '" + dir.string() + "': " + ec.message());
}

// Writes out/sweep.json, or checks that an existing one is the same sweep.
void WriteOrCheckPlan(const fs::path& out, const std::string& plan_text, const std::string& what) {
  const fs::path file = out / "sweep.json";
  std::error_code ec;
  if (fs::exists(file, ec)) {
    const json existing = LoadJsonFile(file);
    const json wanted = json::parse(plan_text);
    if (existing != wanted) {
      throw InputError(file.string(), FirstDifference(existing, wanted),
                       "the output directory holds a different sweep than " + what +
                           " (it differs here): use another --out, or delete it to start over");
    }
    if (ReadText(file) == plan_text) return;
  }
  WriteFileAtomically(file, plan_text);
}

// ---------------------------------------------------------------------------------------------
// Outputs

// Splits CSV text into records (a newline inside quotes belongs to the field).
std::vector<std::string> CsvRecords(const std::string& text) {
  std::vector<std::string> records;
  std::string current;
  bool quoted = false;
  for (char c : text) {
    if (c == '"') quoted = !quoted;
    if (c == '\n' && !quoted) {
      records.push_back(std::move(current));
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) records.push_back(std::move(current));
  return records;
}

struct MetricStats {
  std::size_t never = 0;
  std::vector<double> values;  // in run order
};

ordered_json StatsJson(const MetricStats& m) {
  ordered_json out;
  out["n"] = m.values.size();
  out["never"] = m.never;
  const auto number = [](double v) {
    return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr);
  };
  if (m.values.empty()) {
    for (const char* key : {"mean", "std", "min", "p05", "p50", "p95", "max"}) out[key] = nullptr;
    return out;
  }
  double sum = 0.0;
  for (double v : m.values) sum += v;
  const double mean = sum / static_cast<double>(m.values.size());
  out["mean"] = number(mean);
  if (m.values.size() >= 2) {
    double ss = 0.0;
    for (double v : m.values) ss += (v - mean) * (v - mean);
    out["std"] = number(std::sqrt(ss / static_cast<double>(m.values.size() - 1)));
  } else {
    out["std"] = nullptr;
  }
  std::vector<double> sorted = m.values;
  std::sort(sorted.begin(), sorted.end());
  out["min"] = number(sorted.front());
  out["p05"] = number(Percentile(sorted, 0.05));
  out["p50"] = number(Percentile(sorted, 0.50));
  out["p95"] = number(Percentile(sorted, 0.95));
  out["max"] = number(sorted.back());
  return out;
}

constexpr const char* kStatisticsNote =
    "Per group and controller: runs, failed (status not ok) and failure_rate = failed / runs. "
    "Metric statistics over the runs with status ok: n values, never = null values (\"never\" or "
    "not applicable), mean, std (sample, n - 1; null for n < 2), min, p05, p50, p95 (linear "
    "interpolation between order statistics), max.";

ordered_json Aggregate(const json& plan, const Shard& shard, std::size_t expected,
                       const std::vector<const PointRecord*>& records) {
  std::vector<std::string> controllers;
  for (const json& b : plan.at("bases")) {
    for (const json& c : b.at("controllers")) {
      const std::string name = c.get<std::string>();
      if (std::find(controllers.begin(), controllers.end(), name) == controllers.end())
        controllers.push_back(name);
    }
  }
  // Metric names: the union in order of first appearance; each run's values aligned with them
  // (absent: the metric does not exist for that run, e.g. no impact window).
  std::vector<std::string> names;
  std::map<std::string, std::size_t> column;
  std::size_t runs = 0, failed = 0;
  for (const PointRecord* rec : records) {
    for (const RunSummary& r : rec->runs) {
      ++runs;
      if (r.outcome.status != RunStatus::kOk) ++failed;
      for (const NamedMetric& m : ListMetrics(r.metrics)) {
        if (column.emplace(m.name, names.size()).second) names.push_back(m.name);
      }
    }
  }
  struct Cells {
    std::vector<char> present;
    std::vector<std::optional<double>> values;
  };
  std::map<const RunSummary*, Cells> cells;
  for (const PointRecord* rec : records) {
    for (const RunSummary& r : rec->runs) {
      Cells& c = cells[&r];
      c.present.assign(names.size(), 0);
      c.values.assign(names.size(), std::nullopt);
      for (const NamedMetric& m : ListMetrics(r.metrics)) {
        const std::size_t k = column.at(m.name);
        c.present[k] = 1;
        c.values[k] = m.value;
      }
    }
  }

  struct Group {
    ordered_json axis, value;
    std::function<bool(const PointRecord&)> contains;
  };
  std::vector<Group> groups;
  groups.push_back({nullptr, nullptr, [](const PointRecord&) { return true; }});
  const json& bases = plan.at("bases");
  if (bases.size() > 1) {
    for (const json& b : bases) {
      const std::string name = b.at("name").get<std::string>();
      groups.push_back({"base", name, [name](const PointRecord& p) { return p.base == name; }});
    }
  }
  const json& axes = plan.at("axes");
  for (std::size_t a = 0; a < axes.size(); ++a) {
    if (!axes[a].contains("values")) continue;  // random axes: no two points share a value
    for (const json& v : axes[a].at("values")) {
      groups.push_back({axes[a].at("name").get<std::string>(), ordered_json::parse(v.dump()),
                        [a, v](const PointRecord& p) { return p.values.at(a) == v; }});
    }
  }

  ordered_json out;
  out["cranebench_version"] = plan.at("cranebench_version");
  out["description"] = plan.at("description");
  out["shard"] = shard.ToString();
  out["points_expected"] = expected;
  out["points_finished"] = records.size();
  out["complete"] = records.size() == expected;
  out["runs"] = runs;
  out["failed_runs"] = failed;
  out["statistics"] = kStatisticsNote;
  out["controllers"] = controllers;
  out["axes"] = ordered_json::array();
  for (const json& a : axes) {
    ordered_json axis;
    axis["name"] = a.at("name");
    axis["kind"] = a.contains("values") ? "grid" : "random";
    axis["values"] =
        a.contains("values") ? ordered_json::parse(a.at("values").dump()) : ordered_json(nullptr);
    out["axes"].push_back(axis);
  }
  out["groups"] = ordered_json::array();
  for (const Group& g : groups) {
    for (const std::string& controller : controllers) {
      std::size_t n = 0, n_failed = 0;
      std::vector<MetricStats> stats(names.size());
      for (const PointRecord* rec : records) {
        if (!g.contains(*rec)) continue;
        for (const RunSummary& r : rec->runs) {
          if (r.controller != controller) continue;
          ++n;
          if (r.outcome.status != RunStatus::kOk) {
            ++n_failed;
            continue;
          }
          const Cells& c = cells.at(&r);
          for (std::size_t k = 0; k < names.size(); ++k) {
            if (!c.present[k]) continue;
            if (c.values[k] && std::isfinite(*c.values[k])) {
              stats[k].values.push_back(*c.values[k]);
            } else {
              ++stats[k].never;
            }
          }
        }
      }
      ordered_json group;
      group["controller"] = controller;
      group["axis"] = g.axis;
      group["value"] = g.value;
      group["runs"] = n;
      group["failed"] = n_failed;
      group["failure_rate"] =
          n == 0 ? ordered_json(nullptr)
                 : ordered_json(static_cast<double>(n_failed) / static_cast<double>(n));
      ordered_json metrics = ordered_json::object();
      for (std::size_t k = 0; k < names.size(); ++k) metrics[names[k]] = StatsJson(stats[k]);
      group["metrics"] = metrics;
      out["groups"].push_back(group);
    }
  }
  return out;
}

SweepOutputs WriteOutputs(const fs::path& out, const json& plan, const Shard& shard,
                          std::size_t expected, const std::vector<const PointRecord*>& records) {
  SweepOutputs o;
  o.metrics_json = out / "metrics.json";
  o.metrics_csv = out / "metrics.csv";
  o.aggregate_json = out / "aggregate.json";
  o.points_expected = expected;
  o.points_finished = records.size();

  std::vector<RunSummary> runs;
  std::vector<const PointRecord*> run_point;
  for (const PointRecord* rec : records) {
    for (const RunSummary& r : rec->runs) {
      runs.push_back(r);
      run_point.push_back(rec);
      ++o.runs;
      if (r.outcome.status != RunStatus::kOk) ++o.failed_runs;
    }
  }
  std::vector<std::string> axis_names;
  for (const json& a : plan.at("axes")) axis_names.push_back(a.at("name").get<std::string>());

  // metrics.json: `run`'s document, each run with its point, and the sweep's state. Built run by
  // run as text: the same bytes as dumping the whole document with indent 2, without holding a
  // JSON tree of every run beside it. The outputs (this text, the CSV, the run summaries) still
  // grow with the number of runs, about 2 KiB of JSON and 0.4 KiB of CSV per run
  // (payload-rope.json): the memory bound of a sweep is that, not the runs' samples, which only the
  // points in flight hold (at most --jobs of them).
  ordered_json head;
  head["cranebench_version"] = CRANEBENCH_VERSION;
  head["sweep"] = {{"description", plan.at("description")},
                   {"shard", shard.ToString()},
                   {"points_expected", expected},
                   {"points_finished", records.size()},
                   {"complete", records.size() == expected}};
  head["runs"] = ordered_json::array();
  std::string text = head.dump(2);  // ends with "\"runs\": []\n}"
  if (!runs.empty()) {
    text.resize(text.size() - 3);  // "]\n}"
    text += "\n";
    bool first = true;
    for (const PointRecord* p : records) {
      const ordered_json point_runs = ordered_json::parse(MetricsJson(p->runs));
      for (ordered_json run : point_runs.at("runs")) {
        run["point"] = p->index;
        run["point_name"] = p->name;
        run["base"] = p->base;
        ordered_json values = ordered_json::object();
        for (std::size_t a = 0; a < axis_names.size(); ++a) {
          values[axis_names[a]] = ordered_json::parse(p->values.at(a).dump());
        }
        run["axis_values"] = values;
        // An element of "runs" sits at depth 2: its standalone dump, every line indented by 4.
        std::string entry = run.dump(2);
        std::string indented = "    ";
        for (char c : entry) {
          indented += c;
          if (c == '\n') indented += "    ";
        }
        text += (first ? "" : ",\n") + indented;
        first = false;
      }
    }
    text += "\n  ]\n}";
  }
  WriteFileAtomically(o.metrics_json, text + "\n");

  // metrics.csv: `run`'s columns, then the point's.
  const std::vector<std::string> rows = CsvRecords(MetricsCsv(runs));
  std::string csv = rows.at(0) + ",point,point_name,base";
  for (const std::string& name : axis_names) csv += "," + CsvField(name);
  csv += "\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const PointRecord& p = *run_point[i];
    csv += rows.at(i + 1) + "," + std::to_string(p.index) + "," + p.name + "," + CsvField(p.base);
    for (std::size_t a = 0; a < axis_names.size(); ++a) {
      const json& v = p.values.at(a);
      csv += "," + CsvField(v.is_number() ? FormatNumber(v.get<double>()) : v.dump());
    }
    csv += "\n";
  }
  WriteFileAtomically(o.metrics_csv, csv);

  const ordered_json aggregate = Aggregate(plan, shard, expected, records);
  WriteFileAtomically(o.aggregate_json, aggregate.dump(2) + "\n");
  o.table = AggregateTable(json::parse(aggregate.dump()));
  return o;
}

fs::path PointFile(const fs::path& out, const std::string& name) {
  return out / "points" / (name + ".json");
}

}  // namespace

double Percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) throw std::invalid_argument("Percentile of no values");
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// ---------------------------------------------------------------------------------------------
// Running

SweepResult RunSweep(const SweepDefinition& sweep, const SweepSettings& settings,
                     const std::function<void(const SweepProgress&)>& progress) {
  const std::vector<SweepPoint> points = ExpandSweep(sweep);
  const std::string plan_text = MakePlan(sweep, points).dump(2) + "\n";
  const json plan = json::parse(plan_text);
  const std::vector<PlannedPoint> planned = PlannedPoints(plan);
  const fs::path& out = settings.out_dir;
  CreateDirectory(out / "points");
  WriteOrCheckPlan(out, plan_text, "'" + sweep.file + "'");

  // The shard's points: finished ones are read back (and checked), the others run.
  SweepResult result;
  std::vector<std::optional<PointRecord>> records(points.size());
  std::vector<std::size_t> pending;
  std::size_t expected = 0;
  for (const SweepPoint& p : points) {
    if (!settings.shard.Contains(p.index)) continue;
    ++expected;
    const fs::path file = PointFile(out, p.name);
    std::error_code ec;
    if (fs::exists(file, ec)) {
      records[p.index] = ParsePointRecord(ReadText(file), file.string(), planned[p.index]);
      ++result.points_resumed;
    } else {
      pending.push_back(p.index);
    }
  }
  // Every pending point's scenario loads before any run starts. The tasks load them again rather
  // than holding every point's scenario for the whole sweep (loading costs ~1 ms, a run ~100×).
  for (std::size_t i : pending) {
    const SweepPoint& p = points[i];
    const SweepBase& base = sweep.bases[p.base];
    try {
      (void)LoadPointScenario(sweep, base, p.overrides);
    } catch (const InputError& e) {
      std::string values;
      for (std::size_t a = 0; a < sweep.axes.size(); ++a) {
        values += (a ? ", " : "") + sweep.axes[a].name + " = " + p.values[a].dump();
      }
      throw InputError(sweep.file, "/axes",
                       "point " + p.name + " (base '" + base.name + "', " + values +
                           "): " + OverrideErrorText(e, p.overrides));
    }
  }

  const fs::path scratch = out / ".scratch";
  CreateDirectory(settings.trace_every > 0 ? out / "traces" : scratch);
  const auto start = std::chrono::steady_clock::now();
  std::mutex mutex;  // guards done and the progress callback
  std::size_t done = 0;
  std::vector<char> finished(pending.size(), 0);
  const auto cancelled = [&] { return settings.cancel != nullptr && settings.cancel->load(); };
  RunOrdered(
      pending.size(), settings.jobs,
      [&](std::size_t i) {
        const SweepPoint& p = points[pending[i]];
        const SweepBase& base = sweep.bases[p.base];
        BatchSettings batch;
        batch.controllers = base.controllers;
        batch.gains = sweep.gains;
        batch.jobs = 1;  // the parallelism is across points
        batch.trace_every = settings.trace_every;
        batch.write_traces_file = settings.trace_every > 0;
        // RunBatch always writes metrics.json/.csv: into the point's trace folder, or into a
        // scratch folder that is removed (concurrent writers are safe: atomic renames).
        batch.out_dir = batch.write_traces_file ? out / "traces" / p.name : scratch;
        batch.cancel = settings.cancel;
        std::vector<Scenario> one = {LoadScenario(base.path, p.overrides)};
        one[0].name = base.name + "." + p.name;
        const BatchResult r = RunBatch(one, batch);
        bool complete = !r.interrupted;
        for (const RunSummary& run : r.runs)
          complete = complete && run.outcome.status != RunStatus::kCancelled;
        if (!complete) {
          // Unfinished: absent, as if it never started.
          std::error_code ec;
          if (batch.write_traces_file) fs::remove_all(batch.out_dir, ec);
          return;
        }
        ordered_json doc;
        doc["point"] = p.index;
        doc["name"] = p.name;
        doc["base"] = base.name;
        doc["values"] = ordered_json::parse(json(p.values).dump());
        doc["overrides"] = p.overrides;
        doc["runs"] = ordered_json::parse(MetricsJson(r.runs)).at("runs");
        const std::string text = doc.dump(2) + "\n";
        const fs::path file = PointFile(out, p.name);
        records[p.index] = ParsePointRecord(text, file.string(), planned[p.index]);
        WriteFileAtomically(file, text);
        finished[i] = 1;
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
        if (progress) {
          progress(
              {done, pending.size(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
        }
      },
      [](std::size_t) {}, cancelled);
  result.run_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.jobs = settings.jobs == 0 ? DefaultJobs() : settings.jobs;
  std::error_code ec;
  fs::remove_all(scratch, ec);
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (!finished[i]) continue;
    ++result.points_run;
    result.runs_run += records[pending[i]]->runs.size();
  }
  result.interrupted = result.points_run < pending.size();

  std::vector<const PointRecord*> present;
  for (const auto& r : records) {
    if (r) present.push_back(&*r);
  }
  result.outputs = WriteOutputs(out, plan, settings.shard, expected, present);
  return result;
}

// ---------------------------------------------------------------------------------------------
// Merge

namespace {

// Copies the regular files below `from` into `to` (created), each through a temporary sibling
// renamed when complete (atomic_file.hpp), so an earlier file is replaced whole or not at all.
void CopyTreeAtomically(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  for (fs::recursive_directory_iterator it(from, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path target = to / fs::relative(it->path(), from);
    if (it->is_directory()) {
      CreateDirectory(target);
      continue;
    }
    if (!it->is_regular_file()) continue;
    CreateDirectory(target.parent_path());
    std::FILE* f = std::fopen(it->path().c_str(), "rb");
    if (f == nullptr) {
      throw OutputError("cannot copy '" + it->path().string() +
                        "': " + std::generic_category().message(errno));
    }
    try {
      TemporaryOutputFile out(target);
      char buffer[1 << 16];
      std::size_t n;
      while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) out.Write({buffer, n});
      if (std::ferror(f)) {
        throw OutputError("cannot copy '" + it->path().string() + "': read error");
      }
      out.Commit();
    } catch (...) {
      std::fclose(f);
      throw;
    }
    std::fclose(f);
  }
  if (ec) throw OutputError("cannot copy '" + from.string() + "': " + ec.message());
}

}  // namespace

SweepOutputs MergeSweeps(const std::vector<fs::path>& inputs, const fs::path& out_dir,
                         bool allow_incomplete) {
  if (inputs.empty()) throw InputError("merge", "", "no input directory given");
  std::vector<std::string> plan_texts;
  for (const fs::path& in : inputs) {
    const fs::path file = in / "sweep.json";
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      throw InputError(file.string(), "",
                       "not a sweep output directory (no sweep.json; was it written by "
                       "`cranebench sweep --out`?)");
    }
    plan_texts.push_back(ReadText(file));
  }
  const json plan = ParseJson(plan_texts[0], (inputs[0] / "sweep.json").string());
  for (std::size_t i = 1; i < inputs.size(); ++i) {
    const std::string file = (inputs[i] / "sweep.json").string();
    const json other = ParseJson(plan_texts[i], file);
    if (other != plan) {
      throw InputError(file, FirstDifference(other, plan),
                       "a different sweep than '" + inputs[0].string() +
                           "' (it differs here): only shards of one sweep merge");
    }
  }
  std::vector<PlannedPoint> planned;
  try {
    planned = PlannedPoints(plan);
    for (const char* key : {"cranebench_version", "description", "axes"}) (void)plan.at(key);
    for (const json& axis : plan.at("axes")) (void)axis.at("name").get<std::string>();
  } catch (const json::exception& e) {
    throw InputError((inputs[0] / "sweep.json").string(), "",
                     std::string("not a sweep plan written by cranebench: ") + e.what());
  } catch (const PlanError& e) {
    throw InputError((inputs[0] / "sweep.json").string(), e.pointer,
                     "not a sweep plan written by cranebench: " + e.reason);
  }
  std::vector<std::optional<PointRecord>> records(planned.size());
  std::vector<std::size_t> source(planned.size(), 0);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    for (const PlannedPoint& p : planned) {
      const fs::path file = PointFile(inputs[i], p.name);
      std::error_code ec;
      if (!fs::exists(file, ec)) continue;
      PointRecord rec = ParsePointRecord(ReadText(file), file.string(), p);
      if (records[p.index]) {
        if (RunsWithoutTiming(*records[p.index]) != RunsWithoutTiming(rec)) {
          throw InputError(file.string(), "/runs",
                           "point " + p.name + " differs from the one in '" +
                               inputs[source[p.index]].string() +
                               "' (other than wall time): the shards are not of one build");
        }
        continue;
      }
      records[p.index] = std::move(rec);
      source[p.index] = i;
    }
  }
  std::vector<std::string> missing;
  for (const PlannedPoint& p : planned) {
    if (!records[p.index]) missing.push_back(p.name);
  }
  if (!missing.empty() && !allow_incomplete) {
    std::string list;
    for (std::size_t k = 0; k < std::min<std::size_t>(missing.size(), 10); ++k) {
      list += (k ? ", " : "") + missing[k];
    }
    if (missing.size() > 10) list += ", ...";
    throw InputError(inputs[0].string(), "",
                     std::to_string(missing.size()) + " of " + std::to_string(planned.size()) +
                         " points are missing from the inputs (" + list +
                         "): run their shards, or merge with --allow-incomplete");
  }

  CreateDirectory(out_dir / "points");
  WriteOrCheckPlan(out_dir, plan_texts[0], "'" + inputs[0].string() + "'");
  std::error_code ec;
  const fs::path out_canonical = fs::weakly_canonical(out_dir, ec);
  std::vector<const PointRecord*> present;
  for (const PlannedPoint& p : planned) {
    if (!records[p.index]) continue;
    const PointRecord& rec = *records[p.index];
    present.push_back(&rec);
    const fs::path& in = inputs[source[p.index]];
    if (fs::weakly_canonical(in, ec) == out_canonical) continue;
    // The traces first, each file atomically, then the point file that says the point is there:
    // a failure (disk full) leaves no partial file under a final name and no point without its
    // traces.
    const fs::path traces = in / "traces" / p.name;
    if (fs::is_directory(traces, ec)) CopyTreeAtomically(traces, out_dir / "traces" / p.name);
    WriteFileAtomically(PointFile(out_dir, p.name), ReadText(PointFile(in, p.name)));
  }
  return WriteOutputs(out_dir, plan, Shard{}, planned.size(), present);
}

// ---------------------------------------------------------------------------------------------
// The table

namespace {

std::string FormatValue(const json& v) {
  if (v.is_null()) return "all";
  if (v.is_number()) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.4g", v.get<double>());
    return buffer;
  }
  if (v.is_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + FormatValue(v[i]);
    return out + "]";
  }
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string Cell(const json& metrics, const std::string& name, const char* stat, const char* fmt) {
  if (!metrics.contains(name)) return "-";
  const json& stats = metrics.at(name);
  const json& v = stats.at(stat);
  if (v.is_null()) {
    const bool only_never =
        stats.at("n").get<std::size_t>() == 0 && stats.at("never").get<std::size_t>() > 0;
    return only_never ? "never" : "-";
  }
  char buffer[32];
  if (std::abs(v.get<double>()) >= 1e5) fmt = "%.3g";
  std::snprintf(buffer, sizeof buffer, fmt, v.get<double>());
  return buffer;
}

}  // namespace

std::string AggregateTable(const json& aggregate) {
  // Window 0 from t = 0; window 1 (when the scenario has an impact) from the impact.
  bool impact = false;
  for (const json& g : aggregate.at("groups"))
    impact = impact || g.at("metrics").contains("w1.peak_swing_rad");
  std::ostringstream out;
  char line[512];
  std::snprintf(
      line, sizeof line, "sweep: %s\n  %zu/%zu points%s, %zu runs, %zu failed (shard %s)\n",
      aggregate.at("description").get<std::string>().c_str(),
      aggregate.at("points_finished").get<std::size_t>(),
      aggregate.at("points_expected").get<std::size_t>(),
      aggregate.at("complete").get<bool>() ? "" : " (INCOMPLETE)",
      aggregate.at("runs").get<std::size_t>(), aggregate.at("failed_runs").get<std::size_t>(),
      aggregate.at("shard").get<std::string>().c_str());
  out << line;
  char impact_header[2][64] = {"", ""};
  if (impact) {
    std::snprintf(impact_header[0], sizeof impact_header[0], "  %8s %8s %9s", "imp.peak",
                  "imp.tred", "imp.never");
    std::snprintf(impact_header[1], sizeof impact_header[1], "  %8s %8s %9s", "p50", "p50", "");
  }
  std::snprintf(line, sizeof line, "%-17s %-26s %4s %5s %7s %7s %7s %7s %5s%s %9s %8s\n",
                "controller", "group", "runs", "fail%", "peak", "peak", "tred.05", "tred.05",
                "never", impact_header[0], "rms_e>5s", "max|ux|");
  out << line;
  std::snprintf(line, sizeof line, "%-17s %-26s %4s %5s %7s %7s %7s %7s %5s%s %9s %8s\n", "", "",
                "", "", "p50", "p95", "p50", "p95", "", impact_header[1], "mean[m]", "max[N]");
  out << line;
  for (const json& g : aggregate.at("groups")) {
    const json& m = g.at("metrics");
    const std::string group =
        g.at("axis").is_null() ? "all"
                               : g.at("axis").get<std::string>() + "=" + FormatValue(g.at("value"));
    const json& rate = g.at("failure_rate");
    char fail[16];
    if (rate.is_null()) {
      std::snprintf(fail, sizeof fail, "-");
    } else {
      std::snprintf(fail, sizeof fail, "%.0f", 100.0 * rate.get<double>());
    }
    const auto never = [&](const std::string& name) {
      return m.contains(name) ? std::to_string(m.at(name).at("never").get<std::size_t>())
                              : std::string("-");
    };
    std::string impact_cells;
    if (impact) {
      char buffer[96];
      std::snprintf(buffer, sizeof buffer, "  %8s %8s %9s",
                    Cell(m, "w1.peak_swing_rad", "p50", "%.3f").c_str(),
                    Cell(m, "w1.t_red_0.05rad_s", "p50", "%.2f").c_str(),
                    never("w1.t_red_0.05rad_s").c_str());
      impact_cells = buffer;
    }
    std::snprintf(line, sizeof line, "%-17s %-26s %4s %5s %7s %7s %7s %7s %5s%s %9s %8s\n",
                  g.at("controller").get<std::string>().c_str(), group.substr(0, 26).c_str(),
                  std::to_string(g.at("runs").get<std::size_t>()).c_str(), fail,
                  Cell(m, "w0.peak_swing_rad", "p50", "%.3f").c_str(),
                  Cell(m, "w0.peak_swing_rad", "p95", "%.3f").c_str(),
                  Cell(m, "w0.t_red_0.05rad_s", "p50", "%.2f").c_str(),
                  Cell(m, "w0.t_red_0.05rad_s", "p95", "%.2f").c_str(),
                  never("w0.t_red_0.05rad_s").c_str(), impact_cells.c_str(),
                  Cell(m, "rms_tracking_error_after_5s_m", "mean", "%.4f").c_str(),
                  Cell(m, "max_abs_ux_N", "max", "%.1f").c_str());
    out << line;
  }
  return out.str();
}

}  // namespace cranebench
