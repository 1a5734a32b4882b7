// `cranebench schema` through the real binary: the gain-set schema and key table are the gain
// table's keys, defaults and ranges, the scenario schema's sections those of the scenario tables
// (the committed files are held equal to this output by the CTest schema_generated_files_current,
// and to the loader's verdicts by schema_agrees_with_loader).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "controllers/controller.hpp"
#include "sim/sensors.hpp"
#include "support/binary.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

using nlohmann::json;
using test_support::CliResult;
using test_support::RunCranebench;

class SchemaCli : public test_support::ScratchTest {};

TEST_F(SchemaCli, GainSetSchemaHoldsEveryGainKeyWithItsDefaultAndType) {
  const CliResult r = RunCranebench("schema gain-set", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json schema = json::parse(r.out);
  EXPECT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(schema["additionalProperties"], false);
  const json& properties = schema["properties"];
  std::size_t keys = 0;
  const ControllerGains defaults;
  VisitFields(defaults, [&](const FieldSpec& spec, const auto& member) {
    using T = std::remove_cvref_t<decltype(member)>;
    const std::string key(spec.key);
    ++keys;
    ASSERT_TRUE(properties.contains(key)) << key;
    const json& p = properties[key];
    // Every key may be null (a merge patch deletes it); a number names its unit, a switch has none.
    EXPECT_EQ(p["type"][1], "null") << key;
    EXPECT_EQ(spec.unit.empty(), (std::is_same_v<T, bool>)) << key;
    if constexpr (!std::is_same_v<T, bool>) {
      EXPECT_NE(p["description"].get<std::string>().find("[" + std::string(spec.unit) + "]"),
                std::string::npos)
          << key;
    }
    if constexpr (FieldVector<T>) {
      EXPECT_EQ(p["type"][0], "array") << key;
      EXPECT_EQ(p["minItems"], member.size()) << key;
      EXPECT_EQ(p["default"], json::array({member[0], member[1]})) << key;
    } else if constexpr (std::is_same_v<T, bool>) {
      EXPECT_EQ(p["type"][0], "boolean") << key;
      EXPECT_EQ(p["default"], member) << key;
    } else if constexpr (std::is_integral_v<T>) {
      EXPECT_EQ(p["type"][0], "integer") << key;
      EXPECT_EQ(p["default"], member) << key;
    } else {
      EXPECT_EQ(p["type"][0], "number") << key;
      // ±∞ has no JSON: the key then has an example instead of a default.
      if (std::isfinite(member)) {
        EXPECT_EQ(p["default"], member) << key;
      } else {
        EXPECT_FALSE(p.contains("default")) << key;
        EXPECT_TRUE(p.contains("examples")) << key;
      }
    }
  });
  EXPECT_EQ(properties.size(), keys + 2);  // + extends, description
  // The ranges: > 0 is exclusive, [0, 10000] inclusive and integral.
  EXPECT_EQ(properties["alpha"]["exclusiveMinimum"], 0);
  EXPECT_EQ(properties["lambda1"]["items"]["exclusiveMinimum"], 0);
  EXPECT_EQ(properties["kappa"]["items"]["minimum"], 0);
  EXPECT_EQ(properties["delay_samples"]["minimum"], 0);
  EXPECT_EQ(properties["delay_samples"]["maximum"], 10000);
  EXPECT_FALSE(properties["lambda2"]["items"].contains("minimum"));
}

TEST_F(SchemaCli, GainSetKeyTableHasARowPerKey) {
  const CliResult r = RunCranebench("schema gain-set --markdown", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("<!-- schema: gain-set / -->\n| key | unit | type | default |", 0), 0u)
      << r.out;
  const ControllerGains defaults;
  VisitFields(defaults, [&](const FieldSpec& spec, const auto&) {
    EXPECT_NE(r.out.find("\n| `" + std::string(spec.key) + "` | "), std::string::npos) << spec.key;
  });
  EXPECT_NE(r.out.find("| `delay_samples` | samples | integer | 0 | in [0, 10000] |"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("| `lambda1` | 1/s | 2 numbers | [220, 150] | each > 0 |"),
            std::string::npos)
      << r.out;
}

TEST_F(SchemaCli, ScenarioSchemaSectionsAreTheTablesAndItsGainSetTheGainSetSchema) {
  const CliResult r = RunCranebench("schema scenario", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json schema = json::parse(r.out);
  EXPECT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
  const json& sensors = schema["properties"]["sensors"]["properties"];
  std::size_t keys = 0;
  const SensorSettings sensor_defaults;
  VisitFields(sensor_defaults, [&](const FieldSpec& spec, const auto&) {
    ++keys;
    EXPECT_TRUE(sensors.contains(std::string(spec.key))) << spec.key;
  });
  EXPECT_EQ(sensors.size(), keys);
  // An object of named parts, a range Validate() checks, an integer's bounds from its type.
  EXPECT_EQ(sensors["quantization"]["properties"]["theta_rad"]["minimum"], 0);
  EXPECT_EQ(sensors["quantization"]["additionalProperties"], false);
  EXPECT_EQ(sensors["velocity_filter_hz"]["exclusiveMinimum"], 0);
  EXPECT_EQ(sensors["seed"]["minimum"], 0);
  EXPECT_EQ(sensors["seed"]["maximum"], std::numeric_limits<long long>::max());
  // A nested table, an enum, a required key (no null, no default).
  const json& integrator = schema["properties"]["simulation"]["properties"]["integrator"];
  EXPECT_EQ(integrator["properties"]["method"]["default"], "adams");
  EXPECT_EQ(integrator["properties"]["method"]["enum"].back(), nullptr);
  const json& period = schema["$defs"]["angleResponse"]["properties"]["natural_period_s"];
  EXPECT_EQ(period["type"], "number");
  EXPECT_FALSE(period.contains("default"));
  // $defs/gainSet is the gain-set schema without $schema and $id.
  const CliResult g = RunCranebench("schema gain-set", dir_);
  ASSERT_EQ(g.exit_code, 0) << g.err;
  json gain_set = json::parse(g.out);
  gain_set.erase("$schema");
  gain_set.erase("$id");
  EXPECT_EQ(schema["$defs"]["gainSet"], gain_set);
}

TEST_F(SchemaCli, ScenarioKeyTablesListEveryKeyOfASectionInTableOrder) {
  const CliResult r = RunCranebench("schema scenario --markdown", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string header =
      "<!-- schema: scenario /sensors -->\n| key | unit | type | default | allowed |\n";
  const std::size_t table = r.out.find(header);
  ASSERT_NE(table, std::string::npos) << r.out;
  const std::size_t table_end = r.out.find("\n\n", table);
  const std::string sensors = r.out.substr(table, table_end - table);
  std::size_t at = 0;
  std::size_t rows = 0;
  const SensorSettings defaults;
  VisitFields(defaults, [&](const FieldSpec& spec, const auto&) {
    const std::size_t row = sensors.find("\n| `" + std::string(spec.key) + "` | ", at);
    EXPECT_NE(row, std::string::npos) << spec.key << " (in table order)\n" << sensors;
    if (row != std::string::npos) at = row + 1;
    ++rows;
  });
  // The header, the rule and a row per key, nothing else.
  EXPECT_EQ(static_cast<std::size_t>(std::count(sensors.begin(), sensors.end(), '\n')), rows + 2)
      << sensors;
  // The unit, the type, the default, the range and the doc line of the table.
  EXPECT_NE(sensors.find("| `velocity_filter_hz` | Hz | number | `20` | > 0; "), std::string::npos)
      << sensors;
  EXPECT_NE(sensors.find("| `quantization` | m, m, rad, rad | object `{x_m, y_m, delta_rad, "
                         "theta_rad}` | zeros | each >= 0; encoder resolution"),
            std::string::npos)
      << sensors;
  // The other sections with a field table, each with its schema line.
  for (const char* marker :
       {"/simulation -->", "/simulation/integrator -->", "/plant /nominal -->",
        "/ship/spectrum -->", "/reference -->", "/initial -->", "/actuator -->"}) {
    EXPECT_NE(r.out.find(std::string("<!-- schema: scenario ") + marker), std::string::npos)
        << marker;
  }
}

TEST_F(SchemaCli, AnUnknownKindIsExit2) {
  const CliResult r = RunCranebench("schema gains", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("gains not in {gain-set,scenario,tune,sweep}"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cranebench
