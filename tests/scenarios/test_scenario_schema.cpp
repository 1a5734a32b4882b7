// The JSON Schemas scenarios/scenario.schema.json and scenarios/gain-set.schema.json against the
// loader (scenarios/reader/scenario.cpp) and the shipped files. No JSON Schema validator is
// installed offline (python3-jsonschema is absent), so this file carries a small validator for the
// keywords the two schemas use and refuses any other keyword, so the schemas cannot silently rely
// on one it ignores.
//
// What is checked:
//   - schema -> loader: every property, set alone to its schema default (or first example), loads;
//     where the schema states a default, the loaded result equals that of the key left out, so the
//     defaults written in the schema (and in scenarios/README.md) are the loader's;
//   - every object of the schema has additionalProperties false, and the loader rejects an unknown
//     key in each of them with "unknown key";
//   - loader -> schema: every key name the loader reads (found in scenario.cpp's source) is a
//     property of the matching schema, and every schema property is read by the loader;
//   - every shipped scenario and gain set, as written and resolved, is valid under its schema.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "scenarios/reader/json_reader.hpp"
#include "scenarios/reader/scenario.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kScenarioDir = fs::path(CRANEBENCH_SOURCE_DIR) / "scenarios";

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return json::parse(in);
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// ---------------------------------------------------------------------------------------------
// A validator for the subset of JSON Schema 2020-12 used by the two schemas.

class SchemaSet {
 public:
  SchemaSet() {
    for (const char* name : {"scenario.schema.json", "gain-set.schema.json"}) {
      documents_[name] = ReadJson(kScenarioDir / name);
    }
  }

  const json& Root(const std::string& name) const { return documents_.at(name); }

  // Follows $ref chains; `document` is updated to the schema file holding the result.
  const json& Resolve(const json& node, std::string* document) const {
    const json* current = &node;
    while (current->is_object() && current->contains("$ref")) {
      const std::string ref = (*current)["$ref"].get<std::string>();
      const std::size_t hash = ref.find('#');
      const std::string file = hash == 0 ? *document : ref.substr(0, hash);
      const std::string fragment = hash == std::string::npos ? "" : ref.substr(hash + 1);
      *document = file;
      current = &documents_.at(file).at(json::json_pointer(fragment));
    }
    return *current;
  }

  // Errors of `instance` against `schema` (in `document`), as "pointer: message".
  std::vector<std::string> Validate(const json& instance, const std::string& document) const {
    std::vector<std::string> errors;
    Check(instance, Root(document), document, "", &errors);
    return errors;
  }

 private:
  static bool HasType(const json& v, const std::string& type) {
    if (type == "object") return v.is_object();
    if (type == "array") return v.is_array();
    if (type == "string") return v.is_string();
    if (type == "boolean") return v.is_boolean();
    if (type == "null") return v.is_null();
    if (type == "number") return v.is_number();
    if (type == "integer") {
      return v.is_number_integer() ||
             (v.is_number_float() && v.get<double>() == static_cast<double>(v.get<long long>()));
    }
    ADD_FAILURE() << "unknown type " << type;
    return false;
  }

  void Check(const json& v, const json& schema, const std::string& document,
             const std::string& pointer, std::vector<std::string>* errors) const {
    static const std::set<std::string> kAnnotations = {
        "$schema", "$id", "$defs", "$comment", "title", "description", "default", "examples"};
    auto fail = [&](const std::string& message) { errors->push_back(pointer + ": " + message); };
    for (const auto& [keyword, argument] : schema.items()) {
      if (kAnnotations.count(keyword) != 0) continue;
      if (keyword == "$ref") {
        std::string target_document = document;
        const json& target = Resolve(schema, &target_document);
        Check(v, target, target_document, pointer, errors);
      } else if (keyword == "type") {
        if (!HasType(v, argument.get<std::string>())) fail("not of type " + argument.dump());
      } else if (keyword == "enum") {
        bool found = false;
        for (const json& allowed : argument) found = found || allowed == v;
        if (!found) fail(v.dump() + " not in " + argument.dump());
      } else if (keyword == "const") {
        if (argument != v) fail(v.dump() + " is not " + argument.dump());
      } else if (keyword == "properties") {
        if (!v.is_object()) continue;
        for (const auto& [name, sub] : argument.items()) {
          if (v.contains(name)) Check(v[name], sub, document, pointer + "/" + name, errors);
        }
      } else if (keyword == "additionalProperties") {
        EXPECT_EQ(argument, json(false)) << "only additionalProperties false is supported";
        if (!v.is_object()) continue;
        const json& properties = schema.value("properties", json::object());
        for (const auto& item : v.items()) {
          if (!properties.contains(item.key())) fail("unknown property '" + item.key() + "'");
        }
      } else if (keyword == "required") {
        if (!v.is_object()) continue;
        for (const json& name : argument) {
          if (!v.contains(name.get<std::string>())) fail("missing " + name.dump());
        }
      } else if (keyword == "dependentSchemas") {
        if (!v.is_object()) continue;
        for (const auto& [name, sub] : argument.items()) {
          if (v.contains(name)) Check(v, sub, document, pointer, errors);
        }
      } else if (keyword == "prefixItems") {
        if (!v.is_array()) continue;
        for (std::size_t i = 0; i < argument.size() && i < v.size(); ++i) {
          Check(v[i], argument[i], document, pointer + "/" + std::to_string(i), errors);
        }
      } else if (keyword == "items") {
        if (!v.is_array()) continue;
        const std::size_t first = schema.contains("prefixItems") ? schema["prefixItems"].size() : 0;
        for (std::size_t i = first; i < v.size(); ++i) {
          Check(v[i], argument, document, pointer + "/" + std::to_string(i), errors);
        }
      } else if (keyword == "minItems") {
        if (v.is_array() && v.size() < argument.get<std::size_t>()) fail("too few items");
      } else if (keyword == "maxItems") {
        if (v.is_array() && v.size() > argument.get<std::size_t>()) fail("too many items");
      } else if (keyword == "minLength") {
        if (v.is_string() && v.get<std::string>().size() < argument.get<std::size_t>()) {
          fail("string too short");
        }
      } else if (keyword == "minimum") {
        if (v.is_number() && !(v.get<double>() >= argument.get<double>())) fail("below minimum");
      } else if (keyword == "maximum") {
        if (v.is_number() && !(v.get<double>() <= argument.get<double>())) fail("above maximum");
      } else if (keyword == "exclusiveMinimum") {
        if (v.is_number() && !(v.get<double>() > argument.get<double>())) fail("not above minimum");
      } else if (keyword == "exclusiveMaximum") {
        if (v.is_number() && !(v.get<double>() < argument.get<double>())) fail("not below maximum");
      } else if (keyword == "oneOf") {
        int matches = 0;
        for (const json& sub : argument) {
          std::vector<std::string> sub_errors;
          Check(v, sub, document, pointer, &sub_errors);
          matches += sub_errors.empty() ? 1 : 0;
        }
        if (matches != 1) fail("matches " + std::to_string(matches) + " of oneOf");
      } else if (keyword == "not") {
        std::vector<std::string> sub_errors;
        Check(v, argument, document, pointer, &sub_errors);
        if (sub_errors.empty()) fail("matches a 'not' schema");
      } else {
        ADD_FAILURE() << "schema keyword '" << keyword << "' at " << pointer
                      << " is not supported by this test's validator";
      }
    }
  }

  std::map<std::string, json> documents_;
};

// ---------------------------------------------------------------------------------------------
// Walking a schema: one case per property (a leaf value) and per object (for unknown keys).

struct PropertyCase {
  std::string pointer;  // of the property in the instance
  json without;         // the instance with the property's context only
  json with;            // the same with the property set to `value`
  json value;
  bool is_default;  // `value` is the schema's default (not just an example)
  std::string description;
};

struct ObjectCase {
  std::string pointer;  // of the object in the instance
  json instance;        // a minimal valid instance containing that object
};

const json* Annotation(const json& property, const json& resolved, const char* name) {
  if (property.contains(name)) return &property[name];
  if (resolved.contains(name)) return &resolved[name];
  return nullptr;
}

bool IsObjectSchema(const json& s) {
  return s.value("type", "") == "object" && s.contains("properties");
}

class SchemaWalker {
 public:
  SchemaWalker(const SchemaSet& schemas, std::string document)
      : schemas_(schemas), document_(std::move(document)) {}

  void Walk() {
    objects.push_back({"", json::object()});
    WalkObject(schemas_.Root(document_), document_, json::object(), "");
  }

  std::vector<PropertyCase> properties;
  std::vector<ObjectCase> objects;

 private:
  // A value for a schema that is not an object: its default, else its first example.
  json LeafValue(const json& property, const json& resolved, const std::string& pointer) const {
    if (const json* d = Annotation(property, resolved, "default")) return *d;
    if (const json* e = Annotation(property, resolved, "examples")) return (*e)[0];
    ADD_FAILURE() << document_ << ": " << pointer << " has neither a default nor an example";
    return nullptr;
  }

  // The smallest instance of an object schema: its required members.
  json MinimalObject(const json& schema, const std::string& document,
                     const std::string& pointer) const {
    json out = json::object();
    for (const json& name : schema.value("required", json::array())) {
      const std::string key = name.get<std::string>();
      std::string doc = document;
      const json& property = schema["properties"][key];
      const json& resolved = schemas_.Resolve(property, &doc);
      out[key] = LeafValue(property, resolved, pointer + "/" + key);
    }
    return out;
  }

  // `instance` holds the object at `pointer` (with its required members).
  void WalkObject(const json& schema, const std::string& document, const json& instance,
                  const std::string& pointer) {
    EXPECT_EQ(schema.value("additionalProperties", json(true)), json(false))
        << document << ": object at " << pointer << " must set additionalProperties false";
    for (const auto& [key, property] : schema["properties"].items()) {
      const std::string child = pointer + "/" + key;
      json context = instance;
      // dependentSchemas: a member that needs a sibling with a fixed value (ship channels need
      // "model": "harmonics").
      if (schema.contains("dependentSchemas") && schema["dependentSchemas"].contains(key)) {
        std::string doc = document;
        const json& dependent = schemas_.Resolve(schema["dependentSchemas"][key], &doc);
        for (const json& name : dependent.value("required", json::array())) {
          const std::string sibling = name.get<std::string>();
          context[json::json_pointer(pointer + "/" + sibling)] =
              dependent["properties"][sibling]["const"];
        }
      }
      std::string doc = document;
      const json& resolved = schemas_.Resolve(property, &doc);
      const bool external = doc != document;  // gain_overrides: a gain set, checked on its own
      const json* default_value = Annotation(property, resolved, "default");
      if (!external && IsObjectSchema(resolved)) {
        json with = context;
        with[json::json_pointer(child)] = MinimalObject(resolved, doc, child);
        objects.push_back({child, with});
        WalkObject(resolved, doc, with, child);
      } else if (!external && resolved.value("type", "") == "array" && resolved.contains("items")) {
        std::string item_doc = doc;
        const json& items = schemas_.Resolve(resolved["items"], &item_doc);
        if (IsObjectSchema(items)) {
          json with = context;
          with[json::json_pointer(child)] = json::array({MinimalObject(items, item_doc, child)});
          objects.push_back({child + "/0", with});
          WalkObject(items, item_doc, with, child + "/0");
          if (default_value == nullptr) continue;
        }
      }
      if (!external && IsObjectSchema(resolved) && default_value == nullptr) continue;
      PropertyCase c;
      c.pointer = child;
      c.without = context;
      c.value = LeafValue(property, resolved, child);
      c.with = context;
      c.with[json::json_pointer(child)] = c.value;
      c.is_default = default_value != nullptr;
      c.description = property.value("description", "") + " " + resolved.value("description", "");
      // A required member is in the context already: "without" cannot leave it out.
      if (context.contains(json::json_pointer(child))) c.is_default = false;
      properties.push_back(std::move(c));
    }
  }

  const SchemaSet& schemas_;
  std::string document_;
};

// Every property name anywhere in a schema document (following local $refs).
void CollectPropertyNames(const json& node, std::set<std::string>* out) {
  if (node.is_object()) {
    if (node.contains("properties") && node["properties"].is_object()) {
      for (const auto& item : node["properties"].items()) out->insert(item.key());
    }
    for (const auto& item : node.items()) CollectPropertyNames(item.value(), out);
  } else if (node.is_array()) {
    for (const json& element : node) CollectPropertyNames(element, out);
  }
}

// ---------------------------------------------------------------------------------------------
// What the loader made of a document, as JSON (so a difference prints readably).

json ChannelJson(const MotionChannel& c) {
  json h = json::array();
  for (const Harmonic& x : c.harmonics) h.push_back({x.amplitude, x.frequency_hz, x.phase_rad});
  return {{"offset", c.offset}, {"harmonics", h}};
}

json CraneJson(const CraneParameters& p) {
  return {p.trolley_mass_kg,
          p.payload_mass_kg,
          p.rope_length_m,
          p.crane_height_m,
          p.gravity_mps2,
          p.trolley_viscous_friction_Nspm,
          p.trolley_coulomb_friction_N,
          p.coulomb_smoothing_mps,
          p.swing_damping_Nmsprad};
}

template <typename V>
json VectorJson(const V& v) {
  json out = json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

template <int N>
json PulsesJson(const std::vector<Pulse<N>>& pulses) {
  json out = json::array();
  for (const auto& p : pulses) {
    out.push_back({p.start_s, p.duration_s, static_cast<int>(p.shape), VectorJson(p.peak)});
  }
  return out;
}

json ScenarioFingerprint(const Scenario& s) {
  const IntegratorSettings& i = s.simulation.integrator;
  const ReferenceSettings& r = s.reference;
  json controllers = json::array();
  for (ControlLaw law : s.controllers) controllers.push_back(std::string(ControlLawName(law)));
  return {
      {"description", s.description},
      {"plant", CraneJson(s.plant)},
      {"nominal", CraneJson(s.nominal)},
      {"ship",
       {s.ship.still(), ChannelJson(s.ship.roll()), ChannelJson(s.ship.pitch()),
        ChannelJson(s.ship.heave())}},
      {"reference",
       {static_cast<int>(r.kind), static_cast<int>(r.mapping), VectorJson(r.center_m), r.radius_m,
        r.angular_rate_radps, VectorJson(r.move_to_m), r.move_start_s, r.move_duration_s}},
      {"disturbances",
       {VectorJson(s.disturbances.constant_generalized),
        VectorJson(s.disturbances.constant_payload_force_N),
        PulsesJson(s.disturbances.generalized_pulses), PulsesJson(s.disturbances.payload_pulses)}},
      {"initial", VectorJson(s.initial_state)},
      {"sample_period_s", s.sample_period_s},
      {"simulation",
       {s.simulation.duration_s, s.simulation.max_swing_rad, s.simulation.max_force_N,
        static_cast<int>(i.method), i.relative_tolerance, i.absolute_tolerance, i.rk4_substeps,
        i.reinit_on_input_change, i.max_steps_per_interval, i.max_step_s, i.max_order}},
      {"window_starts_s", s.window_starts_s},
      {"controllers", controllers},
      {"gains", s.gains_ref},
      {"gain_overrides", s.gain_overrides},
  };
}

json GainsFingerprint(const GainSet& set) {
  const ControllerGains& g = set.gains;
  // JSON cannot hold the infinities of the "absent" defaults: print them.
  auto number = [](double v) { return std::isfinite(v) ? json(v) : json(std::to_string(v)); };
  return {
      {"description", set.resolved.value("description", "")},
      {"lambda",
       {VectorJson(g.surface.lambda1), VectorJson(g.surface.lambda2),
        VectorJson(g.surface.lambda3)}},
      {"include_reference_acceleration", g.include_reference_acceleration},
      {"smc", {VectorJson(g.k_smc_N), VectorJson(g.boundary_layer)}},
      {"adaptation",
       {g.k_star_initial_N, g.alpha, g.beta_N, g.epsilon_factor, number(g.k_star_min_N),
        number(g.exp_sigma_cap)}},
      {"kappa", VectorJson(g.kappa)},
      {"anti_windup", g.anti_windup},
      {"actuator", {number(g.force_limit_N), g.delay_samples}},
  };
}

// ---------------------------------------------------------------------------------------------
// The key names a loader source reads: string literals passed as the first argument of a
// JsonReader accessor (`r.Number("duration_s", ...)`, `r.NumberArray<2>("peak")`) or as the second
// of a scenario.cpp helper (`ReadVec2(r, "center_m", ...)`). Returns (offset, key) pairs. A plain
// scan rather than std::regex: libstdc++'s <regex> trips -Wmaybe-uninitialized under the
// sanitizers.

bool IsIdentifierChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}

// The identifier that ends just before `end` (skipping one "<...>" template argument list).
std::string CalleeBefore(const std::string& text, std::size_t end) {
  if (end > 0 && text[end - 1] == '>') {
    const std::size_t open = text.rfind('<', end - 1);
    if (open == std::string::npos) return "";
    end = open;
  }
  std::size_t begin = end;
  while (begin > 0 && IsIdentifierChar(text[begin - 1])) --begin;
  return text.substr(begin, end - begin);
}

std::vector<std::pair<std::size_t, std::string>> KeysReadIn(const std::string& source) {
  static const std::set<std::string> kAccessors = {
      "Number",  "Integer", "Bool",     "String",         "Enum",   "NumberArray",
      "Numbers", "Strings", "Objects",  "OptionalObject", "Object", "Raw",
      "Skip",    "Has",     "Positive", "NonNegative",    "InRange"};
  static const std::set<std::string> kHelpers = {"ReadVec2", "ReadVector", "ReadPulse"};
  std::vector<std::pair<std::size_t, std::string>> out;
  for (std::size_t quote = source.find('"'); quote != std::string::npos;
       quote = source.find('"', quote + 1)) {
    const std::size_t close = source.find('"', quote + 1);
    if (close == std::string::npos) break;
    const std::string literal = source.substr(quote + 1, close - quote - 1);
    const bool key_like = !literal.empty() &&
                          std::islower(static_cast<unsigned char>(literal[0])) &&
                          std::all_of(literal.begin(), literal.end(), IsIdentifierChar);
    if (key_like && quote > 0 && source[quote - 1] == '(' &&
        kAccessors.count(CalleeBefore(source, quote - 1)) != 0) {
      out.emplace_back(quote, literal);
    } else if (key_like && quote > 2 && source.compare(quote - 2, 2, ", ") == 0) {
      // helper(identifier, "key"
      std::size_t begin = quote - 2;
      while (begin > 0 && IsIdentifierChar(source[begin - 1])) --begin;
      if (begin > 0 && begin < quote - 2 && source[begin - 1] == '(' &&
          kHelpers.count(CalleeBefore(source, begin - 1)) != 0) {
        out.emplace_back(quote, literal);
      }
    }
    quote = close;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

class ScenarioSchema : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("cranebench_schema_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A ship record that covers the default 100 s, for a schema example naming "record.csv":
    // t [s], roll, pitch [deg] every 0.05 s.
    std::ofstream csv(dir_ / "record.csv");
    csv << "t,roll,pitch\n";
    for (int i = 0; i <= 2100; ++i) {
      const double t = 0.05 * i;
      csv << t << "," << 2.0 * std::sin(0.785 * t) << "," << 1.5 * std::sin(0.628 * t + 0.3)
          << "\n";
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& name, const json& document) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << document.dump(2);
    return path;
  }

  // Loads the document as a scenario file and its gain set; "" on success, else the error.
  std::string LoadScenarioError(const json& document, json* fingerprint = nullptr) {
    try {
      // As `cranebench validate` does: the scenario, then the gain set it names.
      const Scenario s = LoadScenario(Write("case.json", document));
      (void)LoadGainSet(s.gains_ref, dir_, s.gain_overrides);
      if (fingerprint != nullptr) *fingerprint = ScenarioFingerprint(s);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string LoadGainsError(const json& document, json* fingerprint = nullptr) {
    try {
      const GainSet g = LoadGainSet(Write("case.json", document).string());
      if (fingerprint != nullptr) *fingerprint = GainsFingerprint(g);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  SchemaSet schemas_;
  fs::path dir_;
};

TEST_F(ScenarioSchema, SchemasDeclareDraft202012AndUnitsForEveryNumber) {
  for (const char* name : {"scenario.schema.json", "gain-set.schema.json"}) {
    const json& root = schemas_.Root(name);
    EXPECT_EQ(root.value("$schema", ""), "https://json-schema.org/draft/2020-12/schema") << name;
    SchemaWalker walker(schemas_, name);
    walker.Walk();
    EXPECT_GT(walker.properties.size(), 10u) << name;
    for (const PropertyCase& c : walker.properties) {
      // Numbers (and arrays of them) carry their unit in the description: "[m/s]", "[-]".
      const bool numeric =
          c.value.is_number() || (c.value.is_array() && !c.value.empty() && c.value[0].is_number());
      if (!numeric) continue;
      EXPECT_NE(c.description.find('['), std::string::npos)
          << name << " " << c.pointer << ": no [unit] in '" << c.description << "'";
    }
  }
}

TEST_F(ScenarioSchema, EveryScenarioPropertyLoadsAndItsDefaultIsTheLoadersDefault) {
  SchemaWalker walker(schemas_, "scenario.schema.json");
  walker.Walk();
  EXPECT_GE(walker.properties.size(), 60u);
  for (const PropertyCase& c : walker.properties) {
    SCOPED_TRACE(c.pointer + " = " + c.value.dump());
    EXPECT_TRUE(schemas_.Validate(c.with, "scenario.schema.json").empty()) << c.with.dump();
    json with, without;
    ASSERT_EQ(LoadScenarioError(c.with, &with), "") << c.with.dump();
    if (!c.is_default) continue;
    ASSERT_EQ(LoadScenarioError(c.without, &without), "") << c.without.dump();
    EXPECT_EQ(with, without) << "the schema default differs from the loader's";
  }
}

TEST_F(ScenarioSchema, EveryGainSetPropertyLoadsAndItsDefaultIsTheLoadersDefault) {
  SchemaWalker walker(schemas_, "gain-set.schema.json");
  walker.Walk();
  EXPECT_EQ(walker.properties.size(), 18u);
  for (const PropertyCase& c : walker.properties) {
    SCOPED_TRACE(c.pointer + " = " + c.value.dump());
    EXPECT_TRUE(schemas_.Validate(c.with, "gain-set.schema.json").empty()) << c.with.dump();
    json with, without;
    ASSERT_EQ(LoadGainsError(c.with, &with), "") << c.with.dump();
    if (!c.is_default) continue;
    ASSERT_EQ(LoadGainsError(c.without, &without), "") << c.without.dump();
    EXPECT_EQ(with, without) << "the schema default differs from the loader's";
  }
}

TEST_F(ScenarioSchema, LoaderRejectsAKeyNotInTheSchemaInEveryObject) {
  for (const char* name : {"scenario.schema.json", "gain-set.schema.json"}) {
    SchemaWalker walker(schemas_, name);
    walker.Walk();
    if (std::string(name) == "scenario.schema.json") {
      // At least: top, simulation, integrator, plant, nominal, ship, 3 channels, 3 harmonic
      // items, reference, initial, disturbances, 2 pulse items, metrics.
      EXPECT_GE(walker.objects.size(), 18u);
    }
    for (const ObjectCase& c : walker.objects) {
      const std::string bad_pointer = c.pointer + "/zz_not_a_key";
      SCOPED_TRACE(std::string(name) + " " + bad_pointer);
      json instance = c.instance;
      instance[json::json_pointer(bad_pointer)] = 1;
      EXPECT_FALSE(schemas_.Validate(instance, name).empty());
      const std::string error = std::string(name) == "scenario.schema.json"
                                    ? LoadScenarioError(instance)
                                    : LoadGainsError(instance);
      EXPECT_EQ(error,
                (dir_ / "case.json").string() + ":" + bad_pointer + ": unknown key 'zz_not_a_key'");
    }
  }
}

// The keys scenario.cpp reads, found in its source: scenario sections before LoadGainSet, gain-set
// keys after it. A change of reading style that hides the keys from this scan fails the count.
TEST_F(ScenarioSchema, EveryKeyTheLoaderReadsIsInTheSchemaAndViceVersa) {
  const std::string source = ReadText(kScenarioDir / "reader" / "scenario.cpp");
  const std::size_t split = source.find("GainSet LoadGainSet(");
  ASSERT_NE(split, std::string::npos);
  std::set<std::string> scenario_keys, gain_keys;
  for (const auto& [position, key] : KeysReadIn(source)) {
    (position < split ? scenario_keys : gain_keys).insert(key);
  }
  EXPECT_GE(scenario_keys.size(), 60u);
  EXPECT_EQ(gain_keys.size(), 17u);  // all but extends, which the JSON layer resolves

  for (const auto& [document, keys] :
       {std::pair{std::string("scenario.schema.json"), scenario_keys},
        std::pair{std::string("gain-set.schema.json"), gain_keys}}) {
    std::set<std::string> properties;
    CollectPropertyNames(schemas_.Root(document), &properties);
    for (const std::string& key : keys) {
      EXPECT_EQ(properties.count(key), 1u)
          << "the loader reads '" << key << "', " << document << " does not list it";
    }
    for (const std::string& property : properties) {
      if (property == "extends") continue;
      // "model" in the dependentSchemas fragment is ship/model.
      EXPECT_EQ(keys.count(property), 1u)
          << document << " lists '" << property << "', the loader never reads it";
    }
  }
}

TEST_F(ScenarioSchema, ShippedFilesAreValidAsWrittenAndResolved) {
  for (const std::string& name : ShippedScenarioNames()) {
    SCOPED_TRACE(name);
    const fs::path path = ShippedDataDir() / (name + ".json");
    const std::vector<std::string> raw = schemas_.Validate(ReadJson(path), "scenario.schema.json");
    EXPECT_TRUE(raw.empty()) << raw.front();
    const std::vector<std::string> resolved =
        schemas_.Validate(LoadScenario(path).resolved, "scenario.schema.json");
    EXPECT_TRUE(resolved.empty()) << resolved.front();
  }
  const std::vector<std::string> gain_sets = ShippedGainSetNames();
  // paper and paper-saturated at least; every file in scenarios/gains/ is checked.
  EXPECT_EQ(std::count(gain_sets.begin(), gain_sets.end(), "paper"), 1);
  EXPECT_EQ(std::count(gain_sets.begin(), gain_sets.end(), "paper-saturated"), 1);
  for (const std::string& name : gain_sets) {
    SCOPED_TRACE(name);
    const fs::path path = ShippedDataDir() / "gains" / (name + ".json");
    const std::vector<std::string> raw = schemas_.Validate(ReadJson(path), "gain-set.schema.json");
    EXPECT_TRUE(raw.empty()) << raw.front();
    const std::vector<std::string> resolved =
        schemas_.Validate(LoadGainSet(name).resolved, "gain-set.schema.json");
    EXPECT_TRUE(resolved.empty()) << resolved.front();
  }
}

// The validator is not vacuous: it refuses what the loader refuses, for the common mistakes.
TEST_F(ScenarioSchema, ValidatorRejectsTypicalMistakes) {
  const std::vector<std::pair<json, std::string>> scenario_cases = {
      {{{"plant", {{"payload_mass_kg", -1}}}}, "/plant/payload_mass_kg: not above minimum"},
      {{{"plant", {{"payload_mass_kg", "heavy"}}}}, "/plant/payload_mass_kg: not of type"},
      {{{"plant", {{"payload_mas_kg", 1}}}}, "/plant: unknown property 'payload_mas_kg'"},
      {{{"simulation", {{"integrator", {{"method", "cvode"}}}}}},
       "/simulation/integrator/method: \"cvode\" not in"},
      {{{"simulation", {{"integrator", {{"rk4_substeps", 2.5}}}}}},
       "/simulation/integrator/rk4_substeps: not of type"},
      {{{"controllers", json::array({"pid"})}}, "/controllers/0: \"pid\" not in"},
      {{{"controllers", json::array()}}, "/controllers: too few items"},
      {{{"initial", {{"delta_rad", 2}}}}, "/initial/delta_rad: above maximum"},
      {{{"ship", {{"roll_deg", {{"offset", 1}}}}}}, "/ship: missing \"model\""},
      {{{"metrics", {{"window_starts_s", {1, 2}}}}}, "/metrics/window_starts_s/0: 1 is not 0"},
      {{{"disturbances", {{"payload_pulses", {{{"start_s", 1}}}}}}},
       "/disturbances/payload_pulses/0: missing \"duration_s\""},
      {{{"gain_overrides", {{"alpha", -3}}}}, "/gain_overrides/alpha: not above minimum"},
      {{{"extends", 3}}, "/extends: matches 0 of oneOf"},
  };
  for (const auto& [instance, expected] : scenario_cases) {
    const std::vector<std::string> errors = schemas_.Validate(instance, "scenario.schema.json");
    ASSERT_FALSE(errors.empty()) << instance.dump();
    EXPECT_EQ(errors.front().rfind(expected, 0), 0u) << errors.front() << " vs " << expected;
    EXPECT_NE(LoadScenarioError(instance), "") << instance.dump();
  }
  const std::vector<std::pair<json, std::string>> gain_cases = {
      {{{"lambda1", {-1, 150}}}, "/lambda1/0: not above minimum"},
      {{{"lambda1", {1, 2, 3}}}, "/lambda1: too many items"},
      {{{"delay_samples", 2.5}}, "/delay_samples: not of type"},
      {{{"force_limit_N", 0}}, "/force_limit_N: not above minimum"},
      {{{"lamda1", {1, 1}}}, ": unknown property 'lamda1'"},
  };
  for (const auto& [instance, expected] : gain_cases) {
    const std::vector<std::string> errors = schemas_.Validate(instance, "gain-set.schema.json");
    ASSERT_FALSE(errors.empty()) << instance.dump();
    EXPECT_EQ(errors.front().rfind(expected, 0), 0u) << errors.front() << " vs " << expected;
    EXPECT_NE(LoadGainsError(instance), "") << instance.dump();
  }
}

}  // namespace
}  // namespace cranebench
