// `cranebench schema KIND [--markdown]`: the JSON Schema of an input file kind, or its key table
// for scenarios/README.md, generated from the field tables (core/fields.hpp): each key's type,
// range, default, documentation and unit come from its FieldSpec and the member's default; only
// what is structural (the document's own description, `extends`, `description`; for a scenario the
// sections without a table and the conditions between keys, cli/scenario_schema_structure.cpp) is
// written by hand. The committed scenarios/*.schema.json and the README's key tables are this
// output (scripts/update_generated.sh writes them; the CTest schema_generated_files_current fails
// when they differ).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/scenario_schema_structure.hpp"
#include "controllers/controller.hpp"
#include "controllers/law_table.hpp"
#include "controllers/plugin_law.hpp"
#include "core/error.hpp"
#include "core/fields.hpp"
#include "core/format.hpp"
#include "plant/ship_spectrum.hpp"
#include "scenarios/reader/scenario.hpp"
#include "scenarios/reader/sweep_file.hpp"
#include "scenarios/reader/tune_file.hpp"

namespace cranebench {
namespace {

using Schema = nlohmann::ordered_json;

constexpr const char* kDraft = "https://json-schema.org/draft/2020-12/schema";

// A number as JSON: a whole number without ".0" (220, not 220.0); null when JSON cannot write it.
Schema NumberOf(double v) {
  if (!std::isfinite(v)) return nullptr;
  if (v == std::trunc(v) && std::abs(v) < 1e15) return static_cast<long long>(v);
  return v;
}

// The JSON Schema keywords of one range rule on a number.
void AddRuleKeywords(const FieldRule& rule, Schema* number) {
  switch (rule.kind) {
    case FieldRule::Kind::kPositive:
      (*number)["exclusiveMinimum"] = 0;
      break;
    case FieldRule::Kind::kNonNegative:
      (*number)["minimum"] = 0;
      break;
    case FieldRule::Kind::kInRange:
      (*number)["minimum"] = NumberOf(rule.min);
      (*number)["maximum"] = NumberOf(rule.max);
      break;
    case FieldRule::Kind::kAtLeast:
      (*number)["minimum"] = NumberOf(rule.min);
      break;
    case FieldRule::Kind::kAtMost:
      (*number)["maximum"] = NumberOf(rule.max);
      break;
    case FieldRule::Kind::kBounded:
      if (std::isfinite(rule.min)) {
        (*number)[rule.min_exclusive ? "exclusiveMinimum" : "minimum"] = NumberOf(rule.min);
      }
      if (std::isfinite(rule.max)) {
        (*number)[rule.max_exclusive ? "exclusiveMaximum" : "maximum"] = NumberOf(rule.max);
      }
      break;
    case FieldRule::Kind::kNone:
    case FieldRule::Kind::kFinite:      // JSON has no infinity: every number is finite
    case FieldRule::Kind::kNotPlusInf:  // likewise
      break;
  }
}

// A value the rules accept, for a key without a default JSON can write (±∞, NaN, a required key):
// the schema's example, from the first rule that bounds the value.
double ExampleOf(const FieldSpec& spec) {
  for (const FieldRule* rule : {&spec.rule, &spec.also, &spec.validated}) {
    switch (rule->kind) {
      case FieldRule::Kind::kPositive:
        return 1.0;
      case FieldRule::Kind::kInRange:
      case FieldRule::Kind::kAtLeast:
        return rule->min;
      case FieldRule::Kind::kAtMost:
        return rule->max;
      case FieldRule::Kind::kNonNegative:
        return 0.0;
      default:
        break;
    }
  }
  return 0.0;
}

// The range keywords of a number: its rules, and for an integer the bounds of its type (at most
// the largest int64, what the reader takes) where no rule sets one.
template <class T>
Schema NumberSchema(const FieldSpec& spec) {
  Schema number = {{"type", std::is_integral_v<T> ? "integer" : "number"}};
  AddRuleKeywords(spec.rule, &number);
  AddRuleKeywords(spec.also, &number);
  AddRuleKeywords(spec.validated, &number);
  if constexpr (std::is_integral_v<T>) {
    if (!number.contains("minimum") && !number.contains("exclusiveMinimum")) {
      number["minimum"] = static_cast<long long>(std::numeric_limits<T>::lowest());
    }
    if (!number.contains("maximum")) {
      // std::uint64_t (a seed): the reader takes what an int64 holds.
      number["maximum"] = std::numeric_limits<T>::digits > std::numeric_limits<long long>::digits
                              ? std::numeric_limits<long long>::max()
                              : static_cast<long long>(std::numeric_limits<T>::max());
    }
  }
  return number;
}

// The JSON of a default member value, or null when JSON cannot write it (±∞).
template <class T>
Schema DefaultOf(const T& member) {
  if constexpr (FieldVector<T>) {
    Schema values = Schema::array();
    for (int i = 0; i < member.size(); ++i) {
      if (!std::isfinite(member[i])) return nullptr;
      values.push_back(NumberOf(member[i]));
    }
    return values;
  } else if constexpr (std::is_floating_point_v<T>) {
    return NumberOf(member);
  } else {
    return Schema(member);
  }
}

// The laws that use a gain key, in the law table's order ("every law" when all do).
std::string LawsOf(const FieldSpec& spec) {
  std::string laws;
  std::size_t count = 0;
  for (const LawSpec& law : ControlLaws()) {
    if (!UsesField(spec, law.law)) continue;
    laws += (laws.empty() ? "" : ", ") + std::string(law.name);
    ++count;
  }
  return count == ControlLaws().size() ? "every law" : laws;
}

// "doc [unit]. Absent: meaning." — the description of a key's property.
std::string DescriptionOf(const FieldSpec& spec) {
  std::string text(spec.doc);
  if (!spec.unit.empty()) text += " [" + std::string(spec.unit) + "]";
  text += ".";
  if (!spec.absent.empty()) text += " Absent: " + std::string(spec.absent) + ".";
  if (spec.laws != 0) text += " Used by: " + LawsOf(spec) + ".";
  return text;
}

template <class S, class Table = VisitFieldsOf>
Schema PropertiesOf(const S& defaults, bool nullable, Table table = {});

// The property of one key: a member of a document that a merge patch may delete, so its type also
// allows null when `nullable` and the key is not required (a required key has no default to fall
// back on: it has an example instead).
template <class T>
Schema PropertyOf(const FieldSpec& spec, const T& member, bool nullable) {
  nullable = nullable && !spec.required;
  Schema p;
  p["description"] = DescriptionOf(spec);
  auto type = [nullable](const char* name) {
    return nullable ? Schema::array({name, "null"}) : Schema(name);
  };
  Schema default_value;
  if constexpr (std::is_same_v<T, bool>) {
    p["type"] = type("boolean");
    default_value = member;
  } else if constexpr (std::is_enum_v<T>) {
    Schema names = Schema::array();
    for (const FieldChoice& c : spec.choices) names.push_back(c.name);
    if (nullable) names.push_back(nullptr);
    p["enum"] = names;
    default_value = std::string(ChoiceName(spec.choices, member));
  } else if constexpr (FieldVector<T>) {
    const Schema number = NumberSchema<typename T::Scalar>(spec);
    if (!spec.components.empty()) {
      // An object of named components, each a number that may be null (its default).
      p["type"] = type("object");
      p["additionalProperties"] = false;
      Schema parts = Schema::object();
      for (int i = 0; i < member.size(); ++i) {
        Schema part = {{"description", ComponentName(spec, i) + ": " + DescriptionOf(spec)}};
        part.update(number);
        if (nullable) part["type"] = type("number");
        if (std::isfinite(member[i])) part["default"] = NumberOf(member[i]);
        parts[ComponentName(spec, i)] = part;
      }
      p["properties"] = parts;
      return p;
    }
    p["type"] = type("array");
    p["items"] = number;
    p["minItems"] = T::RowsAtCompileTime;
    p["maxItems"] = T::RowsAtCompileTime;
    default_value = DefaultOf(member);
  } else if constexpr (std::is_arithmetic_v<T>) {
    const Schema number = NumberSchema<T>(spec);
    p["type"] = type(number["type"].template get<std::string>().c_str());
    for (const auto& [key, value] : number.items()) {
      if (key != "type") p[key] = value;
    }
    default_value = DefaultOf(member);
  } else {
    static_assert(FieldStruct<T>, "a field is a number, a bool, an enum, a vector or a table");
    p["type"] = type("object");
    p["additionalProperties"] = false;
    p["properties"] = PropertiesOf(member, nullable);
    return p;
  }
  // What an absent key means, when the table says it, is not the member's default: a key that
  // states it (or has none JSON can write, or is required) gets an example instead.
  if (!spec.required && spec.absent.empty() && !default_value.is_null()) {
    p["default"] = default_value;
  } else {
    p["examples"] = Schema::array({NumberOf(ExampleOf(spec))});
  }
  return p;
}

// Every key of a field table (a struct's VisitFields, or a table over another type), as the
// properties of an object.
template <class S, class Table>
Schema PropertiesOf(const S& defaults, bool nullable, Table table) {
  Schema properties = Schema::object();
  table(defaults, [&](const FieldSpec& spec, const auto& member) {
    properties[std::string(spec.key)] = PropertyOf(spec, member, nullable);
  });
  return properties;
}

// `extends` of a file kind that has parents: `what` names a bare name's kind.
Schema ExtendsProperty(const std::string& what, const std::string& example) {
  const Schema name = {{"type", "string"}, {"minLength", 1}};
  return {{"description",
           "Parent " + what +
               "(s), resolved by RFC 7386 JSON merge patch, a list applied in order, then this "
               "file. A name with '/' or a '.json' suffix is a path relative to this file's "
               "folder; a bare name (\"" +
               example + "\") is a shipped " + what + "."},
          {"oneOf", Schema::array({name, {{"type", "array"}, {"items", name}}})},
          {"examples", Schema::array({example})}};
}

Schema DescriptionProperty() {
  return {{"description", "Free text, shown by `cranebench list`."},
          {"type", Schema::array({"string", "null"})},
          {"default", ""}};
}

// A controller name: one of `names` (the built-in laws the place takes), or a law library
// (controllers/plugin_law.hpp) by path or by installed name, which only the loader can check.
Schema LawNameSchema(const Schema& names) {
  return {{"anyOf", Schema::array({{{"enum", names}},
                                   {{"description",
                                     "a law library's path (a '/' or a .so suffix), relative to "
                                     "this file's folder"},
                                    {"type", "string"},
                                    {"pattern", "(/|\\.so$)"}},
                                   {{"description",
                                     "an installed law library's name: <name>.so in "
                                     "CRANEBENCH_LAW_PATH or <prefix>/lib/cranebench/laws"},
                                    {"type", "string"},
                                    {"pattern", "^[a-z0-9-]{1,64}$"}}})}};
}

// The section of a loaded law in a gain set: its declared fields (controllers/plugin_law.hpp).
Schema LawSectionSchema(const LawSpec& law) {
  const PluginGainTable table{law.plugin};
  return {{"description", "The gains of " + std::string(law.name) + " (" +
                              law.plugin->path.string() + "): " + std::string(law.description)},
          {"type", Schema::array({"object", "null"})},
          {"additionalProperties", false},
          {"properties", PropertiesOf(law.plugin->default_gains, /*nullable=*/true, table)}};
}

// `laws`: the loaded laws whose sections the schema spells out (`schema gain-set --controllers`).
Schema GainSetSchema(const std::vector<ControlLaw>& laws = {}) {
  Schema s;
  s["$schema"] = kDraft;
  s["$id"] = "https://cranebench.invalid/scenarios/gain-set.schema.json";
  s["title"] = "cranebench gain set";
  s["description"] =
      "A gain set (docs/design.md#controllers), as read by LoadGainSet in "
      "scenarios/reader/scenario.cpp; generated by `cranebench schema gain-set` from the gain "
      "table of controllers/controller.hpp (do not edit: scripts/update_generated.sh). Equation "
      "numbers refer to the paper. Every key is optional: an absent key takes the default given "
      "here, which is the paper's (37)/(39); a null member deletes the member (RFC 7386: an "
      "inherited value, or nothing), so every key but extends also allows null. The nominal model "
      "and T_s come from the scenario. Per-axis pairs are (x, y). Cross-field rules the schema "
      "cannot express (condition (14) lambda3_i/lambda2_i > 0, k_star_initial_N >= k_star_min_N) "
      "are checked by the loader; `cranebench validate FILE` is the authority. The section of a "
      "control law loaded from a library (include/cranebench/law.h), a key named after the law, "
      "is in the schema printed by `cranebench schema gain-set --controllers LAW` only.";
  s["type"] = "object";
  // Strict: a loaded law's section is a property only in the schema that names the law
  // (`schema gain-set --controllers LAW`); the committed schema knows the built-in laws alone.
  s["additionalProperties"] = false;
  Schema properties = {{"extends", ExtendsProperty("gain set", "paper")},
                       {"description", DescriptionProperty()}};
  properties.update(PropertiesOf(ControllerGains{}, /*nullable=*/true));
  for (ControlLaw law : laws) {
    if (LawOf(law).plugin != nullptr)
      properties[std::string(LawOf(law).name)] = LawSectionSchema(LawOf(law));
  }
  s["properties"] = properties;
  return s;
}

// The scenario schema: the structure of cli/scenario_schema_structure.cpp with the properties of
// every section that has a field table filled from that table, and $defs/gainSet the gain-set
// schema without $schema and $id (so the scenario schema is usable from its file alone).
Schema ScenarioSchema() {
  Schema s = Schema::parse(ScenarioSchemaStructure());
  Schema& properties = s["properties"];
  const Scenario scenario;
  properties["simulation"]["properties"] =
      PropertiesOf(scenario, /*nullable=*/true, SimulationSectionFields{});
  properties["reference"]["properties"] = PropertiesOf(ReferenceSettings{}, true);
  properties["initial"]["properties"] =
      PropertiesOf(scenario.initial_state, true, InitialStateFields{});
  properties["sensors"]["properties"] = PropertiesOf(SensorSettings{}, true);
  properties["actuator"]["properties"] = PropertiesOf(ActuatorSettings{}, true);
  // The controller names and the default list from the law table.
  Schema names = Schema::array();
  for (const LawSpec& law : ControlLaws()) names.push_back(law.name);
  Schema defaults = Schema::array();
  for (ControlLaw law : DefaultControllers()) defaults.push_back(ControlLawName(law));
  properties["controllers"]["items"] = LawNameSchema(names);
  properties["controllers"]["default"] = defaults;
  Schema& defs = s["$defs"];
  defs["crane"]["properties"] = PropertiesOf(CraneParameters{}, true);
  defs["waveSpectrum"]["properties"] = PropertiesOf(WaveSpectrumSettings{}, true);
  for (const char* response : {"angleResponse", "heaveResponse"}) {
    // The table's keys, then the gain, whose key and unit depend on the channel.
    Schema keys = PropertiesOf(SecondOrderResponse{}, true);
    keys.update(defs[response]["properties"]);
    defs[response]["properties"] = keys;
  }
  Schema gain_set = GainSetSchema();
  gain_set.erase("$schema");
  gain_set.erase("$id");
  defs["gainSet"] = gain_set;
  return s;
}

// The scenario schema's integrator section: what a tune or sweep file's "integrator" object is
// ($defs/integrator, the copy that keeps their schemas usable from their files alone).
Schema IntegratorSection() {
  return ScenarioSchema()["properties"]["simulation"]["properties"]["integrator"];
}

// Each property the table describes, written over its placeholder in `properties` (or added).
template <class S, class Table = VisitFieldsOf>
void FillProperties(Schema* properties, const S& defaults, bool nullable, Table table = {}) {
  const Schema filled = PropertiesOf(defaults, nullable, table);
  for (const auto& [key, value] : filled.items()) (*properties)[key] = value;
}

// Calls visit(spec, is_pair) for each gain a tune may search, in the gain table's order: the
// tunable numbers and per-axis pairs.
template <class Visit>
void ForEachTunableGain(Visit&& visit) {
  const ControllerGains defaults;
  VisitFields(defaults, [&](const FieldSpec& spec, const auto& member) {
    using T = std::remove_cvref_t<decltype(member)>;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, Vec2>) {
      if (spec.tunable) visit(spec, std::is_same_v<T, Vec2>);
    }
  });
}

// The member of a tune file's "keys" for one gain: TuneKeySchemaStructure with the gain's doc
// and unit, its range on min and max, and for a pair the form [x, y] of min, max and start.
Schema TuneKeyProperty(const FieldSpec& spec, bool pair) {
  Schema p = Schema::parse(TuneKeySchemaStructure());
  std::string doc(spec.doc);
  if (!spec.unit.empty()) doc += " [" + std::string(spec.unit) + "]";
  p["description"] = doc + ". Searched within [min, max].";
  Schema& properties = p["properties"];
  for (const char* key : {"min", "max", "start"}) {
    const Schema number =
        std::string_view(key) == "start" ? Schema{{"type", "number"}} : NumberSchema<double>(spec);
    Schema& property = properties[key];
    Schema out = {{"description", property["description"]}};
    if (pair) {
      out["description"] = property["description"].get<std::string>() +
                           " A number (the same bound for every axis searched) or [x, y] (axes "
                           "\"both\" only).";
      out["oneOf"] = Schema::array(
          {number, {{"type", "array"}, {"items", number}, {"minItems", 2}, {"maxItems", 2}}});
    } else {
      out.update(number);
    }
    out["examples"] = property["examples"];
    property = out;
  }
  if (!pair) properties.erase("axes");
  return p;
}

// The "set" and "integrator" of a file of batch work (ReadSetOverrides, ReadIntegratorRule in
// scenarios/reader/sweep_file.hpp): `each`, what the file runs; `integrator`, what its absence and
// "scenario" mean.
void FillBatchProperties(Schema* properties, const std::string& each,
                         const std::string& integrator) {
  (*properties)["set"] = {
      {"description", "--set overrides (/json/pointer=value) applied to " + each + "."},
      {"type", Schema::array({"array", "null"})},
      {"items", {{"type", "string"}, {"pattern", "^/[^=]*="}}},
      {"examples", Schema::array({Schema::array({"/simulation/duration_s=20"})})}};
  (*properties)["integrator"] = {{"description", integrator},
                                 {"anyOf", Schema::array({{{"const", "scenario"}},
                                                          {{"type", "null"}},
                                                          {{"$ref", "#/$defs/integrator"}}})},
                                 {"examples", Schema::array({"scenario"})}};
}

// The tune-file schema: the structure of cli/tune_schema_structure.cpp with the law names, the
// keys of each tunable gain and the keys each law may search, the sections with a field table
// filled from it, and $defs/integrator.
Schema TuneSchema() {
  Schema s = Schema::parse(TuneSchemaStructure());
  Schema& properties = s["properties"];
  Schema laws = Schema::array();
  for (std::string_view name : TunableLawNames()) laws.push_back(name);
  const Schema law_description = properties["law"].value("description", Schema());
  properties["law"] = LawNameSchema(laws);
  // A built-in law that `tune` refuses is not a library's name either.
  Schema untunable = Schema::array();
  for (const LawSpec& law : ControlLaws()) {
    if (!law.untunable_reason.empty()) untunable.push_back(law.name);
  }
  properties["law"]["not"] = {{"enum", untunable}};
  if (!law_description.is_null()) properties["law"]["description"] = law_description;
  FillBatchProperties(&properties, "every training scenario",
                      "The integrator of every training run: absent, the fast path (erk, as "
                      "sweeps); \"scenario\", each scenario's own; an object, that integrator "
                      "section (scenario.schema.json /simulation/integrator).");
  Schema& keys = properties["keys"]["properties"];
  Schema built_in_keys = Schema::array();
  ForEachTunableGain([&](const FieldSpec& spec, bool pair) {
    keys[std::string(spec.key)] = TuneKeyProperty(spec, pair);
    built_in_keys.push_back(spec.key);
  });
  // A law library's gain fields are its own (`cranebench list`, `schema gain-set --controllers`):
  // any key is shaped as a bound of a per-axis field, and the allOf below restricts the names.
  properties["keys"]["additionalProperties"] = TuneKeyProperty(
      Field("",
            "A gain field of a law library (its unit, range and shape are the library's, checked "
            "by the loader)"),
      true);
  properties["objective"]["properties"] = PropertiesOf(TuneObjective{}, true);
  properties["search"]["properties"] = PropertiesOf(TuneSearchSection{}, true);
  properties["budget"]["properties"] = PropertiesOf(TuneBudgetSection{}, true);
  // The keys of each law: a key of another law is refused.
  for (std::string_view name : TunableLawNames()) {
    const LawSpec* law = FindLaw(name);
    Schema names = Schema::array();
    ForEachTunableGain([&](const FieldSpec& spec, bool) {
      if (UsesField(spec, law->law)) names.push_back(spec.key);
    });
    s["allOf"].push_back(
        {{"if", {{"properties", {{"law", {{"const", name}}}}}, {"required", {"law"}}}},
         {"then", {{"properties", {{"keys", {{"propertyNames", {{"enum", names}}}}}}}}}});
  }
  // No law given (a file that inherits it): the built-in laws' keys, as before law libraries.
  s["allOf"].push_back(
      {{"if", {{"not", {{"required", {"law"}}}}}},
       {"then", {{"properties", {{"keys", {{"propertyNames", {{"enum", built_in_keys}}}}}}}}}});
  // A law library (no built-in law's name): keys shaped as its fields' keys.
  Schema built_in_laws = Schema::array();
  for (const LawSpec& law : ControlLaws()) {
    if (law.plugin == nullptr) built_in_laws.push_back(law.name);
  }
  s["allOf"].push_back(
      {{"if",
        {{"required", {"law"}}, {"properties", {{"law", {{"not", {{"enum", built_in_laws}}}}}}}}},
       {"then",
        {{"properties", {{"keys", {{"propertyNames", {{"pattern", "^[A-Za-z0-9_]{1,64}$"}}}}}}}}}});
  s["$defs"]["integrator"] = IntegratorSection();
  return s;
}

// The sweep-file schema: the structure of cli/sweep_schema_structure.cpp with the keys that have
// a field table, the controller names and $defs/integrator.
Schema SweepSchema() {
  Schema s = Schema::parse(SweepSchemaStructure());
  Schema& properties = s["properties"];
  FillProperties(&properties, SweepFileSettings{}, /*nullable=*/true);
  FillBatchProperties(&properties, "every point, as for `cranebench run --set`",
                      "The plant integrator of every point: absent, the fast path (erk, "
                      "scenarios/sweeps/README.md); \"scenario\", each base's own; an object, "
                      "that integrator section (scenario.schema.json /simulation/integrator), "
                      "which replaces each base's whole section.");
  // An axis is an element of an array: a null there is not an absent member.
  FillProperties(&properties["axes"]["items"]["properties"], SweepAxis{}, /*nullable=*/false);
  Schema names = Schema::array();
  for (const LawSpec& law : ControlLaws()) names.push_back(law.name);
  properties["controllers"]["items"] = LawNameSchema(names);
  s["$defs"]["integrator"] = IntegratorSection();
  return s;
}

// ---- The key tables of scenarios/README.md

// A cell of a Markdown table: '|' escaped.
std::string Cell(std::string text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string TypeCell(const Schema& p) {
  const Schema& type = p.contains("type") ? p["type"] : Schema();
  const std::string name = type.is_array()    ? type[0].get<std::string>()
                           : type.is_string() ? type.get<std::string>()
                                              : "string";
  if (name == "array" && p.contains("maxItems")) {
    return std::to_string(p["maxItems"].get<int>()) + " " + p["items"]["type"].get<std::string>() +
           "s";
  }
  return name;
}

// The range rules of a key as the reader's messages say them: "> 0", "each in [0, 10000]".
template <class T>
std::string AllowedCell(const FieldSpec& spec) {
  std::string out;
  for (const FieldRule* rule : {&spec.rule, &spec.also}) {
    std::string relation = fields_internal::Relation(*rule, std::is_integral_v<T>);
    if (relation.empty()) continue;
    if (!rule->note.empty()) relation += " " + std::string(rule->note);
    out += (out.empty() ? "" : "; ") + relation;
  }
  if constexpr (FieldVector<T>) {
    if (!out.empty()) out = "each " + out;
  }
  return out;
}

// A default as the table writes it: [220, 150], 0.1, true.
std::string DefaultCell(const Schema& value) {
  if (!value.is_array()) return value.dump();
  std::string out;
  for (const Schema& v : value) out += (out.empty() ? "" : ", ") + v.dump();
  return "[" + out + "]";
}

// The table of one field table: key, unit, type, default, allowed, description.
template <class S>
std::string KeyTable(const S& defaults, const std::string& marker) {
  std::ostringstream out;
  out << "<!-- schema: " << marker << " -->\n"
      << "| key | unit | type | default | allowed | description |\n"
      << "|---|---|---|---|---|---|\n";
  VisitFields(defaults, [&](const FieldSpec& spec, const auto& member) {
    const Schema p = PropertyOf(spec, member, false);
    const std::string default_cell =
        p.contains("default") ? DefaultCell(p["default"]) : "absent = " + std::string(spec.absent);
    const std::string doc =
        std::string(spec.doc) + (spec.laws != 0 ? " (used by " + LawsOf(spec) + ")" : "");
    out << "| `" << spec.key << "` | " << Cell(std::string(spec.unit)) << " | " << TypeCell(p)
        << " | " << Cell(default_cell) << " | "
        << Cell(AllowedCell<std::remove_cvref_t<decltype(member)>>(spec)) << " | " << Cell(doc)
        << " |\n";
  });
  return out.str();
}

std::string GainSetKeyTable() {
  std::string table = KeyTable(ControllerGains{}, "gain-set /");
  // The structural keys, before the gains (as in the schema).
  const std::string header_end = "|---|---|---|---|---|---|\n";
  table.insert(table.find(header_end) + header_end.size(),
               "| `extends` | | string or list of strings | — | non-empty names; a bare name is a "
               "shipped gain set | parent gain sets |\n"
               "| `description` | | string | `\"\"` | | shown by `cranebench list` |\n");
  return table;
}

// The names of an enum's choices, as a sentence: `a`, `b` or `c`.
std::string ChoicesCell(const FieldSpec& spec) {
  std::string out;
  for (std::size_t i = 0; i < spec.choices.size(); ++i) {
    if (i > 0) out += i + 1 == spec.choices.size() ? " or " : ", ";
    out += "`" + std::string(spec.choices[i].name) + "`";
  }
  return out;
}

// The key table of one scenario section (scenarios/README.md): a row per key of its field table,
// in the table's order. Columns: key, unit, type (unless `with_type` is false), default, allowed
// (the range or the names, then the doc line).
template <class S, class Table = VisitFieldsOf>
std::string SectionKeyTable(const std::string& marker, const S& defaults, bool with_type,
                            Table table = {}) {
  std::ostringstream out;
  out << "<!-- schema: " << marker << " -->\n"
      << (with_type ? "| key | unit | type | default | allowed |\n|---|---|---|---|---|\n"
                    : "| key | unit | default | allowed |\n|---|---|---|---|\n");
  table(defaults, [&](const FieldSpec& spec, const auto& member) {
    using T = std::remove_cvref_t<decltype(member)>;
    const Schema p = PropertyOf(spec, member, false);
    std::string type = TypeCell(p);
    std::string default_cell;
    std::string allowed;
    if constexpr (std::is_enum_v<T>) {
      allowed = ChoicesCell(spec);
    } else {
      allowed = AllowedCell<T>(spec);
      if (spec.validated.kind != FieldRule::Kind::kNone) {
        const std::string v = fields_internal::Relation(spec.validated, std::is_integral_v<T>);
        if (allowed.find(v) == std::string::npos) allowed += (allowed.empty() ? "" : "; ") + v;
      }
    }
    if constexpr (FieldStruct<T>) {
      default_cell = "see below";
    } else if constexpr (FieldVector<T>) {
      if (!spec.components.empty()) {
        std::string names;
        for (int i = 0; i < member.size(); ++i) {
          names += (i == 0 ? "" : ", ") + ComponentName(spec, i);
        }
        type = "object `{" + names + "}`";
        bool zeros = true;
        for (int i = 0; i < member.size(); ++i) zeros = zeros && member[i] == 0;
        default_cell = zeros ? "zeros" : DefaultCell(DefaultOf(member));
      }
    }
    if (!default_cell.empty()) {
    } else if (spec.required) {
      default_cell = "— (required)";
    } else if (p.contains("default")) {
      default_cell = "`" + DefaultCell(p["default"]) + "`";
    } else {
      default_cell = "absent = " + std::string(spec.absent);
    }
    allowed += (allowed.empty() || spec.doc.empty() ? "" : "; ") + std::string(spec.doc);
    out << "| `" << spec.key << "` | " << Cell(std::string(spec.unit)) << " | ";
    if (with_type) out << Cell(type) << " | ";
    out << Cell(default_cell) << " | " << Cell(allowed) << " |\n";
  });
  return out.str();
}

// The key tables of the scenario sections that have a field table, in the README's order, each
// a block of its own (scripts/update_generated.sh splices each between its GENERATED markers,
// found by its `<!-- schema: ... -->` line). The responses (their gain keys are not in the table)
// and the sections without a table stay hand-written.
std::string ScenarioKeyTables() {
  const Scenario scenario;
  std::string out;
  out += SectionKeyTable("scenario /simulation", scenario, true, SimulationSectionFields{});
  out += "\n" + SectionKeyTable("scenario /simulation/integrator", IntegratorSettings{}, true);
  out += "\n" + SectionKeyTable("scenario /plant /nominal", CraneParameters{}, true);
  out += "\n" + SectionKeyTable("scenario /ship/spectrum", WaveSpectrumSettings{}, true);
  out += "\n" + SectionKeyTable("scenario /reference", ReferenceSettings{}, true);
  out += "\n" +
         SectionKeyTable("scenario /initial", scenario.initial_state, false, InitialStateFields{});
  out += "\n" + SectionKeyTable("scenario /sensors", SensorSettings{}, true);
  out += "\n" + SectionKeyTable("scenario /actuator", ActuatorSettings{}, true);
  return out;
}

// The type of a schema property in words: "number", "string or list of strings", "3 numbers".
std::string TypeWords(const Schema& p) {
  if (p.contains("enum")) return "string";
  if (p.contains("const")) return p["const"].dump();
  if (p.contains("$ref")) return "object";
  if (p.contains("prefixItems")) return std::to_string(p["prefixItems"].size()) + " numbers";
  for (const char* alternatives : {"oneOf", "anyOf"}) {
    if (!p.contains(alternatives)) continue;
    std::string out;
    for (const Schema& alternative : p[alternatives]) {
      const std::string words = TypeWords(alternative);
      if (words != "null") out += (out.empty() ? "" : " or ") + words;
    }
    return out;
  }
  if (!p.contains("type")) return "any value";
  std::string name =
      p["type"].is_array() ? p["type"][0].get<std::string>() : p["type"].get<std::string>();
  if (name == "array" && p.contains("items")) {
    if (p.contains("maxItems")) return TypeCell(p);
    const std::string items = TypeWords(p["items"]);
    return "list of " + (items == "any value" ? std::string("values") : items + "s");
  }
  return name;
}

// The key table of an object of a generated schema whose keys have no field table of their own
// (a structural section, or one that mixes both): key, type, default, description, in the schema's
// order; `required`: the keys a file without parents must give.
std::string SchemaKeyTable(const std::string& marker, const Schema& object,
                           const Schema& required = Schema::array()) {
  std::ostringstream out;
  out << "<!-- schema: " << marker << " -->\n"
      << "| key | type | default | description |\n|---|---|---|---|\n";
  for (const auto& [key, p] : object["properties"].items()) {
    const bool is_required =
        std::find(required.begin(), required.end(), Schema(key)) != required.end() ||
        (object.contains("required") &&
         std::find(object["required"].begin(), object["required"].end(), Schema(key)) !=
             object["required"].end());
    const std::string default_cell = is_required             ? "— (required)"
                                     : p.contains("default") ? "`" + DefaultCell(p["default"]) + "`"
                                                             : "—";
    out << "| `" << key << "` | " << Cell(TypeWords(p)) << " | " << Cell(default_cell) << " | "
        << Cell(p.value("description", "")) << " |\n";
  }
  return out.str();
}

// The keys a tune may search (the gain table's tunable gains): unit, whether a pair, the laws.
std::string TuneKeysTable() {
  std::ostringstream out;
  out << "<!-- schema: tune /keys -->\n"
      << "| key | unit | pair | laws | description |\n|---|---|---|---|---|\n";
  ForEachTunableGain([&](const FieldSpec& spec, bool pair) {
    out << "| `" << spec.key << "` | " << Cell(std::string(spec.unit)) << " | "
        << (pair ? "yes" : "no") << " | " << LawsOf(spec) << " | " << Cell(std::string(spec.doc))
        << " |\n";
  });
  return out.str();
}

// The key tables of scenarios/README.md "Tune files", each a block of its own.
std::string TuneKeyTables() {
  const Schema s = TuneSchema();
  const Schema& keys = s["properties"]["keys"]["properties"];
  std::string places;
  const Schema* pair = nullptr;  // a pair's member has every key (axes too)
  for (const auto& [key, member] : keys.items()) {
    places += " /keys/" + key;
    if (pair == nullptr && member["properties"].contains("axes")) pair = &member;
  }
  std::string out = SchemaKeyTable("tune /", s, s["else"]["required"]);
  out += "\n" + TuneKeysTable();
  // min and max: required of a file without parents (the top level's "else").
  out += "\n" + SchemaKeyTable(
                    "tune" + places, *pair,
                    s["else"]["properties"]["keys"]["additionalProperties"]["then"]["required"]);
  out += "\n" + SectionKeyTable("tune /objective", TuneObjective{}, true);
  out += "\n" + SectionKeyTable("tune /search", TuneSearchSection{}, true);
  out += "\n" + SectionKeyTable("tune /search/global", TuneGlobalSection{}, true);
  out += "\n" + SectionKeyTable("tune /search/local", TuneLocalSection{}, true);
  out += "\n" + SectionKeyTable("tune /budget", TuneBudgetSection{}, true);
  return out;
}

// The key tables of scenarios/sweeps/README.md "Sweep file": the top level, an axis, a random
// draw.
std::string SweepKeyTables() {
  const Schema s = SweepSchema();
  const Schema& axis = s["properties"]["axes"]["items"];
  std::string out = SchemaKeyTable("sweep /", s, s["else"]["required"]);
  out += "\n" + SchemaKeyTable("sweep /axes/*", axis);
  out += "\n" + SchemaKeyTable("sweep /axes/*/random", axis["properties"]["random"]);
  return out;
}

struct SchemaOptions {
  std::string kind;
  bool markdown = false;
  std::string controllers;  // law libraries whose gain-set sections to spell out
};

// The gain-set schema of the built-in laws (the committed file).
Schema BuiltInGainSetSchema() {
  return GainSetSchema();
}

// The schema and the key tables of each kind, in the order `schema --help` lists them.
struct SchemaKind {
  const char* name;
  Schema (*schema)();
  std::string (*key_tables)();
};
constexpr SchemaKind kSchemaKinds[] = {{"gain-set", BuiltInGainSetSchema, GainSetKeyTable},
                                       {"scenario", ScenarioSchema, ScenarioKeyTables},
                                       {"tune", TuneSchema, TuneKeyTables},
                                       {"sweep", SweepSchema, SweepKeyTables}};

int RunSchema(const SchemaOptions& o) {
  if (!o.controllers.empty()) {
    if (o.kind != "gain-set" || o.markdown) {
      throw InputError("--controllers", "",
                       "applies to `schema gain-set` (without --markdown) only");
    }
    std::cout << GainSetSchema(ParseControllers(o.controllers)).dump(2, ' ', false) << "\n";
    return kExitOk;
  }
  for (const SchemaKind& kind : kSchemaKinds) {
    if (o.kind != kind.name) continue;
    if (o.markdown) {
      std::cout << kind.key_tables();
    } else {
      std::cout << kind.schema().dump(2, ' ', false) << "\n";
    }
  }
  return kExitOk;
}

}  // namespace

Command AddSchemaCommand(CLI::App& app) {
  auto o = std::make_shared<SchemaOptions>();
  CLI::App* schema = app.add_subcommand(
      "schema", "Print the JSON Schema of an input file kind, generated from the field tables");
  std::vector<std::string> kinds;
  for (const SchemaKind& kind : kSchemaKinds) kinds.emplace_back(kind.name);
  schema->add_option("kind", o->kind, "File kind: gain-set, scenario, tune or sweep")
      ->required()
      ->check(CLI::IsMember(kinds));
  schema->add_flag("--markdown", o->markdown,
                   "Print the kind's key tables (Markdown, as in scenarios/README.md and "
                   "scenarios/sweeps/README.md) instead (scenario: the tables of the sections "
                   "that have a field table; tune, sweep: every table; blank-line separated)");
  schema->add_option("--controllers", o->controllers,
                     "gain-set: comma-separated law libraries (paths or installed names) whose "
                     "gain-set sections the schema spells out");
  schema->footer(
      "Examples:\n"
      "  cranebench schema gain-set > scenarios/gain-set.schema.json\n"
      "  cranebench schema gain-set --markdown\n"
      "  cranebench schema scenario > scenarios/scenario.schema.json\n"
      "  cranebench schema scenario --markdown\n"
      "  cranebench schema tune > scenarios/tune.schema.json\n"
      "  cranebench schema sweep > scenarios/sweep.schema.json\n"
      "scripts/update_generated.sh writes every generated file from this command.");
  return {schema, [o](const CommandContext&) { return RunSchema(*o); }};
}

}  // namespace cranebench
