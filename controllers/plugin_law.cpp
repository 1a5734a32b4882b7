#include "controllers/plugin_law.hpp"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>

#include "controllers/controller.hpp"
#include "core/format.hpp"
#include "cranebench/law.h"

namespace cranebench {
namespace {

constexpr std::size_t kMaxNameLength = 64;
constexpr std::uint32_t kMaxFields = 64;
constexpr std::uint32_t kMaxSignals = 32;
constexpr std::uint32_t kMaxSignalColumns = 16;
constexpr std::size_t kMaxMemoryBytes = std::size_t{1} << 20;

// Why `text` is not a name of [a-z0-9] and `extra`, 1-64 characters; "" when it is.
constexpr std::string_view kKeyCharacters = "_ABCDEFGHIJKLMNOPQRSTUVWXYZ";
std::string NameProblem(const char* text, std::string_view extra) {
  if (text == nullptr) return "is null";
  const std::string_view s(text);
  if (s.empty() || s.size() > kMaxNameLength)
    return "'" + std::string(s) + "' is not 1-64 characters";
  for (const char c : s) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || extra.find(c) != std::string_view::npos;
    if (!ok) {
      const std::string allowed =
          extra == kKeyCharacters ? "A-Za-z0-9_" : "a-z0-9" + std::string(extra);
      return "'" + std::string(s) + "' has a character outside [" + allowed + "]";
    }
  }
  return "";
}

std::string_view TextOr(const char* text, std::string_view fallback) {
  return text == nullptr ? fallback : std::string_view(text);
}

// The description's checks: everything the host relies on before it calls the law. A refusal
// throws std::runtime_error with the reason.
void Require(bool condition, const std::string& reason) {
  if (!condition) throw std::runtime_error(reason);
}

void CheckSizes(const cranebench_law& law) {
  Require(law.abi_version == CRANEBENCH_LAW_ABI_VERSION,
          "built for ABI version " + std::to_string(law.abi_version) + ", this cranebench has " +
              std::to_string(CRANEBENCH_LAW_ABI_VERSION) +
              " (rebuild it against this version's "
              "cranebench/law.h)");
  const struct {
    const char* what;
    std::uint32_t theirs;
    std::size_t ours;
  } sizes[] = {
      {"cranebench_law", law.law_size, sizeof(cranebench_law)},
      {"cranebench_field", law.field_size, sizeof(cranebench_field)},
      {"cranebench_signal", law.signal_size, sizeof(cranebench_signal)},
      {"cranebench_init_args", law.init_args_size, sizeof(cranebench_init_args)},
      {"cranebench_measurement", law.measurement_size, sizeof(cranebench_measurement)},
      {"cranebench_reference", law.reference_size, sizeof(cranebench_reference)},
      {"cranebench_output", law.output_size, sizeof(cranebench_output)},
  };
  for (const auto& s : sizes) {
    Require(s.theirs == s.ours, std::string("built with sizeof(") + s.what +
                                    ") = " + std::to_string(s.theirs) + ", this cranebench has " +
                                    std::to_string(s.ours) +
                                    " (rebuild it against this version's cranebench/law.h)");
  }
}

void ReadFields(const cranebench_law& law, PluginLaw* out) {
  Require(law.field_count <= kMaxFields,
          "declares " + std::to_string(law.field_count) + " gain fields (at most 64)");
  Require(law.field_count == 0 || law.fields != nullptr, "fields is null");
  std::set<std::string_view> keys;
  std::size_t slot = 0;
  for (std::uint32_t i = 0; i < law.field_count; ++i) {
    const cranebench_field& f = law.fields[i];
    const std::string where =
        "field " + std::to_string(i) + " (" + std::string(TextOr(f.key, "null")) + "): ";
    const std::string bad_key = NameProblem(f.key, kKeyCharacters);
    Require(bad_key.empty(), where + "key " + bad_key);
    Require(keys.insert(f.key).second, where + "key listed twice");
    Require(f.shape == CRANEBENCH_SCALAR || f.shape == CRANEBENCH_PER_AXIS,
            where + "shape must be CRANEBENCH_SCALAR or CRANEBENCH_PER_AXIS");
    Require(!std::isnan(f.minimum) && !std::isnan(f.maximum) && f.minimum <= f.maximum,
            where + "minimum and maximum must be numbers with minimum <= maximum");
    PluginField field;
    field.per_axis = f.shape == CRANEBENCH_PER_AXIS;
    field.slot = slot;
    field.spec = Field(f.key, TextOr(f.doc, ""))
                     .Unit(TextOr(f.unit, "-"))
                     .Range(Bounded(f.minimum, f.minimum_exclusive != 0, f.maximum,
                                    f.maximum_exclusive != 0))
                     .Laws(0);
    if (f.tunable != 0) {
      field.spec = field.spec.Tunable();
    } else {
      field.spec = field.spec.NotTunable("is declared not tunable by the law");
    }
    const int width = field.per_axis ? 2 : 1;
    for (int k = 0; k < width; ++k) {
      const std::string violation = FieldRuleViolation(field.spec.rule, f.default_value[k]);
      Require(violation.empty(), where + "default " + violation);
      out->default_gains.push_back(f.default_value[k]);
    }
    slot += static_cast<std::size_t>(width);
    out->fields.push_back(field);
  }
}

void ReadSignals(const cranebench_law& law, PluginLaw* out) {
  Require(law.signal_count <= kMaxSignals,
          "declares " + std::to_string(law.signal_count) + " signals (at most 32)");
  Require(law.signal_count == 0 || law.signals != nullptr, "signals is null");
  std::set<std::string_view> names;
  // Column names first, so the views into them stay put.
  out->column_names.reserve(std::size_t{law.signal_count} * kMaxSignalColumns);
  for (std::uint32_t i = 0; i < law.signal_count; ++i) {
    const cranebench_signal& s = law.signals[i];
    const std::string where =
        "signal " + std::to_string(i) + " (" + std::string(TextOr(s.name, "null")) + "): ";
    const std::string bad_name = NameProblem(s.name, kKeyCharacters);
    Require(bad_name.empty(), where + "name " + bad_name);
    Require(names.insert(s.name).second, where + "name listed twice");
    Require(s.columns >= 1 && s.columns <= kMaxSignalColumns, where + "columns must be 1-16");
    PluginSignal signal;
    signal.name = s.name;
    signal.unit = TextOr(s.unit, "-");
    signal.doc = TextOr(s.doc, "");
    signal.offset = out->signal_values;
    for (std::uint32_t c = 0; c < s.columns; ++c) {
      out->column_names.push_back(s.columns == 1 ? std::string(s.name)
                                                 : std::string(s.name) + "_" + std::to_string(c));
      signal.columns.push_back(out->column_names.back());
    }
    out->signal_values += s.columns;
    out->signals.push_back(std::move(signal));
  }
}

// cranebench's own laws folders, in the order they are searched (see LawSearchPath).
std::vector<std::filesystem::path> OwnLawFolders() {
  std::vector<std::filesystem::path> dirs;
  const auto add = [&dirs](const std::filesystem::path& dir) {
    if (std::find(dirs.begin(), dirs.end(), dir) == dirs.end()) dirs.push_back(dir);
  };
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec && exe.has_parent_path()) add(exe.parent_path().parent_path() / "lib/cranebench/laws");
    // The build tree's before the configured prefix's: a test binary of a build must find the laws
    // of that build, not an older installed copy. An installed binary finds its own first, beside
    // it.
#ifdef CRANEBENCH_BUILD_LAW_DIR
  add(CRANEBENCH_BUILD_LAW_DIR);
#endif
#ifdef CRANEBENCH_INSTALLED_LAW_DIR
  add(CRANEBENCH_INSTALLED_LAW_DIR);
#endif
  return dirs;
}

constexpr std::string_view kShippedLaws[] = {"lqr", "shaped-pd"};

// Whether `canonical` is a shipped law's library in one of cranebench's own laws folders.
bool IsShippedLibrary(const std::filesystem::path& canonical, std::string_view name) {
  if (std::find(std::begin(kShippedLaws), std::end(kShippedLaws), name) == std::end(kShippedLaws)) {
    return false;
  }
  if (canonical.filename() != std::string(name) + ".so") return false;
  for (const std::filesystem::path& dir : OwnLawFolders()) {
    std::error_code ec;
    if (std::filesystem::equivalent(dir, canonical.parent_path(), ec) && !ec) return true;
  }
  return false;
}

// Loaded laws: their descriptions (stable addresses) and the path each was loaded from.
struct Loaded {
  std::mutex mutex;
  std::deque<PluginLaw> laws;
};
Loaded& TheLoaded() {
  static Loaded loaded;
  return loaded;
}

// dlopen + the checks; the caller holds the lock. Throws std::runtime_error with the reason.
const LawSpec& LoadLocked(const std::filesystem::path& canonical) {
  Loaded& loaded = TheLoaded();
  for (const PluginLaw& law : loaded.laws) {
    if (law.path == canonical) return *FindLaw(law.api->name);
  }
  const std::string unsafe = UnsafeLibraryReason(canonical);
  Require(unsafe.empty(), unsafe);
  // RTLD_LOCAL: two laws may define the same symbols. Never dlclose'd: the table points into it.
  void* handle = dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw std::runtime_error(why == nullptr ? "cannot be loaded" : why);
  }
  using Entry = const cranebench_law* (*)();
  void* symbol = dlsym(handle, CRANEBENCH_LAW_ENTRY_NAME);
  Require(symbol != nullptr,
          "exports no function " CRANEBENCH_LAW_ENTRY_NAME " (is it a cranebench law?)");
  Entry entry;
  static_assert(sizeof entry == sizeof symbol);
  std::memcpy(&entry, &symbol, sizeof entry);
  const cranebench_law* api = entry();
  Require(api != nullptr, CRANEBENCH_LAW_ENTRY_NAME "() returned null");
  CheckSizes(*api);
  const std::string bad_name = NameProblem(api->name, "-");
  Require(bad_name.empty(), "name " + bad_name);
  const LawSpec* existing = FindLaw(api->name);
  if (existing != nullptr) {
    Require(existing->plugin != nullptr,
            "is named '" + std::string(api->name) + "', the name of a built-in law");
    throw std::runtime_error("is named '" + std::string(api->name) +
                             "', a law already loaded from " + existing->plugin->path.string());
  }
  Require(api->init != nullptr && api->step != nullptr, "init or step is null");
  Require(api->memory_size <= kMaxMemoryBytes,
          "asks for " + std::to_string(api->memory_size) + " bytes of memory (at most 1 MiB)");

  PluginLaw law;
  law.api = api;
  law.path = canonical;
  law.memory_size = api->memory_size;
  law.shipped = IsShippedLibrary(canonical, api->name);
  ReadFields(*api, &law);
  ReadSignals(*api, &law);
  loaded.laws.push_back(std::move(law));
  const PluginLaw& stored = loaded.laws.back();

  LawSpec spec;
  spec.name = api->name;
  spec.description = TextOr(api->description, "");
  spec.adaptive = false;
  spec.runs_by_default = false;
  const bool any_tunable = std::any_of(stored.fields.begin(), stored.fields.end(),
                                       [](const PluginField& f) { return f.spec.tunable; });
  spec.untunable_reason = any_tunable ? "" : "the law declares no tunable gain field";
  spec.step = nullptr;
  spec.plugin = &stored;
  spec.isolated_by_default = !stored.shipped;
  return RegisterPluginLaw(spec);
}

constexpr std::string_view kLawLibraryHint =
    "a law library is named by its path, or by <name> for <name>.so on CRANEBENCH_LAW_PATH or in "
    "the installed laws folder (`cranebench list` shows the folders)";

bool LooksLikePath(std::string_view name) {
  return name.find('/') != std::string_view::npos ||
         (name.size() > 3 && name.substr(name.size() - 3) == ".so");
}

// Loads `path`; false with "law library '<path>': <reason>".
bool LoadPath(const std::filesystem::path& path, ControlLaw* law, std::string* reason) {
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::canonical(path, ec);
  if (ec) {
    *reason = "law library '" + path.string() + "': " + ec.message();
    return false;
  }
  try {
    std::lock_guard<std::mutex> lock(TheLoaded().mutex);
    *law = LoadLocked(canonical).law;
    return true;
  } catch (const std::exception& e) {
    *reason = "law library '" + path.string() + "' refused: " + e.what();
    return false;
  }
}

}  // namespace

std::string UnsafeLibraryReason(const std::filesystem::path& path) {
  const uid_t me = geteuid();
  // The library, then every folder above it.
  for (std::filesystem::path p = path;; p = p.parent_path()) {
    struct stat st;
    if (stat(p.c_str(), &st) != 0) return "cannot stat '" + p.string() + "'";
    const bool is_dir = S_ISDIR(st.st_mode);
    const bool sticky_dir = is_dir && (st.st_mode & S_ISVTX) != 0;
    if (st.st_uid != me && st.st_uid != 0) {
      return "'" + p.string() + "' belongs to uid " + std::to_string(st.st_uid) +
             ", neither you nor root: cranebench loads only laws that you or root alone can "
             "replace";
    }
    if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0 && !sticky_dir) {
      char mode[8];
      std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
      return "'" + p.string() + "' can be written by others than its owner (mode " + mode +
             "): cranebench loads only laws that their owner alone can replace (chmod go-w)";
    }
    if (p == p.root_path() || p.parent_path() == p) break;
  }
  return "";
}

std::span<const std::string_view> ShippedLawNames() {
  return kShippedLaws;
}

std::vector<std::filesystem::path> LawSearchPath() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("CRANEBENCH_LAW_PATH"); env != nullptr) {
    std::string_view rest(env);
    while (!rest.empty()) {
      const std::size_t colon = rest.find(':');
      const std::string_view dir = rest.substr(0, colon);
      if (!dir.empty()) dirs.emplace_back(dir);
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  for (std::filesystem::path& dir : OwnLawFolders()) {
    if (std::find(dirs.begin(), dirs.end(), dir) == dirs.end()) dirs.push_back(std::move(dir));
  }
  return dirs;
}

bool ResolveControlLaw(std::string_view name, const std::filesystem::path& base_dir,
                       ControlLaw* law, std::string* reason) {
  return LookUpControlLaw(name, base_dir, law, reason) == LawLookup::kFound;
}

LawLookup LookUpControlLaw(std::string_view name, const std::filesystem::path& base_dir,
                           ControlLaw* law, std::string* reason) {
  constexpr LawLookup kFound = LawLookup::kFound, kRefused = LawLookup::kRefused;
  if (ParseControlLaw(name, law)) return kFound;
  if (LooksLikePath(name)) {
    std::filesystem::path path(name);
    if (path.is_relative() && !base_dir.empty()) path = base_dir / path;
    return LoadPath(path, law, reason) ? kFound : kRefused;
  }
  if (NameProblem(std::string(name).c_str(), "-").empty()) {
    for (const std::filesystem::path& dir : LawSearchPath()) {
      const std::filesystem::path candidate = dir / (std::string(name) + ".so");
      std::error_code ec;
      if (!std::filesystem::exists(candidate, ec)) continue;
      if (!LoadPath(candidate, law, reason)) return kRefused;
      if (LawOf(*law).name != name) {
        *reason = "law library '" + candidate.string() + "' is named '" +
                  std::string(LawOf(*law).name) + "', not '" + std::string(name) +
                  "' (an installed law's file is <name>.so)";
        return kRefused;
      }
      return kFound;
    }
  }
  *reason = UnknownControllerReason(name) + "; " + std::string(kLawLibraryHint);
  return LawLookup::kUnknown;
}

std::vector<FoundLaw> DiscoverLaws() {
  std::vector<FoundLaw> found;
  std::set<std::string> names;  // the first folder that has a name wins, as ResolveControlLaw
  for (const std::filesystem::path& dir : LawSearchPath()) {
    std::error_code ec;
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (entry.path().extension() == ".so") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const std::filesystem::path& file : files) {
      if (!names.insert(file.stem().string()).second) continue;
      FoundLaw law{file, nullptr, ""};
      ControlLaw id;
      if (LoadPath(file, &id, &law.error)) law.spec = &LawOf(id);
      found.push_back(std::move(law));
    }
  }
  return found;
}

}  // namespace cranebench
