// The integrators by name: what `--integrator NAME` (run, validate, sweep, tune) puts at
// /simulation/integrator, and the integrator batch work (sweeps, tunes) runs on unless its file
// names one. A preset replaces the whole integrator object; its tolerances can then be changed
// with `--set /simulation/integrator/relative_tolerance=...` (run, validate).
//
//   adams      CVODE Adams–Moulton with the struct defaults of IntegratorSettings: the reference
//              of `run` and of the shipped scenarios (README "Accuracy bar")
//   bdf        CVODE BDF, same tolerances
//   erk        the fast path: the project's embedded pair at one step per sample, as sweeps and
//              tunes run by default (SweepDefaultIntegrator)
//   erk-dp54   the fast path with Dormand–Prince 5(4)
//   erk-bs32   the fast path with Bogacki–Shampine 3(2)
//   arkode-erk SUNDIALS ARKODE ERKStep with the fast path's pair and tolerances
//   rk4        fixed-step classical RK4 (rk4_substeps steps per sample)
//   reference  Dormand–Prince 5(4) at rtol 1e-12, atol 1e-14: the reference of the accuracy bar
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace cranebench {

// The integrator a sweep or a tune runs on unless its file says "integrator": "scenario" or gives
// one: the fast path chosen by the integrator study (README "Accuracy bar").
nlohmann::json SweepDefaultIntegrator();

// The names above, in that order.
const std::vector<std::string>& IntegratorPresetNames();
// The integrator object of a preset; throws InputError("--integrator", "", reason) for an unknown
// name, the reason listing the known ones (and the nearest).
nlohmann::json IntegratorPreset(std::string_view name);

}  // namespace cranebench
