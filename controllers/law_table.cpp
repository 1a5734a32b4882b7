#include "controllers/law_table.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <stdexcept>

#include "controllers/controller.hpp"

namespace cranebench {

namespace {

// The built-in rows, in the order of the messages (ControlLaws).
constexpr std::array<LawSpec, ControlLaw::kBuiltInLaws> kBuiltIn = {{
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

// The table: the built-in rows, then the loaded laws' rows. A fixed array, so that a reader never
// sees a row move while a law is being registered: a row is written before `count` grows past it.
constexpr std::size_t kCapacity = 244;
struct Table {
  std::array<LawSpec, kCapacity> rows{};
  std::atomic<std::size_t> count{kBuiltIn.size()};
  Table() { std::copy(kBuiltIn.begin(), kBuiltIn.end(), rows.begin()); }
};
Table& TheTable() {
  static Table table;
  return table;
}

// The row of each built-in law's index: ControllerStep looks its law up at every sample.
constexpr std::array<std::size_t, kBuiltIn.size()> RowOfEachLaw() {
  std::array<std::size_t, kBuiltIn.size()> rows{};
  for (std::size_t i = 0; i < kBuiltIn.size(); ++i) {
    rows[static_cast<std::size_t>(kBuiltIn[i].law.index())] = i;
  }
  return rows;
}
constexpr std::array<std::size_t, kBuiltIn.size()> kRowOf = RowOfEachLaw();

}  // namespace

std::span<const LawSpec> ControlLaws() {
  Table& table = TheTable();
  return {table.rows.data(), table.count.load(std::memory_order_acquire)};
}

const LawSpec& RegisterPluginLaw(LawSpec spec) {
  Table& table = TheTable();
  const std::size_t row = table.count.load(std::memory_order_relaxed);
  if (row == kCapacity) throw std::length_error("more than 240 control laws loaded");
  spec.law = ControlLaw::FromIndex(static_cast<int>(row));
  table.rows[row] = spec;
  table.count.store(row + 1, std::memory_order_release);
  return table.rows[row];
}

const LawSpec& LawOf(ControlLaw law) {
  const auto index = static_cast<std::size_t>(law.index());
  return TheTable().rows[law.built_in() ? kRowOf[index] : index];
}

const LawSpec* FindLaw(std::string_view name) {
  const std::span<const LawSpec> laws = ControlLaws();
  const auto it =
      std::find_if(laws.begin(), laws.end(), [&](const LawSpec& s) { return s.name == name; });
  return it == laws.end() ? nullptr : &*it;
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
  for (const LawSpec& spec : ControlLaws()) {
    if (spec.runs_by_default) out.push_back(spec.law);
  }
  return out;
}

std::vector<std::string_view> TunableLawNames() {
  std::vector<std::string_view> out;
  for (const LawSpec& spec : ControlLaws()) {
    if (spec.untunable_reason.empty()) out.push_back(spec.name);
  }
  return out;
}

std::string ControlLawNames(std::string_view separator) {
  std::string out;
  for (const LawSpec& spec : ControlLaws()) {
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
