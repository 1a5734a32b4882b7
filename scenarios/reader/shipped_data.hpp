// The shipped scenarios and gain sets, and the one rule by which every input names a file: a
// bare name, with no '/' and no ".json" suffix ("harsh", "retuned"), is a shipped file of the kind
// the place expects (scenarios/<name>.json or scenarios/gains/<name>.json); anything else is a
// path, relative to the folder of the file that holds the reference (or to the working directory
// on the command line) unless absolute. `extends`, a scenario's "gains", a sweep's "base" and
// "gains", `run`'s arguments and `--gains` all follow it. The names of each kind are the files of
// its folder: nothing here lists them by hand but the paper set, which is a choice, not a listing.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cranebench {

// The folder of the shipped files and why it is the one: the first of $CRANEBENCH_DATA_DIR if set
// and not empty; an installed binary's data folder, <executable's folder>/../share/cranebench, if
// it exists; the source tree's scenarios/ folder (compiled in: a binary in its build tree).
struct ShippedDataFolder {
  enum class Origin { kEnvironment, kInstalled, kSourceTree };
  std::filesystem::path path;
  Origin origin = Origin::kSourceTree;
};
ShippedDataFolder FindShippedDataFolder();
std::filesystem::path ShippedDataDir();  // FindShippedDataFolder().path

enum class ShippedKind { kScenario, kGainSet };

// The shipped names of that kind: every *.json entry but a directory and the JSON Schemas
// (*.schema.json) of its folder (scenarios: the data folder, gain sets: its gains/), sorted.
std::vector<std::string> ShippedNames(ShippedKind kind);
std::vector<std::string> ShippedScenarioNames();  // ShippedNames(kScenario)
std::vector<std::string> ShippedGainSetNames();   // ShippedNames(kGainSet)
// The paper set, in the order of the paper's conditions: c1-waves … harsh (what `run` runs
// without arguments; the other shipped scenarios, rig-harsh, are not the paper's).
std::vector<std::string> PaperScenarioNames();

bool IsShippedName(std::string_view ref);
// The shipped file of that name, when it is a regular file (a name too long for the file system
// is unknown).
std::optional<std::filesystem::path> FindShipped(std::string_view name, ShippedKind kind);
// "a, b, c": the shipped names of that kind, for messages.
std::string ShippedNameList(ShippedKind kind);
// What is wrong with the folder of that kind, when something is, in words naming the folder and
// why it is the one in use: "the data folder 'x' (from CRANEBENCH_DATA_DIR, relative to the
// working directory '/w') does not exist", "... holds no scenario (*.json)", "... has no gains/
// folder".
std::optional<std::string> ShippedFolderProblem(ShippedKind kind);
// Why a bare name is refused, the real cause first: the shipped file of that name is there but not
// a regular file ("'/d/c1-waves.json' in the data folder '/d' (from CRANEBENCH_DATA_DIR) is not a
// regular file (a FIFO or pipe)"); the folder is unusable (ShippedFolderProblem); else "unknown
// shipped scenario 'x' (shipped: c1-waves, ...; a file needs a '/' or a .json suffix)", "unknown
// gain set 'x' (shipped: paper, ...)", with "; 'paper' is a shipped gain set, not a scenario" when
// the name is one of the other kind.
std::string UnknownShippedReason(std::string_view name, ShippedKind kind);
// The file a reference names (see the top of this file), whether or not it exists.
std::filesystem::path ResolveReference(const std::string& ref,
                                       const std::filesystem::path& base_dir, ShippedKind kind);

}  // namespace cranebench
