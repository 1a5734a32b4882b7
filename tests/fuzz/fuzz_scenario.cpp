// Scenario files as `cranebench validate` and `run` read them: LoadScenario on the fuzzed top.json
// (extends resolved against the fuzzed parent.json, loop.json, top.json itself, the shipped names
// and any file of the workspace), the --set overrides from segments [2..], then the gain set the
// scenario names (shipped name or file, with its gain_overrides), the resolved documents as the
// trace attributes hold them, and the plant and problems RunBatch builds.
// Input: top.json \0 parent.json \0 set \0 set ... (fuzz_support.hpp).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "plant/plant.hpp"
#include "scenarios/reader/scenario.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cranebench;
  const auto segments = fuzz::Segments(data, size, 2 + fuzz::kMaxSetOverrides);
  fuzz::WriteTopAndParent(segments);
  std::vector<std::string> sets;
  for (std::size_t i = 2; i < segments.size(); ++i) sets.emplace_back(segments[i]);
  const fuzz::Workspace& ws = fuzz::Workspace::Get();
  fuzz::ExpectInputErrors([&] {
    const Scenario sc = LoadScenario(ws.Path("top.json"), sets);
    const GainSet gains = LoadGainSet(sc.gains_ref, ws.dir(), sc.gain_overrides);
    // RunBatch stores both resolved documents in the trace attributes.
    (void)sc.resolved.dump(2);
    (void)gains.resolved.dump(2);
    const Plant plant(sc.plant, sc.ship, sc.disturbances);
    for (const ControlLaw law : sc.controllers) (void)MakeProblem(sc, plant, law, gains);
  });
  return 0;
}
