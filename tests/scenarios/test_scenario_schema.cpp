// The defaults written in scenarios/scenario.schema.json and scenarios/gain-set.schema.json (and
// in scenarios/README.md, which tests/schema/check_schemas.py compares with the schemas) are the
// loader's: every property, set alone to its schema default (or first example), loads, and where
// the schema states a default the loaded result equals that of the key left out. The schemas are
// read as plain JSON to list their properties; whether a document is valid under them is
// tests/schema/check_schemas.py's business (jsonschema), which also checks that the schemas and
// the loader (`cranebench validate`) agree on a corpus of accepted and refused documents.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "json/json_document.hpp"
#include "plant/ship_table.hpp"
#include "scenarios/reader/document_kind.hpp"
#include "scenarios/reader/scenario.hpp"
#include "support/scratch_dir.hpp"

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

// ---------------------------------------------------------------------------------------------
// The two schema documents, for their properties, defaults and examples.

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

 private:
  std::map<std::string, json> documents_;
};

// ---------------------------------------------------------------------------------------------
// Walking a schema: one case per property (a leaf value, or an object with a default).

struct PropertyCase {
  std::string pointer;  // of the property in the instance
  json without;         // the instance with the property's context only
  json with;            // the same with the property set to `value`
  json value;
  bool is_default;  // `value` is the schema's default (not just an example)
};

const json* Annotation(const json& property, const json& resolved, const char* name) {
  if (property.contains(name)) return &property[name];
  if (resolved.contains(name)) return &resolved[name];
  return nullptr;
}

// "type": "object" or "type": ["object", "null"] (a member a null may delete).
bool TypeIncludes(const json& schema, const std::string& type) {
  const json& t = schema.value("type", json());
  return t == type || (t.is_array() && std::find(t.begin(), t.end(), type) != t.end());
}

// A member that refers to another schema document (gain_overrides: a gain set, walked on its own).
bool RefersToAnotherDocument(const json& property) {
  for (const json& option : property.value("anyOf", json::array())) {
    if (option.value("$ref", "#").front() != '#') return true;
  }
  return property.value("$ref", "#").front() != '#';
}

class SchemaWalker {
 public:
  SchemaWalker(const SchemaSet& schemas, std::string document)
      : schemas_(schemas), document_(std::move(document)) {
    const json& root = schemas_.Root(document_);
    // A document without parents must hold what withoutParents requires.
    if (root.contains("else")) {
      std::string doc = document_;
      without_parents_ = schemas_.Resolve(root["else"], &doc);
    }
    // The ship model each ship key belongs to: the "if model is not M then no M keys" rules.
    if (root.contains("properties") && root["properties"].contains("ship")) {
      const json::json_pointer other_model("/if/properties/model/not/const");
      for (const json& rule : root["properties"]["ship"].value("allOf", json::array())) {
        if (!rule.contains(other_model) || !rule.contains("then")) continue;
        std::string doc = document_;
        for (const auto& item : schemas_.Resolve(rule["then"], &doc).at("properties").items()) {
          ship_model_of_[item.key()] = rule.at(other_model).get<std::string>();
        }
      }
    }
  }

  void Walk() { WalkObject(schemas_.Root(document_), document_, json::object(), ""); }

  std::vector<PropertyCase> properties;
  std::map<std::string, std::string> ship_model_of_;  // "roll_deg" -> "harmonics"

 private:
  // A value for a schema that is not an object: its default, else its first example.
  json LeafValue(const json& property, const json& resolved, const std::string& pointer) const {
    if (const json* d = Annotation(property, resolved, "default")) return *d;
    if (const json* e = Annotation(property, resolved, "examples")) return (*e)[0];
    ADD_FAILURE() << document_ << ": " << pointer << " has neither a default nor an example";
    return nullptr;
  }

  // The members withoutParents requires of the object at `pointer` (none below an array).
  json RequiredAt(const std::string& pointer) const {
    const json* node = &without_parents_;
    for (const std::string& token : Split(pointer)) {
      if (!node->contains("properties") || !(*node)["properties"].contains(token)) {
        return json::array();
      }
      node = &(*node)["properties"][token];
    }
    return node->value("required", json::array());
  }

  // The tokens of a pointer built by the walker (keys without '/' or '~'); "" has none.
  static std::vector<std::string> Split(const std::string& pointer) {
    std::vector<std::string> tokens;
    for (std::size_t start = 1; start <= pointer.size();) {
      const std::size_t slash = pointer.find('/', start);
      const std::size_t end = slash == std::string::npos ? pointer.size() : slash;
      tokens.push_back(pointer.substr(start, end - start));
      start = end + 1;
    }
    return tokens;
  }

  // The smallest instance of an object schema: its required members.
  json MinimalObject(const json& schema, const std::string& document,
                     const std::string& pointer) const {
    json required = schema.value("required", json::array());
    if (document == document_) {
      for (const json& name : RequiredAt(pointer)) required.push_back(name);
    }
    json out = json::object();
    for (const json& name : required) {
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
    for (const auto& [key, property] : schema["properties"].items()) {
      const std::string child = pointer + "/" + key;
      json context = instance;
      // A ship key needs its model.
      if (pointer == "/ship" && ship_model_of_.count(key) != 0) {
        context[json::json_pointer("/ship/model")] = ship_model_of_.at(key);
      }
      std::string doc = document;
      const json& resolved = schemas_.Resolve(property, &doc);
      const bool external = RefersToAnotherDocument(property);
      const bool object = !external && resolved.contains("properties") &&
                          (TypeIncludes(property, "object") || TypeIncludes(resolved, "object"));
      const json* default_value = Annotation(property, resolved, "default");
      if (object) {
        json with = context;
        with[json::json_pointer(child)] = MinimalObject(resolved, doc, child);
        WalkObject(resolved, doc, with, child);
      } else if (!external && TypeIncludes(property, "array") && resolved.contains("items")) {
        std::string item_doc = doc;
        const json& items = schemas_.Resolve(resolved["items"], &item_doc);
        if (TypeIncludes(items, "object") && items.contains("properties")) {
          json with = context;
          with[json::json_pointer(child)] = json::array({MinimalObject(items, item_doc, child)});
          WalkObject(items, item_doc, with, child + "/0");
          if (default_value == nullptr) continue;
        }
      }
      if (object && default_value == nullptr) continue;
      PropertyCase c;
      c.pointer = child;
      c.without = context;
      c.value = LeafValue(property, resolved, child);
      c.with = context;
      c.with[json::json_pointer(child)] = c.value;
      c.is_default = default_value != nullptr;
      // A required member is in the context already: "without" cannot leave it out.
      if (context.contains(json::json_pointer(child))) c.is_default = false;
      properties.push_back(std::move(c));
    }
  }

  const SchemaSet& schemas_;
  std::string document_;
  json without_parents_ = json::object();
};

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
      {"ship_table",
       s.ship.table() == nullptr
           ? json()
           : json{s.ship.table()->start_time(), s.ship.table()->end_time(), s.ship_table_file}},
      {"sample_period_s", s.sample_period_s},
      {"simulation",
       {s.simulation.duration_s, s.simulation.max_swing_rad, s.simulation.max_force_N,
        static_cast<int>(i.method), static_cast<int>(i.tableau), i.relative_tolerance,
        i.absolute_tolerance, i.rk4_substeps, i.reinit_on_input_change, i.max_steps_per_interval,
        i.max_step_s, i.max_order, i.initial_step_s}},
      {"sensors",
       {VectorJson(s.sensors.quantization), VectorJson(s.sensors.noise_std),
        s.sensors.ship_noise_std_rad, s.sensors.velocity_filter_hz, s.sensors.seed}},
      // JSON cannot hold the infinity of "no limit": print it.
      {"actuator", std::to_string(s.actuator.rate_limit_N_per_s)},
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

class ScenarioSchema : public test_support::ScratchTest {
 protected:
  ScenarioSchema() {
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
  std::string WriteJson(const std::string& name, const json& document) {
    return Write(name, document.dump(2));
  }

  // Loads the document as a scenario file and its gain set; "" on success, else the error.
  std::string LoadScenarioError(const json& document, json* fingerprint = nullptr) {
    try {
      // As `cranebench validate` does: the scenario, then the gain set it names.
      const Scenario s = LoadScenario(WriteJson("case.json", document));
      (void)LoadGainSet(s);
      if (fingerprint != nullptr) *fingerprint = ScenarioFingerprint(s);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string LoadGainsError(const json& document, json* fingerprint = nullptr) {
    try {
      const GainSet g = LoadGainSet(WriteJson("case.json", document));
      if (fingerprint != nullptr) *fingerprint = GainsFingerprint(g);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  // Every property set alone loads (load(document, &fingerprint) is "") and, where the schema
  // states a default, the loaded result equals that of the key left out.
  template <typename Load>
  void ExpectEveryPropertyLoadsWithTheLoadersDefault(const SchemaWalker& walker, Load load) {
    for (const PropertyCase& c : walker.properties) {
      SCOPED_TRACE(c.pointer + " = " + c.value.dump());
      json with, without;
      ASSERT_EQ(load(c.with, &with), "") << c.with.dump();
      if (!c.is_default) continue;
      ASSERT_EQ(load(c.without, &without), "") << c.without.dump();
      EXPECT_EQ(with, without) << "the schema default differs from the loader's";
    }
  }

  SchemaSet schemas_;
};

TEST_F(ScenarioSchema, EveryScenarioPropertyLoadsAndItsDefaultIsTheLoadersDefault) {
  SchemaWalker walker(schemas_, "scenario.schema.json");
  walker.Walk();
  EXPECT_GE(walker.properties.size(), 80u);
  // The ship model rules name the keys of each model.
  EXPECT_EQ(walker.ship_model_of_.size(), 8u);
  ExpectEveryPropertyLoadsWithTheLoadersDefault(walker, [&](const json& document, json* result) {
    return LoadScenarioError(document, result);
  });
}

TEST_F(ScenarioSchema, EveryGainSetPropertyLoadsAndItsDefaultIsTheLoadersDefault) {
  SchemaWalker walker(schemas_, "gain-set.schema.json");
  walker.Walk();
  EXPECT_EQ(walker.properties.size(), 18u);
  ExpectEveryPropertyLoadsWithTheLoadersDefault(
      walker, [&](const json& document, json* result) { return LoadGainsError(document, result); });
}

// ---------------------------------------------------------------------------------------------
// The kinds of file (scenarios/reader/document_kind.hpp): each is told by the keys only it has,
// which are those of its schema that no other kind has.

TEST(DocumentKinds, OwnKeysAreTheKeysOfOneKindAlone) {
  std::map<DocumentKind, std::set<std::string>> keys;
  const std::vector<std::pair<DocumentKind, const char*>> schemas = {
      {DocumentKind::kScenario, "scenario.schema.json"},
      {DocumentKind::kGainSet, "gain-set.schema.json"},
      {DocumentKind::kTune, "tune.schema.json"}};
  for (const auto& [kind, schema] : schemas) {
    const json document = ReadJson(kScenarioDir / schema);
    for (const auto& item : document.at("properties").items()) keys[kind].insert(item.key());
    EXPECT_GT(keys[kind].size(), 3u) << schema;
  }
  // No schema: the keys LoadSweep reads (scenarios/reader/sweep_file.cpp), and those of
  // metrics.json (output/run_outputs.cpp).
  keys[DocumentKind::kSweep] = {"axes",  "base",       "controllers", "description", "extends",
                                "gains", "integrator", "mode",        "seed",        "set"};
  keys[DocumentKind::kMetrics] = {"cranebench_version", "runs"};
  for (const auto& [kind, own] : keys) {
    std::set<std::string> alone;
    for (const std::string& key : own) {
      bool shared = false;
      for (const auto& [other, other_keys] : keys) shared |= other != kind && other_keys.count(key);
      if (!shared) alone.insert(key);
    }
    const std::vector<std::string_view>& listed = KindKeys(kind);
    EXPECT_EQ(std::set<std::string>(listed.begin(), listed.end()), alone) << KindName(kind);
  }
}

TEST(DocumentKinds, TheKindWithTheMostOwnKeys) {
  EXPECT_EQ(RecognizeKind(json::parse(R"({"lambda1": 1, "description": ""})")),
            DocumentKind::kGainSet);
  EXPECT_EQ(RecognizeKind(json::parse(R"({"plant": {}, "ship": {}, "alpha": 1})")),
            DocumentKind::kScenario);
  EXPECT_EQ(RecognizeKind(json::parse(R"({"plant": {}, "alpha": 1})")), DocumentKind::kUnknown);
  EXPECT_EQ(RecognizeKind(json::parse(R"({"description": "", "gains": "paper"})")),
            DocumentKind::kUnknown);
  EXPECT_EQ(RecognizeKind(json::parse("[1]")), DocumentKind::kUnknown);
  EXPECT_FALSE(OtherKind(json::parse(R"({"plant": {}})"), DocumentKind::kScenario));
  EXPECT_EQ(OtherKind(json::parse(R"({"axes": []})"), DocumentKind::kTune),
            "a sweep file, not a tune file: run it with `cranebench sweep`, or name it in a "
            "tune's {\"training\": {\"sweep\": ...}}");
}

}  // namespace
}  // namespace cranebench
