#include "scenarios/src/json_document.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <iterator>
#include <set>
#include <system_error>
#include <utility>

namespace cranebench {
namespace {

using nlohmann::json;

// 'text', clipped: a hostile 10 MB key or value is not echoed whole into a message (a path up to
// 1 KiB is).
std::string Quote(std::string_view text) {
  constexpr std::size_t kMaxQuoted = 1024;
  if (text.size() <= kMaxQuoted) return "'" + std::string(text) + "'";
  std::size_t cut = 100;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // UTF-8
  return "'" + std::string(text.substr(0, cut)) + "...' (" + std::to_string(text.size()) +
         " bytes)";
}

// Type names as in "expected a number, got string".
std::string TypeName(const json& value) {
  switch (value.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "object";
    case json::value_t::array:
      return "array";
    case json::value_t::string:
      return "string";
    case json::value_t::boolean:
      return "boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "number";
    default:
      return "unsupported value";
  }
}

// ---------------------------------------------------------------------------------------------
// Suggestions

// Optimal string alignment distance (Levenshtein plus adjacent transpositions).
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

// The closest candidate within a third of the length, if any.
template <typename Range>
std::optional<std::string> Nearest(std::string_view word, const Range& candidates) {
  // Long keys are not worth a quadratic table; nobody mistypes a 200-character key. Nor does a
  // hostile object with a million members get a million tables.
  constexpr std::size_t kMaxLength = 128;
  constexpr std::size_t kMaxCandidates = 10000;
  if (word.size() > kMaxLength) return std::nullopt;
  if (static_cast<std::size_t>(std::distance(std::begin(candidates), std::end(candidates))) >
      kMaxCandidates) {
    return std::nullopt;
  }
  std::optional<std::string> best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& candidate_value : candidates) {
    const std::string_view candidate = candidate_value;
    if (candidate == word || candidate.size() > kMaxLength) continue;
    const std::size_t gap = candidate.size() > word.size() ? candidate.size() - word.size()
                                                           : word.size() - candidate.size();
    if (gap > std::max<std::size_t>(1, std::max(word.size(), candidate.size()) / 3)) continue;
    const std::size_t distance = EditDistance(word, candidate);
    const std::size_t limit = std::max<std::size_t>(1, std::max(word.size(), candidate.size()) / 3);
    if (distance <= limit && distance < best_distance) {
      best = std::string(candidate);
      best_distance = distance;
    }
  }
  return best;
}

std::string DidYouMean(const std::optional<std::string>& nearest) {
  return nearest ? " (did you mean " + Quote(*nearest) + "?)" : std::string();
}

template <typename Range>
std::string Suggestion(std::string_view word, const Range& candidates) {
  return DidYouMean(Nearest(word, candidates));
}

// ---------------------------------------------------------------------------------------------
// Text positions

struct LineColumn {
  std::size_t line = 1;
  std::size_t column = 1;
};

// 1-based line and column of the byte at `offset`; columns count UTF-8 characters.
LineColumn PositionOf(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  LineColumn position;
  for (std::size_t i = 0; i < offset; ++i) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte == '\n') {
      ++position.line;
      position.column = 1;
    } else if ((byte & 0xC0) != 0x80) {  // not a UTF-8 continuation byte
      ++position.column;
    }
  }
  return position;
}

std::string AtLineColumn(std::string_view text, std::size_t offset) {
  const LineColumn position = PositionOf(text, offset);
  return "at line " + std::to_string(position.line) + ", column " + std::to_string(position.column);
}

enum class TokenKind { kContainer, kKey };

// Byte offset of the n-th (0-based) container opener or object key, counted the way the parser
// reaches them. Only called for a token the parser has reached, so the prefix scanned is valid JSON
// (up to that token) and a light scan over strings and brackets is exact.
std::size_t FindNthToken(std::string_view text, TokenKind kind, std::size_t n) {
  std::vector<char> open;
  char last = 0;  // last significant character outside strings
  std::size_t seen = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      const bool is_key = !open.empty() && open.back() == '{' && (last == '{' || last == ',');
      if (kind == TokenKind::kKey && is_key && seen++ == n) return i;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\') ++i;
      }
      last = '"';
    } else if (c == '{' || c == '[') {
      if (kind == TokenKind::kContainer && seen++ == n) return i;
      open.push_back(c);
      last = c;
    } else if (c == '}' || c == ']') {
      if (!open.empty()) open.pop_back();
      last = c;
    } else if (c == ',' || c == ':') {
      last = c;
    } else if (c != ' ' && c != '\t' && c != '\n' && c != '\r') {
      last = 'v';
    }
  }
  return text.size();
}

// ---------------------------------------------------------------------------------------------
// Parsing: a SAX handler building the DOM, so that limits are checked while parsing (nlohmann's own
// parser is iterative, the handler keeps it so) and duplicate keys are seen.

class StrictDomBuilder : public json::json_sax_t {
 public:
  explicit StrictDomBuilder(std::string_view text) : text_(text) {}

  bool null() override { return Add(json(nullptr)); }
  bool boolean(bool value) override { return Add(json(value)); }
  bool number_integer(number_integer_t value) override { return Add(json(value)); }
  bool number_unsigned(number_unsigned_t value) override { return Add(json(value)); }
  bool number_float(number_float_t value, const string_t& literal) override {
    // nlohmann 3.11 reports overflowing literals itself (parse_error 406); kept for older versions.
    if (!std::isfinite(value)) {
      return Fail(CurrentPointer(), "number " + literal + " is out of range for a double");
    }
    return Add(json(value));
  }
  bool string(string_t& value) override { return Add(json(std::move(value))); }
  bool binary(binary_t& /*value*/) override { return Fail(CurrentPointer(), "binary value"); }

  bool start_object(std::size_t /*size*/) override { return Open(json::object()); }
  bool start_array(std::size_t /*size*/) override { return Open(json::array()); }
  bool end_object() override { return Close(); }
  bool end_array() override { return Close(); }

  bool key(string_t& name) override {
    Frame& frame = stack_.back();
    const std::size_t key_index = keys_seen_++;
    if (frame.value->contains(name)) {
      const std::size_t offset = FindNthToken(text_, TokenKind::kKey, key_index);
      return Fail(AppendPointer(ContainerPointer(), name),
                  "duplicate key " + Quote(name) + " " + AtLineColumn(text_, offset));
    }
    frame.key = std::move(name);
    return true;
  }

  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const json::exception& error) override {
    // nlohmann's message is "[json.exception.parse_error.101] parse error at line 1, column 6:
    // <what>" or "[json.exception.out_of_range.406] number overflow parsing '1e400'"; keep <what>
    // and recompute the location from the byte position of the last character read (1-based).
    std::string what = error.what();
    const std::size_t bracket = what.rfind("] ", what.find(' '));
    if (what.rfind("[json.exception.", 0) == 0 && bracket != std::string::npos) {
      what.erase(0, bracket + 2);
    }
    if (what.rfind("parse error", 0) == 0) {
      const std::size_t colon = what.find(": ");
      if (colon != std::string::npos) what.erase(0, colon + 2);
    }
    const std::string where = AtLineColumn(text_, position == 0 ? 0 : position - 1);
    // 1xx are syntax errors; 406 is a literal beyond the range of a double (valid JSON grammar,
    // but not a value we can represent).
    if (error.id == 406)
      return Fail(CurrentPointer(), "number out of range " + where + ": " + what);
    malformed_ = true;
    return Fail("", "malformed JSON " + where + ": " + what);
  }

  bool failed() const { return failed_; }
  bool malformed() const { return malformed_; }
  const std::string& error_pointer() const { return error_pointer_; }
  const std::string& error_reason() const { return error_reason_; }
  json& result() { return root_; }

 private:
  struct Frame {
    json* value;
    std::string key;  // current member (objects)
  };

  bool Fail(std::string pointer, std::string reason) {
    failed_ = true;
    error_pointer_ = std::move(pointer);
    error_reason_ = std::move(reason);
    return false;
  }

  json* Insert(json&& value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    json& parent = *stack_.back().value;
    if (parent.is_array()) {
      parent.push_back(std::move(value));
      return &parent.back();
    }
    json& slot = parent[stack_.back().key];
    slot = std::move(value);
    return &slot;
  }

  // Counts one more value; false (and the error) past kMaxJsonValues.
  bool Count() {
    if (++values_ <= kMaxJsonValues) return true;
    return Fail(CurrentPointer(),
                "more than " + std::to_string(kMaxJsonValues) + " JSON values in one document");
  }

  bool Add(json&& value) {
    if (!Count()) return false;
    Insert(std::move(value));
    return true;
  }

  bool Open(json&& container) {
    if (!Count()) return false;
    const std::size_t container_index = containers_seen_++;
    if (stack_.size() >= static_cast<std::size_t>(kMaxJsonDepth)) {
      const std::size_t offset = FindNthToken(text_, TokenKind::kContainer, container_index);
      // The pointer of the container that would be one level too deep.
      return Fail(CurrentPointer(), "JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                                        " levels " + AtLineColumn(text_, offset));
    }
    json* slot = Insert(std::move(container));
    stack_.push_back(Frame{slot, {}});
    return true;
  }

  bool Close() {
    stack_.pop_back();
    return true;
  }

  // Pointer of the innermost open container.
  std::string ContainerPointer() const {
    std::string pointer;
    for (std::size_t i = 0; i + 1 < stack_.size(); ++i) {
      const json& value = *stack_[i].value;
      pointer = value.is_array() ? AppendPointer(pointer, value.size() - 1)
                                 : AppendPointer(pointer, stack_[i].key);
    }
    return pointer;
  }

  // Pointer of the value about to be added.
  std::string CurrentPointer() const {
    if (stack_.empty()) return "";
    const json& value = *stack_.back().value;
    return value.is_array() ? AppendPointer(ContainerPointer(), value.size())
                            : AppendPointer(ContainerPointer(), stack_.back().key);
  }

  std::string_view text_;
  json root_;
  std::vector<Frame> stack_;
  std::size_t keys_seen_ = 0;
  std::size_t containers_seen_ = 0;
  std::size_t values_ = 0;
  bool failed_ = false;
  bool malformed_ = false;
  std::string error_pointer_;
  std::string error_reason_;
};

enum class ParseStatus { kOk, kMalformed, kRefused };

// Parses into `out`. kMalformed: the text is not JSON; kRefused: it is JSON that breaks a limit or
// repeats a key. `pointer` and `reason` describe the failure.
ParseStatus RunParser(std::string_view text, json& out, std::string& pointer, std::string& reason) {
  StrictDomBuilder builder(text);
  const bool ok = json::sax_parse(text, &builder, json::input_format_t::json, /*strict=*/true,
                                  /*ignore_comments=*/false);
  if (ok && !builder.failed()) {
    out = std::move(builder.result());
    return ParseStatus::kOk;
  }
  if (!builder.failed()) {
    reason = "malformed JSON";
    return ParseStatus::kMalformed;
  }
  pointer = builder.error_pointer();
  reason = builder.error_reason();
  return builder.malformed() ? ParseStatus::kMalformed : ParseStatus::kRefused;
}

// ---------------------------------------------------------------------------------------------
// Files

struct FileText {
  std::string text;
  std::string error;  // empty on success
  bool cannot_open = false;
};

std::string ErrnoMessage(int error) {
  return std::generic_category().message(error);
}

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string TooLarge() {
  return "file is larger than " + std::to_string(kMaxJsonFileBytes >> 20) + " MiB";
}

FileText ReadFileText(const std::filesystem::path& path) {
  FileText out;
  FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    out.error = ErrnoMessage(errno);
    out.cannot_open = true;
    return out;
  }
  struct stat info {};
  if (::fstat(fd.get(), &info) != 0) {
    out.error = ErrnoMessage(errno);
    out.cannot_open = true;
    return out;
  }
  if (S_ISDIR(info.st_mode)) {
    out.error = ErrnoMessage(EISDIR);
    out.cannot_open = true;
    return out;
  }
  if (S_ISREG(info.st_mode) && static_cast<std::uintmax_t>(info.st_size) > kMaxJsonFileBytes) {
    out.error = TooLarge();
    return out;
  }
  // Read at most one byte past the limit, so pipes and growing files are bounded too.
  std::array<char, 65536> buffer{};
  for (;;) {
    const ssize_t count = ::read(fd.get(), buffer.data(), buffer.size());
    if (count < 0) {
      if (errno == EINTR) continue;
      out.error = "cannot read file: " + ErrnoMessage(errno);
      return out;
    }
    if (count == 0) break;
    out.text.append(buffer.data(), static_cast<std::size_t>(count));
    if (out.text.size() > kMaxJsonFileBytes) {
      out.error = TooLarge();
      return out;
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Merge patch with provenance

using Sources = std::map<std::string, std::string, std::less<>>;

bool IsSameOrBelow(std::string_view pointer, std::string_view ancestor) {
  return pointer.size() >= ancestor.size() && pointer.compare(0, ancestor.size(), ancestor) == 0 &&
         (pointer.size() == ancestor.size() || pointer[ancestor.size()] == '/');
}

void EraseSubtree(Sources& sources, std::string_view pointer) {
  auto it = sources.lower_bound(pointer);
  while (it != sources.end() && it->first.compare(0, pointer.size(), pointer) == 0) {
    it = IsSameOrBelow(it->first, pointer) ? sources.erase(it) : std::next(it);
  }
}

// The entry for `pointer` or its nearest listed ancestor; end() when none is listed.
Sources::const_iterator FindSource(const Sources& sources, std::string_view pointer) {
  std::string_view current = pointer;
  for (;;) {
    const auto it = sources.find(current);
    if (it != sources.end() || current.empty()) return it;
    current = current.substr(0, current.rfind('/'));
  }
}

const std::string& LookupSource(const Sources& sources, std::string_view pointer,
                                const std::string& fallback) {
  const auto it = FindSource(sources, pointer);
  return it == sources.end() ? fallback : it->second;
}

SourceLocation Locate(const Sources& sources, const Sources& pointers, std::string_view pointer,
                      const std::string& fallback) {
  const auto it = FindSource(sources, pointer);
  if (it == sources.end()) return {fallback, std::string(pointer)};
  const auto moved = pointers.find(it->first);
  if (moved == pointers.end()) return {it->second, std::string(pointer)};
  return {it->second, moved->second + std::string(pointer.substr(it->first.size()))};
}

bool InPatchMember(const MergeRules& rules, std::string_view pointer) {
  return std::any_of(rules.patch_members.begin(), rules.patch_members.end(),
                     [&](const std::string& member) {
                       return pointer.size() > member.size() && IsSameOrBelow(pointer, member);
                     });
}

bool IsDiscriminator(const MergeRules& rules, std::string_view pointer) {
  return std::find(rules.discriminators.begin(), rules.discriminators.end(), pointer) !=
         rules.discriminators.end();
}

// The provenance maps of the document being patched.
struct Provenance {
  Sources& sources;
  Sources& pointers;
  std::map<std::string, DeletedMember, std::less<>>* deleted = nullptr;  // null: not recorded

  void EraseSubtree(std::string_view pointer) {
    cranebench::EraseSubtree(sources, pointer);
    cranebench::EraseSubtree(pointers, pointer);
  }
  void Set(const std::string& pointer, const SourceLocation& location) {
    sources[pointer] = location.file;
    if (location.pointer == pointer) {
      pointers.erase(pointer);
    } else {
      pointers[pointer] = location.pointer;
    }
  }
};

// Where a patch comes from: the provenance of its document and its pointer there.
struct PatchOrigin {
  const Sources& sources;
  const Sources& pointers;
  const std::string& file;  // for pointers no source lists
  std::string prefix;       // pointer of the patch in its document ("" for a whole document)

  // Records in `target` the source of the patch value now at `pointer` and of everything below.
  void CopyTo(Provenance& target, const std::string& pointer) const {
    const std::string full = prefix + pointer;
    target.Set(pointer, Locate(sources, pointers, full, file));
    for (auto it = sources.upper_bound(full); it != sources.end(); ++it) {
      if (!IsSameOrBelow(it->first, full)) {
        if (it->first.compare(0, full.size(), full) == 0) continue;  // "/ab" after "/a"
        break;
      }
      const std::string below = pointer + it->first.substr(full.size());
      target.Set(below, Locate(sources, pointers, it->first, file));
    }
  }
};

// RFC 7386 MergePatch(target, patch) with the rules at the top of json_document.hpp, recording in
// `provenance` the source of every value the patch sets. Recursion depth is bounded by the depth
// of the patch (kMaxJsonDepth for anything parsed or --set).
void MergePatch(json& target, Provenance& provenance, const json& patch, const PatchOrigin& origin,
                const std::string& pointer, const MergeRules& rules) {
  if (!patch.is_object()) {
    target = patch;
    provenance.EraseSubtree(pointer);
    origin.CopyTo(provenance, pointer);
    return;
  }
  bool replace = !target.is_object();
  for (auto it = patch.begin(); !replace && it != patch.end(); ++it) {
    // A changed discriminator: the object is a different variant, not a patched one.
    const auto current = target.find(it.key());
    replace = current != target.end() && *current != it.value() &&
              IsDiscriminator(rules, AppendPointer(pointer, it.key()));
  }
  if (replace) {
    target = json::object();
    provenance.EraseSubtree(pointer);
    provenance.Set(pointer,
                   Locate(origin.sources, origin.pointers, origin.prefix + pointer, origin.file));
  }
  for (const auto& [key, value] : patch.items()) {
    const std::string child = AppendPointer(pointer, key);
    if (value.is_null() && !InPatchMember(rules, child)) {
      target.erase(key);
      provenance.EraseSubtree(child);
      if (provenance.deleted != nullptr) {
        (*provenance.deleted)[child] = DeletedMember{
            key, Locate(origin.sources, origin.pointers, origin.prefix + child, origin.file)};
      }
    } else {
      MergePatch(target[key], provenance, value, origin, child, rules);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// extends

struct ChainEntry {
  std::filesystem::path identity;  // canonical, for cycle detection
  std::string display;
};

std::filesystem::path Identity(const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::path canonical = std::filesystem::weakly_canonical(path, error);
  if (error) return std::filesystem::absolute(path, error).lexically_normal();
  return canonical;
}

bool EndsWith(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

struct ExtendsEntry {
  std::string name;
  std::string pointer;
};

std::vector<ExtendsEntry> ExtendsEntries(const json& extends, const std::string& file) {
  std::vector<ExtendsEntry> entries;
  auto add = [&](const json& value, std::string pointer) {
    if (!value.is_string()) {
      throw InputError(file, pointer, "expected a file name, got " + TypeName(value));
    }
    if (value.get_ref<const std::string&>().empty()) {
      throw InputError(file, pointer, "empty file name");
    }
    entries.push_back({value.get<std::string>(), std::move(pointer)});
  };
  if (extends.is_string()) {
    add(extends, "/extends");
  } else if (extends.is_array()) {
    for (std::size_t i = 0; i < extends.size(); ++i) add(extends[i], AppendPointer("/extends", i));
  } else {
    throw InputError(
        file, "/extends",
        "extends must be a file name or a list of file names, got " + TypeName(extends));
  }
  return entries;
}

JsonDocument Resolve(const std::string& display, std::vector<ChainEntry>& chain,
                     const LoadOptions& options, std::string text) {
  json own = ParseJson(text, display);
  text.clear();
  text.shrink_to_fit();

  JsonDocument result;
  result.file = display;
  result.rules = options.rules;
  Provenance provenance{result.sources, result.source_pointers, &result.deleted};
  if (own.is_object() && own.contains("extends")) {
    const std::vector<ExtendsEntry> entries = ExtendsEntries(own["extends"], display);
    own.erase("extends");
    const std::filesystem::path directory = std::filesystem::path(display).parent_path();
    for (const ExtendsEntry& entry : entries) {
      std::filesystem::path parent_path;
      const bool bare = entry.name.find('/') == std::string::npos && !EndsWith(entry.name, ".json");
      if (bare && options.resolve_name) {
        std::optional<std::filesystem::path> named = options.resolve_name(entry.name);
        if (!named || named->empty()) {
          throw InputError(
              display, entry.pointer,
              "unknown name " + Quote(entry.name) + ": not a .json path and not a shipped file");
        }
        parent_path = *named;
      } else {
        parent_path = (directory / entry.name).lexically_normal();
      }
      const std::string parent_display = parent_path.string();
      const std::filesystem::path identity = Identity(parent_path);
      for (std::size_t i = 0; i < chain.size(); ++i) {
        if (chain[i].identity != identity) continue;
        std::string cycle = "cycle in extends: ";
        for (std::size_t j = i; j < chain.size(); ++j) cycle += chain[j].display + " -> ";
        throw InputError(display, entry.pointer, cycle + parent_display);
      }
      if (chain.size() > static_cast<std::size_t>(kMaxExtendsDepth)) {
        throw InputError(
            display, entry.pointer,
            "extends chain deeper than " + std::to_string(kMaxExtendsDepth) + " files");
      }
      FileText parent_text = ReadFileText(parent_path);
      if (parent_text.cannot_open) {
        throw InputError(display, entry.pointer,
                         "cannot open " + Quote(entry.name) + ": " + parent_text.error);
      }
      if (!parent_text.error.empty()) throw InputError(parent_display, "", parent_text.error);
      chain.push_back({identity, parent_display});
      const JsonDocument parent =
          Resolve(parent_display, chain, options, std::move(parent_text.text));
      chain.pop_back();
      const PatchOrigin origin{parent.sources, parent.source_pointers, parent.file, ""};
      MergePatch(result.root, provenance, parent.root, origin, "", options.rules);
      for (const auto& [pointer, member] : parent.deleted) result.deleted[pointer] = member;
    }
  }
  const Sources own_sources{{"", display}};
  const Sources no_pointers;
  MergePatch(result.root, provenance, own, PatchOrigin{own_sources, no_pointers, display, ""}, "",
             options.rules);
  return result;
}

// ---------------------------------------------------------------------------------------------
// --set

std::string UnescapeToken(std::string_view token, const std::string& pointer) {
  std::string out;
  for (std::size_t i = 0; i < token.size(); ++i) {
    if (token[i] != '~') {
      out += token[i];
      continue;
    }
    const char next = i + 1 < token.size() ? token[i + 1] : '\0';
    if (next != '0' && next != '1') {
      throw InputError("--set", pointer,
                       "invalid escape '~" + std::string(next ? 1 : 0, next) +
                           "' in JSON pointer (use ~0 for '~' and ~1 for '/')");
    }
    out += next == '0' ? '~' : '/';
    ++i;
  }
  return out;
}

std::vector<std::string> SplitPointer(const std::string& pointer) {
  if (pointer.empty()) {
    throw InputError("--set", pointer,
                     "empty JSON pointer: expected /json/pointer=value, e.g. "
                     "/plant/payload_mass_kg=1.4");
  }
  if (pointer[0] != '/') {
    throw InputError("--set", pointer, "a JSON pointer must start with '/'");
  }
  std::vector<std::string> tokens;
  std::size_t start = 1;
  for (;;) {
    const std::size_t slash = pointer.find('/', start);
    const std::string_view token = std::string_view(pointer).substr(
        start, slash == std::string::npos ? std::string::npos : slash - start);
    tokens.push_back(UnescapeToken(token, pointer));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return tokens;
}

// Offset of the first byte that does not begin a well-formed UTF-8 sequence (RFC 3629: no overlong
// forms, no surrogates, nothing above U+10FFFF), or nullopt. A --set value that is not JSON is kept
// as raw bytes, and nlohmann::json cannot serialize a string that is not UTF-8 (type_error 316).
std::optional<std::size_t> InvalidUtf8At(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto lead = static_cast<unsigned char>(text[i]);
    if (lead < 0x80) {
      ++i;
      continue;
    }
    std::size_t continuation = 0;
    unsigned char low = 0x80, high = 0xBF;  // range of the first continuation byte
    if (lead >= 0xC2 && lead <= 0xDF) {
      continuation = 1;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      continuation = 2;
      if (lead == 0xE0) low = 0xA0;
      if (lead == 0xED) high = 0x9F;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      continuation = 3;
      if (lead == 0xF0) low = 0x90;
      if (lead == 0xF4) high = 0x8F;
    } else {
      return i;
    }
    if (text.size() - i <= continuation) return i;
    for (std::size_t k = 1; k <= continuation; ++k) {
      const auto byte = static_cast<unsigned char>(text[i + k]);
      if (byte < (k == 1 ? low : 0x80) || byte > (k == 1 ? high : 0xBF)) return i;
    }
    i += continuation + 1;
  }
  return std::nullopt;
}

// "is not valid UTF-8 (byte 0xF0 at offset 3)".
std::string NotUtf8(std::string_view text, std::size_t offset) {
  const auto byte = static_cast<unsigned char>(text[offset]);
  const char* digits = "0123456789ABCDEF";
  return std::string("is not valid UTF-8 (byte 0x") + digits[byte >> 4] + digits[byte & 0xF] +
         " at offset " + std::to_string(offset) + ")";
}

// Array index per RFC 6901: "0" or digits without a leading zero.
std::optional<std::size_t> ArrayIndex(const std::string& token) {
  if (token.empty() || token.size() > 18) return std::nullopt;
  if (token.size() > 1 && token[0] == '0') return std::nullopt;
  std::size_t index = 0;
  for (const char c : token) {
    if (c < '0' || c > '9') return std::nullopt;
    index = index * 10 + static_cast<std::size_t>(c - '0');
  }
  return index;
}

// Whether `value` nests more than `limit` containers, without recursion.
bool DeeperThan(const json& value, int limit) {
  std::vector<std::pair<const json*, int>> pending{{&value, value.is_structured() ? 1 : 0}};
  while (!pending.empty()) {
    const auto [node, depth] = pending.back();
    pending.pop_back();
    if (depth > limit) return true;
    for (const json& child : *node) {
      if (child.is_structured()) pending.emplace_back(&child, depth + 1);
    }
  }
  return false;
}

// Applies the override to `document`, following `doc`'s rules and recording "--set" in its
// provenance when `doc` is given (then `document` is doc->root).
void SetOverride(json& document, std::string_view assignment, JsonDocument* doc) {
  if (assignment.size() > kMaxJsonFileBytes) {
    throw InputError(
        "--set", "",
        "assignment is longer than " + std::to_string(kMaxJsonFileBytes >> 20) + " MiB");
  }
  const std::size_t equals = assignment.find('=');
  if (equals == std::string_view::npos) {
    throw InputError("--set", "", "expected /json/pointer=value, got " + Quote(assignment));
  }
  const std::string pointer(assignment.substr(0, equals));
  const std::string_view text = assignment.substr(equals + 1);
  if (const std::optional<std::size_t> bad = InvalidUtf8At(pointer)) {
    throw InputError("--set", "", "the JSON pointer " + NotUtf8(pointer, *bad));
  }
  if (const std::optional<std::size_t> bad = InvalidUtf8At(text)) {
    throw InputError("--set", pointer, "the value " + NotUtf8(text, *bad));
  }
  const std::vector<std::string> tokens = SplitPointer(pointer);

  json value;
  std::string error_pointer;
  std::string error_reason;
  switch (RunParser(text, value, error_pointer, error_reason)) {
    case ParseStatus::kOk:
      break;
    case ParseStatus::kMalformed:
      value = std::string(text);
      break;
    case ParseStatus::kRefused:
      throw InputError("--set", pointer + error_pointer, "in the value: " + error_reason);
  }
  if (tokens.size() > static_cast<std::size_t>(kMaxJsonDepth) ||
      DeeperThan(value, kMaxJsonDepth - static_cast<int>(tokens.size()))) {
    throw InputError(
        "--set", pointer,
        "value would be nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }

  const MergeRules no_rules;
  const MergeRules& rules = doc ? doc->rules : no_rules;
  // Records "--set" as the source of everything at and below `set`, after `erased` (the subtree
  // that changed) lost its previous sources.
  auto record = [&](const std::string& erased, const std::string* set) {
    if (doc == nullptr) return;
    Provenance provenance{doc->sources, doc->source_pointers};
    provenance.EraseSubtree(erased);
    if (set) provenance.Set(*set, SourceLocation{"--set", *set});
  };

  json* parent = &document;
  std::string parent_pointer;
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string& token = tokens[i];
    const bool last = i + 1 == tokens.size();
    const std::string here = AppendPointer(parent_pointer, token);
    if (parent->is_object()) {
      if (last) {
        if (value.is_null() && !InPatchMember(rules, here)) {
          parent->erase(token);
          record(here, nullptr);
          if (doc) doc->deleted[here] = DeletedMember{token, SourceLocation{"--set", here}};
          return;
        }
        const auto current = parent->find(token);
        if (current != parent->end() && *current != value && IsDiscriminator(rules, here)) {
          // Another variant: the members of the previous one go (json_document.hpp, MergeRules).
          *parent = json::object();
          if (doc) {
            const SourceLocation kept = doc->LocationOf(parent_pointer);
            record(parent_pointer, nullptr);
            Provenance{doc->sources, doc->source_pointers}.Set(parent_pointer, kept);
          }
        }
        (*parent)[token] = std::move(value);
        record(here, &here);
        return;
      }
      const auto it = parent->find(token);
      if (it == parent->end()) {
        std::vector<std::string> siblings;
        for (const auto& item : parent->items()) siblings.push_back(item.key());
        std::optional<std::string> nearest = Nearest(token, siblings);
        if (nearest) nearest = AppendPointer(parent_pointer, *nearest);
        throw InputError("--set", pointer, Quote(here) + " does not exist" + DidYouMean(nearest));
      }
      parent = &*it;
    } else if (parent->is_array()) {
      if (last && token == "-") {
        const std::string appended = AppendPointer(parent_pointer, parent->size());
        parent->push_back(std::move(value));
        record(appended, &appended);
        return;
      }
      const std::optional<std::size_t> index = ArrayIndex(token);
      if (!index) {
        throw InputError(
            "--set", pointer,
            Quote(parent_pointer) + " is an array and " + Quote(token) + " is not an index");
      }
      if (*index >= parent->size()) {
        throw InputError("--set", pointer,
                         "index " + token + " is out of range for " + Quote(parent_pointer) +
                             " (size " + std::to_string(parent->size()) + ")");
      }
      if (last) {
        (*parent)[*index] = std::move(value);
        record(here, &here);
        return;
      }
      parent = &(*parent)[*index];
    } else {
      throw InputError(
          "--set", pointer,
          (parent_pointer.empty() ? std::string("the document") : Quote(parent_pointer)) +
              " is a " + TypeName(*parent) + ", not an object or an array");
    }
    parent_pointer = here;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public functions

std::string EscapePointerToken(std::string_view token) {
  std::string out;
  out.reserve(token.size());
  for (const char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string AppendPointer(std::string_view pointer, std::string_view key) {
  return std::string(pointer) + "/" + EscapePointerToken(key);
}

std::string AppendPointer(std::string_view pointer, std::size_t index) {
  return std::string(pointer) + "/" + std::to_string(index);
}

json ParseJson(std::string_view text, const std::string& file) {
  json value;
  std::string pointer;
  std::string reason;
  if (RunParser(text, value, pointer, reason) != ParseStatus::kOk) {
    throw InputError(file, pointer, reason);
  }
  return value;
}

json LoadJsonFile(const std::filesystem::path& path) {
  const FileText file = ReadFileText(path);
  if (file.cannot_open) throw InputError(path.string(), "", "cannot open file: " + file.error);
  if (!file.error.empty()) throw InputError(path.string(), "", file.error);
  return ParseJson(file.text, path.string());
}

const std::string& JsonDocument::SourceOf(std::string_view pointer) const {
  return LookupSource(sources, pointer, file);
}

JsonDocument LoadJsonDocument(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string display = path.string();
  FileText file = ReadFileText(path);
  if (file.cannot_open) throw InputError(display, "", "cannot open file: " + file.error);
  if (!file.error.empty()) throw InputError(display, "", file.error);
  std::vector<ChainEntry> chain{{Identity(path), display}};
  return Resolve(display, chain, options, std::move(file.text));
}

SourceLocation JsonDocument::LocationOf(std::string_view pointer) const {
  return Locate(sources, source_pointers, pointer, file);
}

void ApplyMergePatch(JsonDocument& document, const json& patch, const Sources& patch_sources,
                     const std::string& patch_pointer, const std::string& patch_file) {
  // A patch built in code is not bounded by the parser: check its depth before recursing.
  if (DeeperThan(patch, kMaxJsonDepth)) {
    throw InputError(patch_file, patch_pointer,
                     "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }
  Provenance provenance{document.sources, document.source_pointers, &document.deleted};
  const Sources no_pointers;
  const PatchOrigin origin{patch_sources, no_pointers, patch_file, patch_pointer};
  MergePatch(document.root, provenance, patch, origin, "", document.rules);
}

void ApplySetOverride(json& document, std::string_view assignment) {
  SetOverride(document, assignment, nullptr);
}

void ApplySetOverride(JsonDocument& document, std::string_view assignment) {
  SetOverride(document.root, assignment, &document);
}

// ---------------------------------------------------------------------------------------------
// JsonReader

struct JsonReaderState {
  struct Record {
    const json* object = nullptr;
    std::set<std::string, std::less<>> read;
    std::set<std::string, std::less<>> known;
  };

  const JsonDocument* document = nullptr;  // for provenance; null when built from a bare json
  std::string file;                        // the file that was loaded
  std::map<std::string, Record, std::less<>> records;

  Record& RecordFor(const std::string& pointer, const json& object) {
    Record& record = records[pointer];
    record.object = &object;
    return record;
  }
  SourceLocation LocationOf(std::string_view pointer) const {
    return document ? document->LocationOf(pointer) : SourceLocation{file, std::string(pointer)};
  }
  InputError ErrorAt(std::string_view pointer, std::string reason) const {
    SourceLocation location = LocationOf(pointer);
    return InputError(std::move(location.file), std::move(location.pointer), std::move(reason));
  }
};

JsonReader::JsonReader(const json& root, std::string file)
    : state_(std::make_shared<JsonReaderState>()), object_(&root) {
  state_->file = std::move(file);
  if (!root.is_object()) throw ErrorAt("", "expected an object, got " + TypeName(root));
  state_->RecordFor(pointer_, root);
}

JsonReader::JsonReader(const JsonDocument& document)
    : state_(std::make_shared<JsonReaderState>()), object_(&document.root) {
  state_->document = &document;
  state_->file = document.file;
  if (!document.root.is_object()) {
    throw ErrorAt("", "expected an object, got " + TypeName(document.root));
  }
  state_->RecordFor(pointer_, document.root);
}

JsonReader::JsonReader(std::shared_ptr<JsonReaderState> state, std::string pointer,
                       const json& object)
    : state_(std::move(state)), pointer_(std::move(pointer)), object_(&object) {
  state_->RecordFor(pointer_, object);
}

InputError JsonReader::ErrorAt(const std::string& pointer, std::string reason) const {
  return state_->ErrorAt(pointer, std::move(reason));
}

InputError JsonReader::Error(std::string_view key, std::string reason) const {
  const std::string pointer = PointerTo(key);
  if (Has(key)) return state_->ErrorAt(pointer, std::move(reason));
  return InputError(state_->file, pointer, std::move(reason));
}

void JsonReader::Fail(std::string_view key, std::string reason) const {
  throw Error(key, std::move(reason));
}

void JsonReader::Fail(const ParameterError& error) const {
  // The field is a relative path of plain tokens ("lambda1/0"); a member that is present is named
  // where it was set, an absent one (a default that fails) in the loaded file.
  std::string pointer = pointer_;
  const json* value = object_;
  const std::string& field = error.field();
  std::size_t start = 0;
  for (;;) {
    const std::size_t slash = field.find('/', start);
    const std::string token =
        field.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    pointer = AppendPointer(pointer, token);
    if (value != nullptr && value->is_object()) {
      const auto it = value->find(token);
      value = it == value->end() ? nullptr : &*it;
    } else if (value != nullptr && value->is_array()) {
      const std::optional<std::size_t> index = ArrayIndex(token);
      value = index && *index < value->size() ? &(*value)[*index] : nullptr;
    } else {
      value = nullptr;
    }
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  if (value == nullptr) throw InputError(state_->file, pointer, error.reason());
  throw state_->ErrorAt(pointer, error.reason());
}

bool JsonReader::Has(std::string_view key) const {
  Known(key);
  return object_->find(key) != object_->end();
}

std::vector<std::string> JsonReader::Keys() const {
  std::vector<std::string> keys;
  for (const auto& item : object_->items()) keys.push_back(item.key());
  return keys;
}

void JsonReader::Known(std::string_view key) const {
  state_->records[pointer_].known.emplace(key);
}

void JsonReader::Skip(std::string_view key) {
  Take(key);
}

const json* JsonReader::Take(std::string_view key) {
  JsonReaderState::Record& record = state_->records[pointer_];
  record.known.emplace(key);
  const auto it = object_->find(key);
  if (it == object_->end()) return nullptr;
  record.read.emplace(key);
  return &*it;
}

const json& JsonReader::TakeRequired(std::string_view key) {
  const json* value = Take(key);
  if (value == nullptr) {
    throw InputError(state_->file, pointer_, "missing required key " + Quote(key));
  }
  return *value;
}

double JsonReader::ToNumber(const json& value, const std::string& pointer) const {
  if (!value.is_number()) throw ErrorAt(pointer, "expected a number, got " + TypeName(value));
  const double number = value.get<double>();
  // Unreachable from ParseJson (it refuses 1e400), possible for documents built in code.
  if (!std::isfinite(number))
    throw ErrorAt(pointer, "expected a finite number, got " + Fmt(number));
  return number;
}

double JsonReader::Number(std::string_view key) {
  return ToNumber(TakeRequired(key), PointerTo(key));
}

double JsonReader::Number(std::string_view key, double default_value) {
  const json* value = Take(key);
  return value ? ToNumber(*value, PointerTo(key)) : default_value;
}

std::int64_t JsonReader::ReadInteger(std::string_view key, std::int64_t min, std::int64_t max) {
  const json& value = TakeRequired(key);
  const std::string pointer = PointerTo(key);
  const std::string range = "[" + Fmt(min) + ", " + Fmt(max) + "]";
  if (!value.is_number()) throw ErrorAt(pointer, "expected an integer, got " + TypeName(value));
  if (value.is_number_unsigned()) {
    const auto number = value.get<std::uint64_t>();
    if (number > static_cast<std::uint64_t>(max)) {
      throw ErrorAt(pointer, "expected an integer in " + range + ", got " + Fmt(number));
    }
    return static_cast<std::int64_t>(number);
  }
  if (value.is_number_integer()) {
    const auto number = value.get<std::int64_t>();
    if (number < min || number > max) {
      throw ErrorAt(pointer, "expected an integer in " + range + ", got " + Fmt(number));
    }
    return number;
  }
  const double number = value.get<double>();
  if (!std::isfinite(number) || number != std::trunc(number)) {
    throw ErrorAt(pointer, "expected an integer, got " + Fmt(number));
  }
  // Compare in double: both bounds are exact or rounded outward enough for int64 limits.
  if (number < static_cast<double>(min) || number > static_cast<double>(max) ||
      number >= 9223372036854775808.0) {
    throw ErrorAt(pointer, "expected an integer in " + range + ", got " + Fmt(number));
  }
  return static_cast<std::int64_t>(number);
}

bool JsonReader::Bool(std::string_view key) {
  const json& value = TakeRequired(key);
  if (!value.is_boolean()) {
    throw ErrorAt(PointerTo(key), "expected a boolean, got " + TypeName(value));
  }
  return value.get<bool>();
}

bool JsonReader::Bool(std::string_view key, bool default_value) {
  return Has(key) ? Bool(key) : (Known(key), default_value);
}

std::string JsonReader::String(std::string_view key) {
  const json& value = TakeRequired(key);
  if (!value.is_string()) {
    throw ErrorAt(PointerTo(key), "expected a string, got " + TypeName(value));
  }
  return value.get<std::string>();
}

std::string JsonReader::String(std::string_view key, std::string default_value) {
  return Has(key) ? String(key) : (Known(key), std::move(default_value));
}

std::string JsonReader::Enum(std::string_view key,
                             std::initializer_list<std::string_view> allowed) {
  std::string value = String(key);
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return value;
  std::string list;
  for (const std::string_view choice : allowed) list += (list.empty() ? "" : ", ") + Quote(choice);
  throw ErrorAt(PointerTo(key),
                "expected one of " + list + ", got " + Quote(value) + Suggestion(value, allowed));
}

std::string JsonReader::Enum(std::string_view key, std::initializer_list<std::string_view> allowed,
                             std::string_view default_value) {
  return Has(key) ? Enum(key, allowed) : (Known(key), std::string(default_value));
}

std::vector<double> JsonReader::Numbers(std::string_view key) {
  const json& value = TakeRequired(key);
  const std::string pointer = PointerTo(key);
  if (!value.is_array()) {
    throw ErrorAt(pointer, "expected an array of numbers, got " + TypeName(value));
  }
  std::vector<double> numbers;
  numbers.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    numbers.push_back(ToNumber(value[i], AppendPointer(pointer, i)));
  }
  return numbers;
}

std::vector<double> JsonReader::Numbers(std::string_view key, std::size_t size) {
  const json& value = TakeRequired(key);
  const std::string expected = "expected an array of " + std::to_string(size) + " numbers";
  if (!value.is_array()) throw ErrorAt(PointerTo(key), expected + ", got " + TypeName(value));
  if (value.size() != size) {
    throw ErrorAt(PointerTo(key), expected + ", got " + std::to_string(value.size()) +
                                      (value.size() == 1 ? " element" : " elements"));
  }
  return Numbers(key);
}

std::vector<std::string> JsonReader::Strings(std::string_view key) {
  const json& value = TakeRequired(key);
  const std::string pointer = PointerTo(key);
  if (!value.is_array()) {
    throw ErrorAt(pointer, "expected an array of strings, got " + TypeName(value));
  }
  std::vector<std::string> strings;
  strings.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (!value[i].is_string()) {
      throw ErrorAt(AppendPointer(pointer, i), "expected a string, got " + TypeName(value[i]));
    }
    strings.push_back(value[i].get<std::string>());
  }
  return strings;
}

JsonReader JsonReader::Object(std::string_view key) {
  const json& value = TakeRequired(key);
  if (!value.is_object()) {
    throw ErrorAt(PointerTo(key), "expected an object, got " + TypeName(value));
  }
  return JsonReader(state_, PointerTo(key), value);
}

std::optional<JsonReader> JsonReader::OptionalObject(std::string_view key) {
  if (!Has(key)) {
    Known(key);
    return std::nullopt;
  }
  return Object(key);
}

std::vector<JsonReader> JsonReader::Objects(std::string_view key) {
  const json& value = TakeRequired(key);
  const std::string pointer = PointerTo(key);
  if (!value.is_array()) {
    throw ErrorAt(pointer, "expected an array of objects, got " + TypeName(value));
  }
  std::vector<JsonReader> readers;
  readers.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string element = AppendPointer(pointer, i);
    if (!value[i].is_object()) {
      throw ErrorAt(element, "expected an object, got " + TypeName(value[i]));
    }
    readers.push_back(JsonReader(state_, element, value[i]));
  }
  return readers;
}

const json& JsonReader::Raw(std::string_view key) {
  return TakeRequired(key);
}

double JsonReader::Positive(std::string_view key, double value) const {
  if (!(value > 0)) Fail(key, "must be > 0, got " + Fmt(value));
  return value;
}

double JsonReader::NonNegative(std::string_view key, double value) const {
  if (!(value >= 0)) Fail(key, "must be >= 0, got " + Fmt(value));
  return value;
}

double JsonReader::InRange(std::string_view key, double value, double min, double max) const {
  if (!(value >= min && value <= max)) {
    Fail(key, "must be in [" + Fmt(min) + ", " + Fmt(max) + "], got " + Fmt(value));
  }
  return value;
}

void JsonReader::Require(bool condition, std::string_view key, std::string_view reason) const {
  if (!condition) Fail(key, std::string(reason));
}

void JsonReader::Finish() const {
  const auto& records = state_->records;
  std::optional<std::string> first_pointer;
  std::string first_reason;
  for (auto it = records.lower_bound(pointer_); it != records.end(); ++it) {
    if (!IsSameOrBelow(it->first, pointer_)) {
      if (it->first.compare(0, pointer_.size(), pointer_) == 0) continue;  // e.g. "/ab" after "/a"
      break;
    }
    const JsonReaderState::Record& record = it->second;
    for (const auto& item : record.object->items()) {
      if (record.read.count(item.key()) != 0) continue;
      std::string pointer = AppendPointer(it->first, item.key());
      if (!first_pointer || pointer < *first_pointer) {
        first_pointer = std::move(pointer);
        first_reason = "unknown key " + Quote(item.key()) + Suggestion(item.key(), record.known);
      }
      break;  // items() is sorted: later members of this object come after this one
    }
  }
  // A null for a key this reader does not know deleted nothing a loader would read: a typo.
  std::optional<SourceLocation> null_at;  // where that null was written
  static const std::map<std::string, DeletedMember, std::less<>> kNone;
  for (const auto& [pointer, member] : state_->document ? state_->document->deleted : kNone) {
    const std::string_view parent = std::string_view(pointer).substr(0, pointer.rfind('/'));
    const auto record = records.find(parent);
    if (!IsSameOrBelow(parent, pointer_) || record == records.end() ||
        record->second.known.count(member.key) != 0) {
      continue;
    }
    if (!first_pointer || pointer < *first_pointer) {
      first_pointer = pointer;
      first_reason =
          "unknown key " + Quote(member.key) + Suggestion(member.key, record->second.known);
      null_at = member.source;
    }
  }
  if (null_at) throw InputError(null_at->file, null_at->pointer, first_reason);
  if (first_pointer) throw state_->ErrorAt(*first_pointer, first_reason);
}

}  // namespace cranebench
