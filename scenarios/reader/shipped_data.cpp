#include "scenarios/reader/shipped_data.hpp"

#include "json/json_document.hpp"

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <system_error>

#include "json/json_support.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;

// The executable, links resolved (/proc/self/exe); empty when unknown.
const fs::path& Executable() {
  static const fs::path exe = [] {
    std::error_code error;
    fs::path path = fs::read_symlink("/proc/self/exe", error);
    return error ? fs::path() : path;
  }();
  return exe;
}

// The data folder of an installed binary: CRANEBENCH_INSTALL_DATA_RELATIVE (the install's data
// folder relative to its bin folder, "../share/cranebench" with GNUInstallDirs' defaults) from the
// folder of the running executable, when that folder exists. /proc/self/exe has the symbolic links
// resolved, so a link to the binary finds the data of the binary it points to. Looked up once.
const std::optional<fs::path>& InstalledDataDir() {
  static const std::optional<fs::path> dir = []() -> std::optional<fs::path> {
    if (Executable().empty()) return std::nullopt;
    const fs::path data =
        (Executable().parent_path() / CRANEBENCH_INSTALL_DATA_RELATIVE).lexically_normal();
    std::error_code error;
    if (!fs::is_directory(data, error)) return std::nullopt;
    return data;
  }();
  return dir;
}

fs::path KindDir(ShippedKind kind) {
  return kind == ShippedKind::kGainSet ? ShippedDataDir() / "gains" : ShippedDataDir();
}

std::string_view KindWord(ShippedKind kind) {
  return kind == ShippedKind::kGainSet ? "gain set" : "scenario";
}

std::string Quoted(const fs::path& path) {
  return "'" + path.string() + "'";
}

// "the data folder '/d' (from CRANEBENCH_DATA_DIR)": which folder, and why that one.
std::string DescribeDataFolder() {
  const ShippedDataFolder folder = FindShippedDataFolder();
  std::string why;
  switch (folder.origin) {
    case ShippedDataFolder::Origin::kEnvironment:
      why = "from CRANEBENCH_DATA_DIR";
      if (folder.path.is_relative()) {
        std::error_code error;
        const fs::path cwd = fs::current_path(error);
        why += ", relative to the working directory" + (error ? "" : " " + Quoted(cwd));
      }
      break;
    case ShippedDataFolder::Origin::kInstalled:
      why = "the installed one, beside the binary " + Quoted(Executable());
      break;
    case ShippedDataFolder::Origin::kSourceTree:
      why = "the source tree's, compiled in: CRANEBENCH_DATA_DIR is unset and there is no " +
            std::string(CRANEBENCH_INSTALL_DATA_RELATIVE) + " beside the binary" +
            (Executable().empty() ? "" : " " + Quoted(Executable()));
      break;
  }
  return "the data folder " + Quoted(folder.path) + " (" + why + ")";
}

// Why the entry `path` cannot be read as a file, in the loader's words ("is not a regular file (a
// FIFO or pipe)", "cannot be opened: Permission denied"), or nullopt when nothing is there or it is
// a readable file.
std::optional<std::string> NotAFile(const fs::path& path) {
  std::error_code error;
  const fs::file_status link = fs::symlink_status(path, error);
  if (!fs::exists(link)) return std::nullopt;
  if (fs::is_directory(path, error)) return std::string("is a directory, not a file");
  if (fs::is_symlink(link) && !fs::exists(path, error)) {
    return "is a symbolic link to " + Quoted(fs::read_symlink(path, error)) +
           ", which does not exist";
  }
  // Opened as the loader opens it (non-blocking: a FIFO cannot hang this), not read: at most 0
  // bytes are asked for.
  const FileText text = ReadFileText(path, 0);
  if (!text.cannot_open) return std::nullopt;
  constexpr std::string_view kNotRegular = "not a regular file";
  if (text.error.rfind(kNotRegular, 0) == 0) return "is " + text.error;
  return "cannot be opened: " + text.error;
}

bool IsSchema(const fs::path& file) {
  return file.stem().extension() == ".schema";
}

}  // namespace

ShippedDataFolder FindShippedDataFolder() {
  if (const char* dir = std::getenv("CRANEBENCH_DATA_DIR"); dir != nullptr && *dir != '\0') {
    return {dir, ShippedDataFolder::Origin::kEnvironment};
  }
  if (const auto& installed = InstalledDataDir()) {
    return {*installed, ShippedDataFolder::Origin::kInstalled};
  }
  return {fs::path(CRANEBENCH_SOURCE_DIR) / "scenarios", ShippedDataFolder::Origin::kSourceTree};
}

fs::path ShippedDataDir() {
  return FindShippedDataFolder().path;
}

std::vector<std::string> ShippedNames(ShippedKind kind) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(KindDir(kind), ec)) {
    const fs::path& file = entry.path();
    std::error_code type_error;
    if (file.extension() != ".json" || IsSchema(file) || entry.is_directory(type_error)) continue;
    out.push_back(file.stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> ShippedScenarioNames() {
  return ShippedNames(ShippedKind::kScenario);
}

std::vector<std::string> ShippedGainSetNames() {
  return ShippedNames(ShippedKind::kGainSet);
}

std::vector<std::string> PaperScenarioNames() {
  return {"c1-waves", "c2-uncertainty", "c3-initial-swing", "c4-impact", "harsh"};
}

bool IsShippedName(std::string_view ref) {
  return IsBareName(ref);
}

std::optional<fs::path> FindShipped(std::string_view name, ShippedKind kind) {
  if (name.empty() || !IsShippedName(name)) return std::nullopt;
  const fs::path p = KindDir(kind) / (std::string(name) + ".json");
  if (IsSchema(p)) return std::nullopt;
  std::error_code error;  // a name longer than NAME_MAX is unknown, not a filesystem_error
  if (fs::is_regular_file(p, error)) return p;
  return std::nullopt;
}

std::string ShippedNameList(ShippedKind kind) {
  std::string list;
  for (const std::string& n : ShippedNames(kind)) list += (list.empty() ? "" : ", ") + n;
  return list;
}

std::optional<std::string> ShippedFolderProblem(ShippedKind kind) {
  const fs::path data = ShippedDataDir();
  std::error_code error;
  const fs::file_status status = fs::status(data, error);
  if (!fs::exists(status)) {
    return DescribeDataFolder() + (error && error != std::errc::no_such_file_or_directory
                                       ? " cannot be read: " + error.message()
                                       : std::string(" does not exist"));
  }
  if (!fs::is_directory(status)) return DescribeDataFolder() + " is not a folder";
  const fs::path dir = KindDir(kind);
  if (kind == ShippedKind::kGainSet && !fs::is_directory(dir, error)) {
    return DescribeDataFolder() + " has no gains/ folder";
  }
  fs::directory_iterator listing(dir, error);
  if (error) {
    return DescribeDataFolder() + (kind == ShippedKind::kGainSet ? ": its gains/ folder" : "") +
           " cannot be read: " + error.message();
  }
  if (ShippedNames(kind).empty()) {
    return DescribeDataFolder() + (kind == ShippedKind::kGainSet ? ": its gains/ folder" : "") +
           " holds no " + std::string(KindWord(kind)) + " (*.json)";
  }
  return std::nullopt;
}

fs::path ResolveReference(const std::string& ref, const fs::path& base_dir, ShippedKind kind) {
  if (IsShippedName(ref)) return KindDir(kind) / (ref + ".json");
  const fs::path path(ref);
  return base_dir.empty() || path.is_absolute() ? path : base_dir / path;
}

std::string UnknownShippedReason(std::string_view name, ShippedKind kind) {
  const std::string quoted = Quote(name);  // a hostile 10 MB name is clipped
  const std::string what = "shipped " + std::string(KindWord(kind)) + " " + quoted;
  if (!name.empty() && IsShippedName(name)) {
    const fs::path file = KindDir(kind) / (std::string(name) + ".json");
    if (const std::optional<std::string> why = NotAFile(file); why && !IsSchema(file)) {
      return what + ": " + Quoted(file) + " in " + DescribeDataFolder() + " " + *why;
    }
  }
  if (const std::optional<std::string> problem = ShippedFolderProblem(kind)) {
    return "unknown " + what + ": " + *problem;
  }
  const ShippedKind other =
      kind == ShippedKind::kGainSet ? ShippedKind::kScenario : ShippedKind::kGainSet;
  const std::string other_kind =
      FindShipped(name, other) ? "; " + quoted + " is a shipped " + std::string(KindWord(other)) +
                                     ", not a " + std::string(KindWord(kind))
                               : "";
  if (kind == ShippedKind::kGainSet) {
    return "unknown gain set " + quoted + " (shipped: " + ShippedNameList(kind) + other_kind + ")";
  }
  return "unknown shipped scenario " + quoted + " (shipped: " + ShippedNameList(kind) +
         "; a file needs a '/' or a .json suffix" + other_kind + ")";
}

}  // namespace cranebench
