// The shipped scenarios and gain sets, and the one rule by which every input names a file: a
// bare name, with no '/' and no ".json" suffix ("harsh", "retuned"), is a shipped file of the kind
// the place expects (scenarios/<name>.json or scenarios/gains/<name>.json); anything else is a
// path, relative to the folder of the file that holds the reference (or to the working directory
// on the command line) unless absolute. `extends`, a scenario's "gains", a sweep's "base" and
// "gains", `run`'s arguments and `--gains` all follow it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cranebench {

// The folder of the shipped files, the first of: $CRANEBENCH_DATA_DIR if set and not empty; an
// installed binary's data folder, <executable's folder>/../share/cranebench, if it exists; the
// source tree's scenarios/ folder (compiled in: a binary in its build tree).
std::filesystem::path ShippedDataDir();
// The shipped paper set, in the order of the paper's conditions: c1-waves … harsh.
std::vector<std::string> ShippedScenarioNames();
// Every *.json file in scenarios/gains/, by name, sorted.
std::vector<std::string> ShippedGainSetNames();

enum class ShippedKind { kScenario, kGainSet };

bool IsShippedName(std::string_view ref);
// The shipped file of that name, when it exists (a name too long for the file system is unknown).
std::optional<std::filesystem::path> FindShipped(std::string_view name, ShippedKind kind);
// "a, b, c": the shipped names of that kind, for messages.
std::string ShippedNameList(ShippedKind kind);
// Why a bare name is refused: "unknown shipped scenario 'x' (shipped: c1-waves, ...; a file needs
// a '/' or a .json suffix)", "unknown gain set 'x' (shipped: paper, ...)".
std::string UnknownShippedReason(std::string_view name, ShippedKind kind);
// The file a reference names (see the top of this file), whether or not it exists.
std::filesystem::path ResolveReference(const std::string& ref,
                                       const std::filesystem::path& base_dir, ShippedKind kind);

}  // namespace cranebench
