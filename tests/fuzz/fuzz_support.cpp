#include "tests/fuzz/fuzz_support.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "scenarios/reader/scenario.hpp"

namespace cranebench::fuzz {

namespace fs = std::filesystem;

std::vector<std::string_view> Segments(const std::uint8_t* data, std::size_t size,
                                       std::size_t max_segments) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (out.size() + 1 < max_segments) {
    const std::size_t nul = text.find('\0', start);
    if (nul == std::string_view::npos) break;
    out.push_back(text.substr(start, nul - start));
    start = nul + 1;
  }
  out.push_back(text.substr(start));
  return out;
}

namespace {

void WriteFile(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) throw std::runtime_error("fuzz workspace: cannot write " + path.string());
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("fuzz workspace: cannot read " + path.string());
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

Workspace& Workspace::Get() {
  static Workspace workspace;
  return workspace;
}

Workspace::Workspace() {
  // A RAM file system when there is one: two files are rewritten per execution, and truncating a
  // file on a disk (ext4 with discard) costs more than the loaders themselves.
  std::error_code ec;
  const fs::path base = fs::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0
                            ? fs::path("/dev/shm")
                            : fs::temp_directory_path();
  std::string pattern = (base / "cranebench-fuzz-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    std::perror("fuzz workspace: mkdtemp");
    std::abort();
  }
  dir_ = pattern;
  WriteFile(Path("loop.json"), R"({"extends": "top.json"})");
  WriteFile(Path("record.csv"), ReadFile(ShippedDataDir() / "examples" / "ss3-record.csv"));
}

Workspace::~Workspace() {
  std::error_code ignored;
  fs::remove_all(dir_, ignored);
}

void Workspace::Write(std::string_view name, std::string_view text) const {
  const fs::path path = Path(name);
  if (text.empty()) {
    std::error_code ignored;
    fs::remove(path, ignored);
    return;
  }
  WriteFile(path, text);
}

void WriteTopAndParent(const std::vector<std::string_view>& segments) {
  const Workspace& ws = Workspace::Get();
  ws.Write("top.json", segments.empty() ? std::string_view() : segments[0]);
  ws.Write("parent.json", segments.size() < 2 ? std::string_view() : segments[1]);
}

void UnexpectedException(const char* type, const char* what) {
  std::fprintf(stderr, "FINDING: unexpected exception %s: %s\n", type, what);
  std::abort();
}

}  // namespace cranebench::fuzz
