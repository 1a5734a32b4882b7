// Sweep files as `cranebench sweep` reads them: LoadSweep on the fuzzed top.json (its bases are
// shipped names or files of the workspace, e.g. the fuzzed parent.json; every grid value is loaded
// on every base), then ExpandSweep for sweeps of at most kMaxExpandedPoints points.
// Input: top.json \0 parent.json (fuzz_support.hpp).
#include <cstddef>
#include <cstdint>

#include "scenarios/reader/sweep_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

// Expansion is linear in the points (up to 10^6, each with its override strings): bounded here to
// keep executions fast; the count itself is checked by LoadSweep.
constexpr std::size_t kMaxExpandedPoints = 10000;

std::size_t PointCount(const cranebench::SweepDefinition& s) {
  std::size_t per_base = 1;
  for (const cranebench::SweepAxis& a : s.axes) {
    const std::size_t n = a.is_random() ? a.random->samples : a.values.size();
    if (s.mode == cranebench::SweepMode::kZip) {
      per_base = n;
    } else if (!a.is_random()) {
      per_base = n > kMaxExpandedPoints / per_base ? kMaxExpandedPoints + 1 : per_base * n;
    } else if (n > kMaxExpandedPoints / per_base) {
      per_base = kMaxExpandedPoints + 1;
    }
  }
  return per_base > kMaxExpandedPoints / s.bases.size() ? kMaxExpandedPoints + 1
                                                        : per_base * s.bases.size();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cranebench;
  fuzz::WriteTopAndParent(fuzz::Segments(data, size, 2));
  const fuzz::Workspace& ws = fuzz::Workspace::Get();
  fuzz::ExpectInputErrors([&] {
    const SweepDefinition sweep = LoadSweep(ws.Path("top.json"));
    if (PointCount(sweep) <= kMaxExpandedPoints) (void)ExpandSweep(sweep);
  });
  return 0;
}
