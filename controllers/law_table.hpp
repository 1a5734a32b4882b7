// The control laws, listed once (docs/design.md#controllers): the name every file, message and
// output group uses, one line of description, whether the law adapts its switching gain K (18),
// whether a scenario without a `controllers` list runs it, why `tune` refuses it (if it does) and
// its step. Every reader of a law name, every list of laws (`cranebench list`, --help, the
// messages, the schemas) and the step dispatch read this table; the gain keys a law uses are the
// gain-set fields whose laws include it. Adding a law: its step (controllers/controller.hpp), a
// row in law_table.cpp, its tests.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cranebench {

// The identity of a law; its row in ControlLaws() says everything else.
enum class ControlLaw { kPassive, kNgoHongSmc, kZhuKhayatiAsmc, kProposedAsmc };

struct ControllerGains;
struct ControllerMemory;
struct ControlOutput;
struct Measurement;
struct ReferenceSample;
struct CraneAngles;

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
  LawStep step;
};

// Every law, in the order the messages, `cranebench list` and --help give them.
std::span<const LawSpec> ControlLaws();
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
