#include "bench/harsh_setup.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "core/error.hpp"
#include "core/format.hpp"
#include "json/json_document.hpp"

namespace cranebench::bench {

ClosedLoopProblem HarshSetup::Problem(ControlLaw law) const {
  return MakeProblem(scenario, *plant, law, gains);
}

HarshSetup LoadHarsh(const HarshRequest& request) {
  // The same `--set` overrides `cranebench run --set` takes, so a candidate goes through every
  // check of the loader (known keys, types, ranges, IntegratorSettings::Validate).
  std::vector<std::string> overrides;
  if (request.duration_s)
    overrides.push_back("/simulation/duration_s=" + FormatNumber(*request.duration_s));
  if (!request.integrator.is_null()) {
    overrides.push_back("/simulation/integrator=" + request.integrator.dump());
  }
  HarshSetup setup;
  setup.scenario = LoadScenario(ShippedDataDir() / (request.scenario + ".json"), overrides);
  setup.gains = LoadGainSet(setup.scenario, request.gains);
  setup.plant = std::make_unique<Plant>(setup.scenario.plant, setup.scenario.ship,
                                        setup.scenario.disturbances);
  return setup;
}

HarshAttempt TryLoadHarsh(const HarshRequest& request) {
  HarshAttempt attempt;
  try {
    attempt.setup = LoadHarsh(request);
  } catch (const InputError& e) {
    attempt.unavailable = e.what();
  }
  return attempt;
}

nlohmann::json AdamsIntegrator(double rtol, int max_order) {
  // max_order is always written: its default (2) is itself a study result.
  return {{"method", "adams"},
          {"relative_tolerance", rtol},
          {"absolute_tolerance", rtol * 1e-2},
          {"max_order", max_order}};
}

nlohmann::json AdamsReinitIntegrator(double rtol, double initial_step_s, int max_order) {
  nlohmann::json j = AdamsIntegrator(rtol, max_order);
  j["reinit_on_input_change"] = true;
  if (initial_step_s > 0.0) j["initial_step_s"] = initial_step_s;
  return j;
}

nlohmann::json BdfIntegrator(double rtol) {
  nlohmann::json j = AdamsIntegrator(rtol, 0);
  j["method"] = "bdf";
  return j;
}

nlohmann::json ExplicitRkIntegrator(const std::string& method, const std::string& tableau,
                                    double rtol) {
  nlohmann::json j = {{"relative_tolerance", rtol}, {"absolute_tolerance", rtol * 1e-2}};
  j["method"] = method;
  j["tableau"] = tableau;
  return j;
}

nlohmann::json Rk4Integrator(int substeps) {
  return {{"method", "rk4"}, {"rk4_substeps", substeps}};
}

double PerSamplePeriod(long count, long samples) {
  return samples > 1 ? static_cast<double>(count) / static_cast<double>(samples - 1) : 0.0;
}

double ThreadCpuSeconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) {
    throw std::runtime_error(std::string("clock_gettime(CLOCK_THREAD_CPUTIME_ID): ") +
                             std::strerror(errno));
  }
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace cranebench::bench
