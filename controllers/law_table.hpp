// The control laws, listed once (docs/design.md#controllers): the name every file, message and
// output group uses, one line of description, whether the law adapts its switching gain K (18),
// whether a scenario without a `controllers` list runs it, why `tune` refuses it (if it does) and
// its step. Every reader of a law name, every list of laws (`cranebench list`, --help, the
// messages, the schemas) and the step dispatch read this table; the gain keys a law uses are the
// gain-set fields whose laws include it. Adding a built-in law: its step
// (controllers/controller.hpp), a row in law_table.cpp, its tests.
//
// The table grows at run time: a law loaded from a shared library through the C interface
// (include/cranebench/law.h, controllers/plugin_law.hpp) gets a row of its own, after the built-in
// ones, and from then on every reader, list and message sees it like a built-in law. Rows are
// never removed or moved, so a LawSpec reference and a ControlLaw stay valid for the process.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cranebench {

// The identity of a law, a small value (its index in the table); its row in ControlLaws() says
// everything else. The built-in laws are the constants below; a loaded law's comes from
// RegisterPluginLaw.
class ControlLaw {
 public:
  static const ControlLaw kPassive, kNgoHongSmc, kZhuKhayatiAsmc, kProposedAsmc;
  // The number of built-in laws: indices [0, kBuiltInLaws) are theirs.
  static constexpr int kBuiltInLaws = 4;

  constexpr ControlLaw() = default;  // passive
  constexpr int index() const { return index_; }
  constexpr bool built_in() const { return index_ < kBuiltInLaws; }
  constexpr auto operator<=>(const ControlLaw&) const = default;

  // For the table only (RegisterPluginLaw).
  static constexpr ControlLaw FromIndex(int index) { return ControlLaw(index); }

 private:
  constexpr explicit ControlLaw(int index) : index_(index) {}
  int index_ = 0;
};
inline constexpr ControlLaw ControlLaw::kPassive{0};
inline constexpr ControlLaw ControlLaw::kNgoHongSmc{1};
inline constexpr ControlLaw ControlLaw::kZhuKhayatiAsmc{2};
inline constexpr ControlLaw ControlLaw::kProposedAsmc{3};

struct ControllerGains;
struct ControllerMemory;
struct ControlOutput;
struct Measurement;
struct ReferenceSample;
struct CraneAngles;
struct PluginLaw;

// One control step (see ControllerStep in controllers/controller.hpp).
using LawStepSignature = ControlOutput(const ControllerGains& gains, ControllerMemory* memory,
                                       const Measurement& measurement,
                                       const ReferenceSample& reference, const CraneAngles* angles);
using LawStep = LawStepSignature*;

struct LawSpec {
  ControlLaw law;
  std::string_view name;         // "proposed-asmc": files, --controllers, /runs/<scenario>/<name>
  std::string_view description;  // one line, for `cranebench list` and the schemas
  // Adapts K and K* (18): its runs record two more full-rate channels and trace K, K*.
  bool adaptive;
  // Run by a scenario that names no controllers: the paper's comparison.
  bool runs_by_default;
  // Empty when `tune` may search the law's gains; else the reason it refuses the law.
  std::string_view untunable_reason;
  LawStep step;  // built-in laws; null for a loaded law
  // A law loaded through the C interface (controllers/plugin_law.hpp); null for a built-in law.
  const PluginLaw* plugin = nullptr;
  // Run in a worker process of its own unless --no-isolate: a loaded law that is not one of the
  // laws shipped with cranebench (PluginLaw::shipped). Its code is not the project's.
  bool isolated_by_default = false;
};

// Every law, in the order the messages, `cranebench list` and --help give them: the built-in laws,
// then the loaded ones in the order they were loaded. Safe to call while another thread loads.
std::span<const LawSpec> ControlLaws();
// Adds the row of a loaded law (its `law` member is assigned here) and returns it. Called by the
// plugin loader only, under its lock; throws std::length_error past 240 loaded laws.
const LawSpec& RegisterPluginLaw(LawSpec spec);
const LawSpec& LawOf(ControlLaw law);
// nullptr for a name that is no law's.
const LawSpec* FindLaw(std::string_view name);

std::string_view ControlLawName(ControlLaw law);
bool ParseControlLaw(std::string_view name, ControlLaw* law);
// The laws a scenario runs when it names none.
std::vector<ControlLaw> DefaultControllers();
// The names of the laws `tune` may search, in table order.
std::vector<std::string_view> TunableLawNames();
// Every name, joined by `separator`: "proposed-asmc, zhu-khayati-asmc, ngo-hong-smc, passive".
std::string ControlLawNames(std::string_view separator);

// The gain-set keys the law uses: the gain fields whose laws include it
// (controllers/controller.hpp), in table order.
std::vector<std::string_view> GainKeysOf(ControlLaw law);

// "unknown controller 'pid' (known: proposed-asmc, zhu-khayati-asmc, ngo-hong-smc, passive)": the
// reason every reader of a controller name gives.
std::string UnknownControllerReason(std::string_view name);
// "controller 'passive' listed twice": two runs would need the same output group.
std::string RepeatedControllerReason(std::string_view name);

}  // namespace cranebench
