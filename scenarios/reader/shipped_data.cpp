#include "scenarios/reader/shipped_data.hpp"

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <system_error>

namespace cranebench {
namespace {

std::filesystem::path KindDir(ShippedKind kind) {
  return kind == ShippedKind::kGainSet ? ShippedDataDir() / "gains" : ShippedDataDir();
}

// The data folder of an installed binary: CRANEBENCH_INSTALL_DATA_RELATIVE (the install's data
// folder relative to its bin folder, "../share/cranebench" with GNUInstallDirs' defaults) from the
// folder of the running executable, when that folder exists. /proc/self/exe has the symbolic links
// resolved, so a link to the binary finds the data of the binary it points to. Looked up once.
const std::optional<std::filesystem::path>& InstalledDataDir() {
  static const std::optional<std::filesystem::path> dir =
      []() -> std::optional<std::filesystem::path> {
    std::error_code error;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
    if (error || exe.empty()) return std::nullopt;
    const std::filesystem::path data =
        (exe.parent_path() / CRANEBENCH_INSTALL_DATA_RELATIVE).lexically_normal();
    if (!std::filesystem::is_directory(data, error)) return std::nullopt;
    return data;
  }();
  return dir;
}

}  // namespace

std::filesystem::path ShippedDataDir() {
  if (const char* dir = std::getenv("CRANEBENCH_DATA_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  if (const auto& installed = InstalledDataDir()) return *installed;
  return std::filesystem::path(CRANEBENCH_SOURCE_DIR) / "scenarios";
}

std::vector<std::string> ShippedScenarioNames() {
  return {"c1-waves", "c2-uncertainty", "c3-initial-swing", "c4-impact", "harsh"};
}

std::vector<std::string> ShippedGainSetNames() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& entry :
       std::filesystem::directory_iterator(KindDir(ShippedKind::kGainSet), ec)) {
    if (entry.path().extension() == ".json") out.push_back(entry.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool IsShippedName(std::string_view ref) {
  const bool json_suffix = ref.size() > 5 && ref.substr(ref.size() - 5) == ".json";
  return ref.find('/') == std::string_view::npos && !json_suffix;
}

std::optional<std::filesystem::path> FindShipped(std::string_view name, ShippedKind kind) {
  if (name.empty() || !IsShippedName(name)) return std::nullopt;
  const std::filesystem::path p = KindDir(kind) / (std::string(name) + ".json");
  std::error_code error;  // a name longer than NAME_MAX is unknown, not a filesystem_error
  if (std::filesystem::is_regular_file(p, error)) return p;
  return std::nullopt;
}

std::string ShippedNameList(ShippedKind kind) {
  const std::vector<std::string> names =
      kind == ShippedKind::kGainSet ? ShippedGainSetNames() : ShippedScenarioNames();
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  return list;
}

std::filesystem::path ResolveReference(const std::string& ref,
                                       const std::filesystem::path& base_dir, ShippedKind kind) {
  if (IsShippedName(ref)) return KindDir(kind) / (ref + ".json");
  const std::filesystem::path path(ref);
  return base_dir.empty() || path.is_absolute() ? path : base_dir / path;
}

std::string UnknownShippedReason(std::string_view name, ShippedKind kind) {
  const std::string quoted = "'" + std::string(name) + "'";
  if (kind == ShippedKind::kGainSet) {
    return "unknown gain set " + quoted + " (shipped: " + ShippedNameList(kind) + ")";
  }
  return "unknown shipped scenario " + quoted + " (shipped: " + ShippedNameList(kind) +
         "; a file needs a '/' or a .json suffix)";
}

}  // namespace cranebench
