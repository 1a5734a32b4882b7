// Reading files and outputs back: the bytes of a file, the entries of a directory, a metrics
// document without its wall times.
#pragma once

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace cranebench::test_support {

// The bytes of a file ("" when it cannot be read).
inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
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
