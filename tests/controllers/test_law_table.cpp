// The law table (controllers/law_table.hpp): one row per law, and what each row claims is what its
// step does.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <string>

#include "controllers/controller.hpp"
#include "controllers/law_table.hpp"

namespace cranebench {
namespace {

// The indices 0 .. n-1, n the number of rows: the table has a row for each, and no other.
std::vector<ControlLaw> EveryEnumerator() {
  std::vector<ControlLaw> laws;
  for (std::size_t i = 0; i < ControlLaws().size(); ++i) {
    laws.push_back(ControlLaw::FromIndex(static_cast<int>(i)));
  }
  return laws;
}

Measurement SwingingMeasurement(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Measurement m;
  m.t = 2.0;
  m.q << 0.3 + 0.2 * u(rng), 0.2 * u(rng), 0.4 * u(rng), 0.4 * u(rng);
  m.qd << 0.3 * u(rng), 0.3 * u(rng), u(rng), u(rng);
  return m;
}

ReferenceSample Target() {
  ReferenceSample r;
  r.position = Vec2(0.3, 0.42);
  r.velocity = Vec2(0.0084, 0.0);
  return r;
}

TEST(LawTable, EveryLawHasOneRowAndItsNameParsesBack) {
  std::set<std::string_view> names;
  std::set<ControlLaw> laws;
  for (const LawSpec& spec : ControlLaws()) {
    EXPECT_TRUE(names.insert(spec.name).second) << spec.name << " twice";
    EXPECT_TRUE(laws.insert(spec.law).second) << spec.name;
    EXPECT_FALSE(spec.description.empty()) << spec.name;
    EXPECT_NE(spec.step, nullptr) << spec.name;  // no law is loaded in this test binary
    ASSERT_EQ(FindLaw(spec.name), &spec);
    ControlLaw parsed;
    ASSERT_TRUE(ParseControlLaw(spec.name, &parsed));
    EXPECT_EQ(parsed, spec.law);
  }
  for (ControlLaw law : EveryEnumerator()) {
    EXPECT_EQ(LawOf(law).law, law);
    EXPECT_EQ(ControlLawName(law), LawOf(law).name);
  }
  EXPECT_EQ(FindLaw("smc"), nullptr);
  EXPECT_EQ(FindLaw(""), nullptr);
}

TEST(LawTable, MessagesAndListsFollowTheTableOrder) {
  EXPECT_EQ(UnknownControllerReason("pid"),
            "unknown controller 'pid' (known: proposed-asmc, zhu-khayati-asmc, ngo-hong-smc, "
            "passive)");
  EXPECT_EQ(ControlLawNames(","), "proposed-asmc,zhu-khayati-asmc,ngo-hong-smc,passive");
  EXPECT_EQ(RepeatedControllerReason("passive"), "controller 'passive' listed twice");
  // A scenario without a list runs the paper's comparison: the three sliding-mode laws.
  EXPECT_EQ(DefaultControllers(),
            (std::vector<ControlLaw>{ControlLaw::kProposedAsmc, ControlLaw::kZhuKhayatiAsmc,
                                     ControlLaw::kNgoHongSmc}));
  EXPECT_EQ(TunableLawNames(),
            (std::vector<std::string_view>{"proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc"}));
  EXPECT_EQ(LawOf(ControlLaw::kPassive).untunable_reason, "the passive crane has no gains to tune");
}

// ControllerStep is the row's step, bit for bit.
TEST(LawTable, ControllerStepIsTheStepOfTheLawsRow) {
  std::mt19937_64 rng(5);
  const ControllerGains g;
  for (ControlLaw law : EveryEnumerator()) {
    for (int i = 0; i < 20; ++i) {
      const Measurement m = SwingingMeasurement(rng);
      ControllerMemory by_dispatch = InitialMemory(g);
      ControllerMemory by_row = InitialMemory(g);
      by_dispatch.sigma_integral = by_row.sigma_integral = Vec2(0.01 * i, -0.02 * i);
      const ControlOutput a = ControllerStep(law, g, &by_dispatch, m, Target());
      const ControlOutput b = LawOf(law).step(g, &by_row, m, Target(), nullptr);
      EXPECT_EQ(a.u_cmd, b.u_cmd) << ControlLawName(law);
      EXPECT_EQ(a.k_N, b.k_N) << ControlLawName(law);
      EXPECT_EQ(by_dispatch.k_star_N, by_row.k_star_N) << ControlLawName(law);
      EXPECT_EQ(by_dispatch.sigma_integral, by_row.sigma_integral) << ControlLawName(law);
    }
  }
}

// `adaptive` says whether the step adapts K (18): an adaptive law reports K and moves K* away from
// σ = 0, the others leave both alone (their runs then record no K channels).
TEST(LawTable, AdaptiveIsWhetherTheStepAdaptsK) {
  std::mt19937_64 rng(8);
  const ControllerGains g;
  for (const LawSpec& spec : ControlLaws()) {
    ControllerMemory memory = InitialMemory(g);
    const ControlOutput out = spec.step(g, &memory, SwingingMeasurement(rng), Target(), nullptr);
    if (spec.adaptive) {
      EXPECT_GT(out.k_N, 0.0) << spec.name;
      EXPECT_NE(memory.k_star_N, g.k_star_initial_N) << spec.name;
    } else {
      EXPECT_EQ(out.k_N, 0.0) << spec.name;
      EXPECT_EQ(memory.k_star_N, g.k_star_initial_N) << spec.name;
    }
  }
}

// The gain keys of a law come from the gain table's laws bits; the adaptive laws are those that
// use the adaptation's gains (18).
TEST(LawTable, GainKeysOfALawAreTheGainFieldsItUses) {
  EXPECT_EQ(GainKeysOf(ControlLaw::kNgoHongSmc),
            (std::vector<std::string_view>{"lambda1", "lambda2", "lambda3",
                                           "include_reference_acceleration", "k_smc_N",
                                           "boundary_layer", "force_limit_N", "delay_samples"}));
  EXPECT_EQ(GainKeysOf(ControlLaw::kPassive),
            (std::vector<std::string_view>{"force_limit_N", "delay_samples"}));
  for (const LawSpec& spec : ControlLaws()) {
    const std::vector<std::string_view> keys = GainKeysOf(spec.law);
    const bool uses_adaptation = std::find(keys.begin(), keys.end(), "alpha") != keys.end();
    EXPECT_EQ(uses_adaptation, spec.adaptive) << spec.name;
    EXPECT_EQ(UsesField(Field("k", "").Laws(kAdaptiveLaws), spec.law), spec.adaptive) << spec.name;
  }
}

}  // namespace
}  // namespace cranebench
