// Reading files and outputs back: the bytes of a file, the entries of a directory, a metrics
// document without its wall times.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cranebench::test_support {

// The bytes of a file ("" when it cannot be read).
inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// Every entry below `dir`, recursively: relative path -> the file's bytes, or "<dir>" for a folder.
// Empty when `dir` does not exist. Two snapshots compare equal when the folders hold the same names
// and the same bytes (a temporary or a staged folder left behind shows).
inline std::map<std::string, std::string> TreeContents(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  if (!std::filesystem::exists(dir)) return out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    out[std::filesystem::relative(e.path(), dir).string()] =
        e.is_directory() ? "<dir>" : ReadText(e.path());
  }
  return out;
}

// The relative paths of every entry below `dir`, sorted (TreeContents' keys).
inline std::vector<std::string> TreeNames(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  if (!std::filesystem::exists(dir)) return names;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    names.push_back(std::filesystem::relative(e.path(), dir).string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The names of the entries of a directory (not recursive).
inline std::set<std::string> Entries(const std::filesystem::path& directory) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    names.insert(entry.path().filename().string());
  }
  return names;
}

// The document without its wall-time members ("timing"), which differ between identical runs.
inline nlohmann::json WithoutTiming(nlohmann::json doc) {
  if (doc.is_object()) {
    doc.erase("timing");
    for (auto& [key, value] : doc.items()) value = WithoutTiming(value);
  } else if (doc.is_array()) {
    for (nlohmann::json& value : doc) value = WithoutTiming(value);
  }
  return doc;
}

}  // namespace cranebench::test_support
