// The descriptions the three example laws return hold to the rules of include/cranebench/law.h:
// this header's ABI version and struct sizes, a name of [a-z0-9-] that is the library's file name,
// keys of [A-Za-z0-9_] (the header says [a-z0-9_], but its own example "kp_N_per_m" and the
// built-in laws' keys, which the C twin repeats, carry upper-case unit letters), signal names of
// [a-z0-9_], a shape, defaults inside their ranges, 1-16 columns a signal, at most 1 MiB of memory,
// both functions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

#include "law_library.hpp"

namespace cranebench::law_test {
namespace {

bool NameOf(const char* text, const char* alphabet) {
  const std::size_t n = std::strlen(text);
  return n >= 1 && n <= 64 && std::strspn(text, alphabet) == n;
}

bool InRange(const cranebench_field& f, double v) {
  const bool above = f.minimum_exclusive ? v > f.minimum : v >= f.minimum;
  const bool below = f.maximum_exclusive ? v < f.maximum : v <= f.maximum;
  return std::isfinite(v) && above && below;
}

class ExampleLaw : public testing::TestWithParam<const char*> {};

TEST_P(ExampleLaw, FollowsTheHeadersRules) {
  const cranebench_law* law = OpenLaw(GetParam());
  ASSERT_NE(law, nullptr);
  EXPECT_EQ(law->abi_version, CRANEBENCH_LAW_ABI_VERSION);
  EXPECT_EQ(law->law_size, sizeof(cranebench_law));
  EXPECT_EQ(law->field_size, sizeof(cranebench_field));
  EXPECT_EQ(law->signal_size, sizeof(cranebench_signal));
  EXPECT_EQ(law->init_args_size, sizeof(cranebench_init_args));
  EXPECT_EQ(law->measurement_size, sizeof(cranebench_measurement));
  EXPECT_EQ(law->reference_size, sizeof(cranebench_reference));
  EXPECT_EQ(law->output_size, sizeof(cranebench_output));
  const char* kLawName = "abcdefghijklmnopqrstuvwxyz0123456789-";
  const char* kKey = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_";
  const char* kSignal = "abcdefghijklmnopqrstuvwxyz0123456789_";
  EXPECT_TRUE(NameOf(law->name, kLawName)) << law->name;
  EXPECT_EQ(std::filesystem::path(GetParam()).filename().string(), std::string(law->name) + ".so");
  ASSERT_NE(law->description, nullptr);
  EXPECT_GT(std::strlen(law->description), 0u);
  EXPECT_EQ(std::strchr(law->description, '\n'), nullptr);
  for (uint32_t i = 0; i < law->field_count; ++i) {
    const cranebench_field& f = law->fields[i];
    EXPECT_TRUE(NameOf(f.key, kKey)) << f.key;
    EXPECT_TRUE(f.shape == CRANEBENCH_SCALAR || f.shape == CRANEBENCH_PER_AXIS) << f.key;
    EXPECT_TRUE(f.tunable == 0 || f.tunable == 1) << f.key;
    EXPECT_TRUE(f.unit != nullptr && f.doc != nullptr && std::strlen(f.doc) > 0) << f.key;
    EXPECT_LE(f.minimum, f.maximum) << f.key;
    EXPECT_TRUE(InRange(f, f.default_value[0])) << f.key;
    if (f.shape == CRANEBENCH_PER_AXIS) {
      EXPECT_TRUE(InRange(f, f.default_value[1])) << f.key;
    }
    for (uint32_t j = 0; j < i; ++j) EXPECT_STRNE(f.key, law->fields[j].key);
  }
  for (uint32_t i = 0; i < law->signal_count; ++i) {
    const cranebench_signal& s = law->signals[i];
    EXPECT_TRUE(NameOf(s.name, kSignal)) << s.name;
    EXPECT_TRUE(s.columns >= 1 && s.columns <= 16) << s.name;
    EXPECT_TRUE(s.unit != nullptr && s.doc != nullptr) << s.name;
    for (uint32_t j = 0; j < i; ++j) EXPECT_STRNE(s.name, law->signals[j].name);
  }
  EXPECT_LE(law->memory_size, 1u << 20);
  EXPECT_NE(law->init, nullptr);
  EXPECT_NE(law->step, nullptr);
}

INSTANTIATE_TEST_SUITE_P(Examples, ExampleLaw,
                         testing::Values(CRANEBENCH_LAW_NGO_HONG_SMC_C, CRANEBENCH_LAW_PD_SWING,
                                         CRANEBENCH_LAW_BROKEN),
                         [](const testing::TestParamInfo<const char*>& param) {
                           std::string name = std::filesystem::path(param.param).stem().string();
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace cranebench::law_test
