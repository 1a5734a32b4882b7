// Control laws loaded from shared libraries through the C interface (include/cranebench/law.h,
// docs/writing-a-law.md): finding a library by path or name, the checks it must pass before its
// code runs (who may write it, the ABI version and struct sizes, a well-formed description), its
// row in the law table, its gain fields as a field table (core/fields.hpp) and its traced signals.
//
// A law is found, wherever a controller name is accepted, as
//   - a built-in law's or an already loaded law's name;
//   - a path (a name with a '/' or ending in ".so"), relative to the folder of the file that
//     names it (the working directory on the command line);
//   - a name `<name>` for which `<dir>/<name>.so` exists in a folder of CRANEBENCH_LAW_PATH
//     (':'-separated, searched first) or the installed laws folder <prefix>/lib/cranebench/laws.
// A library is refused unless it and every folder above it can be written by its owner alone
// (group and others without write permission; a folder with the sticky bit, such as /tmp, is
// fine) and that owner is the user running cranebench or root: ssh's rule for keys, since loading
// a library runs its code. Loaded laws are never unloaded.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "controllers/law_table.hpp"
#include "core/fields.hpp"
#include "core/types.hpp"

struct cranebench_law;

namespace cranebench {

// One gain field of a loaded law, as a field table entry: the key, unit, doc, range (kBounded),
// tunable. Its values take one slot (scalar) or two (per axis, x then y).
struct PluginField {
  FieldSpec spec;
  bool per_axis = false;
  std::size_t slot = 0;  // the first of its slots in the gain vector
};

// One traced signal: the dataset law_signals/<name>, `columns` values per sample starting at
// `offset` in the signal vector.
struct PluginSignal {
  std::string_view name, unit, doc;
  std::vector<std::string_view> columns;  // column names: the name, or name_0, name_1, ...
  std::size_t offset = 0;
};

struct PluginLaw {
  const cranebench_law* api = nullptr;
  std::filesystem::path path;  // canonical
  std::vector<PluginField> fields;
  std::vector<double> default_gains;  // one per slot
  std::vector<PluginSignal> signals;
  std::size_t signal_values = 0;  // the sum of the signals' columns
  std::size_t memory_size = 0;
  std::vector<std::string> column_names;  // owns PluginSignal::columns' text
  // One of the laws shipped with cranebench (ShippedLawNames), loaded from cranebench's own laws
  // folder: part of the tool, it runs in process like a built-in law unless --isolate.
  bool shipped = false;
};

// The laws shipped with cranebench as law libraries (laws/): "lqr", "shaped-pd".
std::span<const std::string_view> ShippedLawNames();

// The folders searched for a law by name, in order: CRANEBENCH_LAW_PATH's, then cranebench's own
// laws folders: the one beside this executable's folder (<exe>/../lib/cranebench/laws: the
// installed prefix's, or build/lib/cranebench/laws for build/cli/cranebench), the build tree's
// (so that the tests of a build, which are not in cli/, find the shipped laws of that build), and
// that of the configured install prefix.
std::vector<std::filesystem::path> LawSearchPath();

// A built-in or loaded law's name, a path, or an installed name (see the top of this file) to the
// law: kFound; kUnknown when no library has that name (`reason`: UnknownControllerReason and
// where laws are looked for); kRefused when a library was found but not loaded (`reason` names
// the library and what is wrong with it).
enum class LawLookup { kFound, kUnknown, kRefused };
LawLookup LookUpControlLaw(std::string_view name, const std::filesystem::path& base_dir,
                           ControlLaw* law, std::string* reason);
// LookUpControlLaw(...) == kFound.
bool ResolveControlLaw(std::string_view name, const std::filesystem::path& base_dir,
                       ControlLaw* law, std::string* reason);

// Every library on the search path (`cranebench list`, `schema`): loaded, or why not.
struct FoundLaw {
  std::filesystem::path path;
  const LawSpec* spec = nullptr;  // null when refused
  std::string error;
};
std::vector<FoundLaw> DiscoverLaws();

// The reason a library at `path` may not be loaded because of who can write it, or "".
std::string UnsafeLibraryReason(const std::filesystem::path& path);

// The gain fields of a loaded law as a table over its gain vector (one double per slot), for the
// generic reader and CheckTableRanges: a per-axis field is visited as a Vec2 view of its slots.
struct PluginGainTable {
  const PluginLaw* law;
  template <class Values, class Visitor>
  void operator()(Values& values, Visitor&& visit) const {
    for (const PluginField& f : law->fields) {
      if (f.per_axis) {
        using View =
            std::conditional_t<std::is_const_v<Values>, Eigen::Map<const Vec2>, Eigen::Map<Vec2>>;
        View axes(values.data() + f.slot);
        visit(f.spec, axes);
      } else {
        visit(f.spec, values[f.slot]);
      }
    }
  }
};

}  // namespace cranebench
