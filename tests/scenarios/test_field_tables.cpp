// The field tables of every input struct (core/fields.hpp) and their one reader
// (scenarios/reader/field_reader.hpp): keys unique and documented, the defaults those of a
// default-constructed struct, the ranges refused alike from a file and from code, the limits shared
// between the reader and the closed loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "core/fields.hpp"
#include "json/json_reader.hpp"
#include "plant/ship_spectrum.hpp"
#include "scenarios/reader/document_kind.hpp"
#include "scenarios/reader/field_reader.hpp"
#include "scenarios/reader/scenario.hpp"

namespace cranebench {
namespace {

// The keys of a table, nested tables as "key/field".
template <class S, class Table>
std::vector<std::string> KeysOf(const S& s, Table table, const std::string& prefix = "") {
  std::vector<std::string> keys;
  table(s, [&](const FieldSpec& spec, const auto& member) {
    using T = std::remove_cvref_t<decltype(member)>;
    const std::string key = prefix + std::string(spec.key);
    EXPECT_FALSE(spec.doc.empty()) << key;
    if constexpr (FieldStruct<T>) {
      for (const std::string& k : KeysOf(member, VisitFieldsOf{}, key + "/")) keys.push_back(k);
    } else {
      keys.push_back(key);
    }
  });
  std::set<std::string> unique(keys.begin(), keys.end());
  EXPECT_EQ(unique.size(), keys.size()) << prefix;
  return keys;
}

TEST(FieldTables, EveryTableHasUniqueDocumentedKeys) {
  EXPECT_EQ(KeysOf(CraneParameters{}, VisitFieldsOf{}).size(), 9u);
  EXPECT_EQ(KeysOf(ReferenceSettings{}, VisitFieldsOf{}).size(), 8u);
  EXPECT_EQ(KeysOf(SensorSettings{}, VisitFieldsOf{}).size(), 5u);
  EXPECT_EQ(KeysOf(ActuatorSettings{}, VisitFieldsOf{}).size(), 1u);
  EXPECT_EQ(KeysOf(WaveSpectrumSettings{}, VisitFieldsOf{}).size(), 8u);
  EXPECT_EQ(KeysOf(SecondOrderResponse{}, VisitFieldsOf{}).size(), 2u);
  const std::vector<std::string> simulation = KeysOf(SimulationSettings{}, VisitFieldsOf{});
  EXPECT_EQ(simulation.size(), 3u + 10u);
  EXPECT_EQ(simulation.back(), "integrator/initial_step_s");
  const Scenario defaults;
  EXPECT_EQ(KeysOf(defaults.initial_state, InitialStateFields{}).size(), 8u);
  const std::vector<std::string> section = KeysOf(defaults, SimulationSectionFields{});
  EXPECT_EQ(section.size(), simulation.size() + 1);
  EXPECT_EQ(section.back(), "sample_period_s");
}

TEST(FieldTables, TheGainSetHintIsTheGainTable) {
  std::vector<std::string> table = KeysOf(ControllerGains{}, VisitFieldsOf{});
  std::sort(table.begin(), table.end());
  const std::vector<std::string_view>& hint = KindKeys(DocumentKind::kGainSet);
  EXPECT_EQ(std::vector<std::string>(hint.begin(), hint.end()), table);
}

TEST(FieldTables, EnumNamesAreTheNameFunctions) {
  for (const FieldChoice& c : kIntegrationMethodNames) {
    EXPECT_EQ(IntegrationMethodName(static_cast<IntegrationMethod>(c.value)), c.name);
  }
  for (const FieldChoice& c : kErkTableauNames) {
    EXPECT_EQ(ErkTableauName(static_cast<ErkTableau>(c.value)), c.name);
  }
}

std::string ReadError(const nlohmann::json& j, auto read) {
  try {
    JsonReader r(j, "f.json");
    read(r);
    r.Finish();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(FieldReader, ReadsEveryKindOfMemberAndKeepsAbsentOnes) {
  const nlohmann::json j = {{"method", "rk4"},
                            {"rk4_substeps", 3},
                            {"max_step_s", 0.5},
                            {"reinit_on_input_change", true}};
  IntegratorSettings s;
  s.absolute_tolerance = 7e-9;  // absent: kept
  EXPECT_EQ(ReadError(j, [&](JsonReader& r) { ReadFields(r, s); }), "");
  EXPECT_EQ(s.method, IntegrationMethod::kRk4);
  EXPECT_EQ(s.rk4_substeps, 3);
  EXPECT_EQ(s.max_step_s, 0.5);
  EXPECT_TRUE(s.reinit_on_input_change);
  EXPECT_EQ(s.absolute_tolerance, 7e-9);
  EXPECT_EQ(s.tableau, IntegratorSettings{}.tableau);

  SensorSettings sensors;
  const nlohmann::json k = {{"quantization", {{"theta_rad", 0.25}}}, {"seed", 9}};
  EXPECT_EQ(ReadError(k, [&](JsonReader& r) { ReadFields(r, sensors); }), "");
  EXPECT_EQ(sensors.quantization, Vec4(0, 0, 0, 0.25));
  EXPECT_EQ(sensors.seed, 9u);
}

TEST(FieldReader, MessagesNameThePointerOfTheMember) {
  auto gains = [](const nlohmann::json& j) {
    return ReadError(j, [](JsonReader& r) {
      ControllerGains g;
      ReadFields(r, g);
      ValidateAt(r, [&] { g.Validate(); });
    });
  };
  EXPECT_EQ(gains({{"lambda1", {1, -1}}}), "f.json:/lambda1/1: must be > 0, got -1");
  EXPECT_EQ(gains({{"lambda1", {1}}}),
            "f.json:/lambda1: expected an array of 2 numbers, got 1 element");
  EXPECT_EQ(gains({{"delay_samples", 2.5}}), "f.json:/delay_samples: expected an integer, got 2.5");
  EXPECT_EQ(gains({{"alpah", 1}}), "f.json:/alpah: unknown key 'alpah' (did you mean 'alpha'?)");
  EXPECT_EQ(ReadError({{"method", "euler"}},
                      [](JsonReader& r) {
                        IntegratorSettings s;
                        ReadFields(r, s);
                      }),
            "f.json:/method: expected one of 'adams', 'bdf', 'rk4', 'erk', 'arkode-erk', got "
            "'euler'");
  EXPECT_EQ(ReadError({{"quantization", {{"x_m", -1}}}},
                      [](JsonReader& r) { (void)ReadValidated(r, SensorSettings{}, 1e-3); }),
            "f.json:/quantization/x_m: must be >= 0, got -1");
  EXPECT_EQ(ReadError(nlohmann::json::object(),
                      [](JsonReader& r) {
                        SecondOrderResponse s;
                        ReadFields(r, s);
                      }),
            "f.json:/: missing required key 'natural_period_s'");
}

// One limit, one value: the reader's refusal is the closed loop's (SimulationSettings::Validate).
TEST(FieldTables, TheSampleLimitIsOneConstantForTheReaderAndTheClosedLoop) {
  SimulationSettings s;
  s.duration_s = kMaxSamplesPerRun * 1e-3;
  EXPECT_NO_THROW(s.Validate(1e-3));
  s.duration_s = 2.0 * kMaxSamplesPerRun * 1e-3;
  try {
    s.Validate(1e-3);
    ADD_FAILURE() << "accepted " << s.duration_s << " s at 1 ms";
  } catch (const ParameterError& e) {
    EXPECT_STREQ(e.what(), "duration_s: more than 1e8 samples (2e+05 s at 0.001 s): refused");
  }
  // A swing may start up to the bound at which a run diverges, not beyond.
  Vec8 y = Scenario{}.initial_state;
  y[kDelta] = kDivergenceSwingRad;
  EXPECT_NO_THROW(CheckTableRanges(y, InitialStateFields{}));
  y[kTheta] = -1.5;
  EXPECT_THROW(CheckTableRanges(y, InitialStateFields{}), ParameterError);
  EXPECT_EQ(SimulationSettings{}.max_swing_rad, kDivergenceSwingRad);
}

}  // namespace
}  // namespace cranebench
