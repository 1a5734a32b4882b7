#include "controllers/law_table.hpp"

#include <algorithm>
#include <array>

#include "controllers/controller.hpp"

namespace cranebench {

namespace {

// Indexed by the enum (LawOf), listed in the order of the messages (ControlLaws).
constexpr std::array<LawSpec, 4> kLaws = {{
    {ControlLaw::kProposedAsmc, "proposed-asmc",
     "proposed ASMC (17), (18), (21)-(22): adaptive equivalent control and adaptive switching gain",
     true, true, "", &ProposedAsmcStep},
    {ControlLaw::kZhuKhayatiAsmc, "zhu-khayati-asmc",
     "Zhu-Khayati ASMC (17), (18), (20): equivalent control and adaptive switching gain", true,
     true, "", &ZhuKhayatiAsmcStep},
    {ControlLaw::kNgoHongSmc, "ngo-hong-smc",
     "Ngo-Hong SMC (38)-(39): fixed switching gain, sgn replaced by sat(sigma / Phi)", false, true,
     "", &NgoHongSmcStep},
    {ControlLaw::kPassive, "passive", "no control (u = 0): the uncontrolled crane, the baseline",
     false, false, "the passive crane has no gains to tune", &PassiveStep},
}};

// The row of each enumerator: ControllerStep looks its law up at every sample.
constexpr std::array<std::size_t, kLaws.size()> RowOfEachLaw() {
  std::array<std::size_t, kLaws.size()> rows{};
  for (std::size_t i = 0; i < kLaws.size(); ++i) rows[static_cast<std::size_t>(kLaws[i].law)] = i;
  return rows;
}
constexpr std::array<std::size_t, kLaws.size()> kRowOf = RowOfEachLaw();

}  // namespace

std::span<const LawSpec> ControlLaws() {
  return kLaws;
}

const LawSpec& LawOf(ControlLaw law) {
  return kLaws[kRowOf[static_cast<std::size_t>(law)]];
}

const LawSpec* FindLaw(std::string_view name) {
  const auto it =
      std::find_if(kLaws.begin(), kLaws.end(), [&](const LawSpec& s) { return s.name == name; });
  return it == kLaws.end() ? nullptr : &*it;
}

std::string_view ControlLawName(ControlLaw law) {
  return LawOf(law).name;
}

bool ParseControlLaw(std::string_view name, ControlLaw* law) {
  const LawSpec* spec = FindLaw(name);
  if (spec != nullptr) *law = spec->law;
  return spec != nullptr;
}

std::vector<ControlLaw> DefaultControllers() {
  std::vector<ControlLaw> out;
  for (const LawSpec& spec : kLaws) {
    if (spec.runs_by_default) out.push_back(spec.law);
  }
  return out;
}

std::vector<std::string_view> TunableLawNames() {
  std::vector<std::string_view> out;
  for (const LawSpec& spec : kLaws) {
    if (spec.untunable_reason.empty()) out.push_back(spec.name);
  }
  return out;
}

std::string ControlLawNames(std::string_view separator) {
  std::string out;
  for (const LawSpec& spec : kLaws) {
    if (!out.empty()) out += separator;
    out += spec.name;
  }
  return out;
}

std::vector<std::string_view> GainKeysOf(ControlLaw law) {
  std::vector<std::string_view> keys;
  const ControllerGains defaults;
  VisitFields(defaults, [&](const FieldSpec& spec, const auto&) {
    if (UsesField(spec, law)) keys.push_back(spec.key);
  });
  return keys;
}

std::string UnknownControllerReason(std::string_view name) {
  return "unknown controller '" + std::string(name) + "' (known: " + ControlLawNames(", ") + ")";
}

std::string RepeatedControllerReason(std::string_view name) {
  return "controller '" + std::string(name) + "' listed twice";
}

}  // namespace cranebench
