// Gain-set files as `cranebench validate gains/x.json` and `--gains FILE` read them: LoadGainSet on
// the fuzzed top.json (extends against parent.json, loop.json, top.json and the shipped names).
// Input: top.json \0 parent.json (fuzz_support.hpp).
#include <cstddef>
#include <cstdint>

#include "scenarios/reader/scenario.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cranebench;
  fuzz::WriteTopAndParent(fuzz::Segments(data, size, 2));
  const fuzz::Workspace& ws = fuzz::Workspace::Get();
  fuzz::ExpectInputErrors([&] { (void)LoadGainSet(ws.Path("top.json").string()); });
  return 0;
}
