// `--set /pointer=value` on any JSON document: ParseJson of segment [0], then ApplySetOverride
// (the provenance-tracking overload the loader uses) for each further segment. Invariant checked
// besides the finding policy: a document changed by --set still serializes and parses back to the
// same value through ParseJson (--set cannot build a document the reader would refuse, e.g. one
// deeper than kMaxJsonDepth).
// Input: document \0 assignment \0 assignment ... (fuzz_support.hpp).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <typeinfo>

#include "json/json_document.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cranebench;
  const auto segments = fuzz::Segments(data, size, 1 + fuzz::kMaxSetOverrides);
  fuzz::ExpectInputErrors([&] {
    JsonDocument doc;
    doc.file = "fuzz.json";
    doc.root = ParseJson(segments[0], doc.file);
    for (std::size_t i = 1; i < segments.size(); ++i) {
      try {
        ApplySetOverride(doc, segments[i]);
      } catch (const InputError&) {
        continue;  // a refused override leaves the document usable: try the next one
      }
      // Outside the policy's InputError catch: a refusal here breaks the invariant.
      std::string text;
      bool same = false;
      try {
        text = doc.root.dump();
        same = ParseJson(text, "round-trip") == doc.root;
      } catch (const std::exception& e) {
        fuzz::UnexpectedException(
            typeid(e).name(),
            (std::string("--set result does not round-trip: ") + e.what()).c_str());
      }
      if (!same)
        fuzz::UnexpectedException("invariant",
                                  ("--set result changed in a round trip: " + text).c_str());
    }
  });
  return 0;
}
