// The gain set's field table (controllers/controller.hpp, core/fields.hpp): every key once, the
// defaults those of a default-constructed ControllerGains, the single-field ranges checked by the
// table (the same messages Validate gave when it held them), the laws and the tunable flag.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "controllers/controller.hpp"
#include "core/fields.hpp"

namespace cranebench {
namespace {

std::vector<std::string> GainKeys() {
  std::vector<std::string> keys;
  const ControllerGains g;
  VisitFields(g, [&](const FieldSpec& spec, const auto&) { keys.emplace_back(spec.key); });
  return keys;
}

std::string ErrorOf(const ControllerGains& g) {
  try {
    g.Validate();
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

TEST(ControllerGainFields, ListEveryGainSetKeyOnceInReadingOrder) {
  const std::vector<std::string> expected = {
      "lambda1", "lambda2",        "lambda3",          "include_reference_acceleration",
      "k_smc_N", "boundary_layer", "k_star_initial_N", "alpha",
      "beta_N",  "epsilon_factor", "k_star_min_N",     "exp_sigma_cap",
      "kappa",   "anti_windup",    "force_limit_N",    "delay_samples"};
  EXPECT_EQ(GainKeys(), expected);
  const std::vector<std::string> keys = GainKeys();
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()).size(), keys.size());
}

TEST(ControllerGainFields, EveryKeyIsDocumented) {
  const ControllerGains g;
  VisitFields(g, [](const FieldSpec& spec, const auto&) {
    EXPECT_FALSE(spec.doc.empty()) << spec.key;
    EXPECT_NE(spec.laws, 0u) << spec.key;
  });
}

TEST(ControllerGainFields, VisitReachesTheMembersSoTheDefaultsAreTheInitializers) {
  // The table holds no default: what a visit of a default-constructed struct sees is the default.
  ControllerGains g;
  VisitFields(g, [](const FieldSpec& spec, auto& member) {
    using T = std::remove_cvref_t<decltype(member)>;
    if constexpr (std::is_same_v<T, double>) {
      if (spec.key == "alpha") member = 7.0;
    } else if constexpr (std::is_same_v<T, Vec2>) {
      if (spec.key == "lambda2") member = Vec2(2.0, 3.0);
    }
  });
  EXPECT_EQ(g.alpha, 7.0);
  EXPECT_EQ(g.surface.lambda2, Vec2(2.0, 3.0));
  // Defaults not writable in JSON say what an absent key means.
  const ControllerGains defaults;
  VisitFields(defaults, [](const FieldSpec& spec, const auto& member) {
    using T = std::remove_cvref_t<decltype(member)>;
    if constexpr (std::is_same_v<T, double>) {
      EXPECT_EQ(!std::isfinite(member), !spec.absent.empty()) << spec.key;
    }
  });
}

TEST(ControllerGainFields, LawsAndTunableFlagAreThoseOfTheLaws) {
  std::map<std::string, FieldSpec> specs;
  const ControllerGains g;
  VisitFields(g, [&](const FieldSpec& spec, const auto&) { specs[std::string(spec.key)] = spec; });
  EXPECT_TRUE(UsesField(specs["kappa"], ControlLaw::kProposedAsmc));
  EXPECT_FALSE(UsesField(specs["kappa"], ControlLaw::kZhuKhayatiAsmc));
  EXPECT_TRUE(UsesField(specs["k_smc_N"], ControlLaw::kNgoHongSmc));
  EXPECT_FALSE(UsesField(specs["k_smc_N"], ControlLaw::kProposedAsmc));
  for (const char* key : {"alpha", "beta_N", "epsilon_factor", "k_star_initial_N"}) {
    EXPECT_TRUE(UsesField(specs[key], ControlLaw::kZhuKhayatiAsmc)) << key;
    EXPECT_TRUE(UsesField(specs[key], ControlLaw::kProposedAsmc)) << key;
    EXPECT_FALSE(UsesField(specs[key], ControlLaw::kNgoHongSmc)) << key;
  }
  for (const char* key : {"lambda1", "lambda2", "lambda3"}) {
    EXPECT_FALSE(UsesField(specs[key], ControlLaw::kPassive)) << key;
    EXPECT_TRUE(specs[key].tunable) << key;
  }
  for (const char* key :
       {"include_reference_acceleration", "anti_windup", "force_limit_N", "delay_samples"}) {
    EXPECT_FALSE(specs[key].tunable) << key;
  }
  EXPECT_FALSE(specs["force_limit_N"].not_tunable_because.empty());
}

TEST(ControllerGainFields, RangesComeFromTheTableWithValidatesMessages) {
  auto with = [](auto change) {
    ControllerGains g;
    change(g);
    return ErrorOf(g);
  };
  EXPECT_EQ(ErrorOf(ControllerGains{}), "");
  EXPECT_EQ(with([](ControllerGains& g) { g.alpha = -1; }), "alpha: must be > 0, got -1");
  EXPECT_EQ(with([](ControllerGains& g) { g.surface.lambda1[1] = 0; }),
            "lambda1/1: must be > 0, got 0");
  EXPECT_EQ(with([](ControllerGains& g) { g.kappa[0] = -2; }), "kappa/0: must be >= 0, got -2");
  EXPECT_EQ(with([](ControllerGains& g) { g.k_smc_N[1] = std::nan(""); }),
            "k_smc_N/1: must be >= 0, got nan");
  EXPECT_EQ(with([](ControllerGains& g) { g.force_limit_N = 0; }),
            "force_limit_N: must be > 0 (inf = no limit), got 0");
  EXPECT_EQ(with([](ControllerGains& g) { g.exp_sigma_cap = std::nan(""); }),
            "exp_sigma_cap: must be > 0 (inf = no cap), got nan");
  EXPECT_EQ(
      with([](ControllerGains& g) { g.k_star_min_N = std::numeric_limits<double>::infinity(); }),
      "k_star_min_N: must be a number or -inf, got inf");
  EXPECT_EQ(with([](ControllerGains& g) { g.delay_samples = 10001; }),
            "delay_samples: must be in [0, 10000], got 10001");
  EXPECT_EQ(with([](ControllerGains& g) { g.sample_period_s = 0; }),
            "sample_period_s: must be > 0, got 0");
  EXPECT_EQ(with([](ControllerGains& g) { g.nominal.rope_length_m = -1; }),
            "nominal/rope_length_m: must be > 0, got -1");
  // The rules between fields stay in Validate.
  EXPECT_EQ(with([](ControllerGains& g) { g.surface.lambda3[0] = -21; }),
            "lambda3/0: must have the sign of lambda2/0 (condition (14)), got -21");
  EXPECT_EQ(with([](ControllerGains& g) {
              g.k_star_min_N = 1;
              g.k_star_initial_N = 0.5;
            }),
            "k_star_initial_N: must be >= k_star_min_N (1), got 0.5");
  // Infinite limits are "none", not errors.
  EXPECT_EQ(with([](ControllerGains& g) {
              g.force_limit_N = std::numeric_limits<double>::infinity();
              g.k_star_min_N = -std::numeric_limits<double>::infinity();
            }),
            "");
}

TEST(FieldRules, MessagesSayTheRuleItsNoteAndTheValue) {
  EXPECT_EQ(FieldRuleViolation(Positive(), 1.0), "");
  EXPECT_EQ(FieldRuleViolation(Positive(), std::numeric_limits<double>::infinity()),
            "must be > 0, got inf");
  EXPECT_EQ(FieldRuleViolation(AtMost(1e7, "(a gantry trolley)"), 2e7),
            "must be <= 1e+07 (a gantry trolley), got 2e+07");
  EXPECT_EQ(FieldRuleViolation(WithoutValue(AtLeast(1)), 0L), "must be >= 1");
  // Integer bounds as integers, not as shortest doubles ("1e+05").
  EXPECT_EQ(FieldRuleViolation(InRange(1, 100000), 0), "must be in [1, 100000], got 0");
  EXPECT_EQ(FieldRuleViolation(InRange(1e-6, 1.5), 2.0), "must be in [1e-06, 1.5], got 2");
  EXPECT_EQ(FieldRuleViolation(NanAllowed(NonNegative()), std::nan("")), "");
  EXPECT_EQ(FieldRuleViolation(NonNegative(), std::nan("")), "must be >= 0, got nan");
}

}  // namespace
}  // namespace cranebench
