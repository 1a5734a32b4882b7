// One run of a control law, built-in or loaded, behind one step call: the closed loop, the
// benchmarks and the tests step every law through it. A built-in law steps through its row of the
// law table (ControllerStep, controllers/controller.hpp) with a ControllerMemory; a loaded law
// (controllers/plugin_law.hpp) through its C `step` with the memory block the host allocates once
// per run, zeroed, aligned for any type, and handed to the law's `init` first.
//
// A loaded law fails a run by returning CRANEBENCH_FAILED from init or step (its message is the
// reason); a non-finite force is the closed loop's to refuse, as for any law.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "controllers/controller.hpp"
#include "controllers/plugin_law.hpp"
#include "cranebench/law.h"

namespace cranebench {

// The project's types in the interface's structs (include/cranebench/law.h), as LawRun hands them
// to a loaded law.
cranebench_crane ToLawCrane(const CraneParameters& p);
cranebench_measurement ToLawMeasurement(const Measurement& m);
cranebench_reference ToLawReference(const ReferenceSample& r);

class LawRun {
 public:
  // `law_gains`: a loaded law's gain vector (one double per slot, PluginGainTable), checked
  // already; ignored for a built-in law. The gains are copied. A loaded law's init runs here:
  // ok() is false, with error() its reason, when it refused.
  LawRun(ControlLaw law, const ControllerGains& gains, std::span<const double> law_gains = {});
  LawRun(const LawRun&) = delete;
  LawRun& operator=(const LawRun&) = delete;

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  // A refusing init's own message, without the "law 'X' refused to start (init): " of error().
  const std::string& init_message() const { return init_message_; }

  // One sample: `out` and the signals, the memory advanced. False (error() set) when a loaded law
  // returned CRANEBENCH_FAILED; `out` then holds the force it wrote.
  bool Step(const Measurement& measurement, const ReferenceSample& reference,
            const CraneAngles* angles, ControlOutput* out) {
    if (plugin_ == nullptr) {
      *out = step_(gains_, &memory_, measurement, reference, angles);
      return true;
    }
    return PluginStep(measurement, reference, out);
  }

  // A loaded law's traced signals after the latest step (empty for a built-in law).
  std::span<const double> signals() const { return signals_; }

 private:
  bool PluginStep(const Measurement& measurement, const ReferenceSample& reference,
                  ControlOutput* out);

  ControllerGains gains_;
  ControllerMemory memory_;
  LawStep step_ = nullptr;
  const PluginLaw* plugin_ = nullptr;
  std::string name_;
  std::vector<double> law_gains_;
  std::vector<double> signals_;
  std::unique_ptr<std::max_align_t[]> block_;  // the loaded law's memory
  std::string error_;
  std::string init_message_;
};

}  // namespace cranebench
