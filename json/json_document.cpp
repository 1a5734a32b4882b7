#include "json/json_document.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <system_error>
#include <utility>
#include <vector>

#include "core/format.hpp"
#include "json/json_internal.hpp"

namespace cranebench {
namespace json_internal {

bool IsSameOrBelow(std::string_view pointer, std::string_view ancestor) {
  return pointer.size() >= ancestor.size() && pointer.compare(0, ancestor.size(), ancestor) == 0 &&
         (pointer.size() == ancestor.size() || pointer[ancestor.size()] == '/');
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

}  // namespace json_internal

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

namespace {

using nlohmann::json;
using namespace json_internal;

// ---------------------------------------------------------------------------------------------
// Merge patch with provenance

using Sources = std::map<std::string, std::string, std::less<>>;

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

struct ExtendsEntry {
  std::string name;
  std::string pointer;
};

std::vector<ExtendsEntry> ExtendsEntries(const json& extends, const std::string& file) {
  std::vector<ExtendsEntry> entries;
  auto add = [&](const json& value, std::string pointer) {
    if (!value.is_string()) {
      throw InputError(file, pointer,
                       "expected a file name, got " + std::string(value.type_name()));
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
    throw InputError(file, "/extends",
                     "extends must be a file name or a list of file names, got " +
                         std::string(extends.type_name()));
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
      const bool bare = IsBareName(entry.name);
      if (bare && options.resolve_name) {
        std::optional<std::filesystem::path> named = options.resolve_name(entry.name);
        if (!named || named->empty()) {
          throw InputError(display, entry.pointer,
                           options.unknown_name ? options.unknown_name(entry.name, display, own)
                                                : "unknown name " + Quote(entry.name) +
                                                      ": not a .json path and not a shipped file");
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

// An assignment split and parsed: everything ApplySetOverride checks before it looks at the
// document.
struct ParsedAssignment {
  std::string pointer;
  std::vector<std::string> tokens;
  json value;
};

ParsedAssignment ParseAssignment(std::string_view assignment) {
  if (assignment.size() > kMaxJsonFileBytes) {
    throw InputError(
        "--set", "",
        "assignment is longer than " + std::to_string(kMaxJsonFileBytes >> 20) + " MiB");
  }
  const std::size_t equals = assignment.find('=');
  if (equals == std::string_view::npos) {
    throw InputError("--set", "", "expected /json/pointer=value, got " + Quote(assignment));
  }
  ParsedAssignment parsed;
  parsed.pointer = std::string(assignment.substr(0, equals));
  const std::string& pointer = parsed.pointer;
  const std::string_view text = assignment.substr(equals + 1);
  if (const std::optional<std::size_t> bad = InvalidUtf8At(pointer)) {
    throw InputError("--set", "", "the JSON pointer " + NotUtf8(pointer, *bad));
  }
  if (const std::optional<std::size_t> bad = InvalidUtf8At(text)) {
    throw InputError("--set", pointer, "the value " + NotUtf8(text, *bad));
  }
  parsed.tokens = SplitPointer(pointer);

  std::string error_pointer;
  std::string error_reason;
  switch (RunParser(text, parsed.value, error_pointer, error_reason)) {
    case ParseStatus::kOk:
      break;
    case ParseStatus::kMalformed:
      parsed.value = std::string(text);
      break;
    case ParseStatus::kRefused:
      throw InputError("--set", pointer + error_pointer, "in the value: " + error_reason);
  }
  if (parsed.tokens.size() > static_cast<std::size_t>(kMaxJsonDepth) ||
      DeeperThan(parsed.value, kMaxJsonDepth - static_cast<int>(parsed.tokens.size()))) {
    throw InputError(
        "--set", pointer,
        "value would be nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }
  return parsed;
}

// What the steps of one assignment share: the pointer its messages name, and the rules and the
// provenance of the document it changes (none for a bare json).
struct OverrideContext {
  const std::string& pointer;
  const MergeRules& rules;
  // " in 's.json'": the document whose shape refuses the pointer (a --set error names "--set").
  std::string in_file;
  JsonDocument* doc;

  // Records "--set" as the source of everything at and below `set`, after `erased` (the subtree
  // that changed) lost its previous sources.
  void Record(const std::string& erased, const std::string* set) const {
    if (doc == nullptr) return;
    Provenance provenance{doc->sources, doc->source_pointers};
    provenance.EraseSubtree(erased);
    if (set) provenance.Set(*set, SourceLocation{"--set", *set});
  }
};

// The assignment's last token names a member of the object `parent`: a null deletes it (outside a
// patch member), any other value sets it.
void SetMember(const OverrideContext& c, json& parent, const std::string& parent_pointer,
               const std::string& token, json& value) {
  const std::string here = AppendPointer(parent_pointer, token);
  if (value.is_null() && !InPatchMember(c.rules, here)) {
    parent.erase(token);
    c.Record(here, nullptr);
    if (c.doc) c.doc->deleted[here] = DeletedMember{token, SourceLocation{"--set", here}};
    return;
  }
  const auto current = parent.find(token);
  if (current != parent.end() && *current != value && IsDiscriminator(c.rules, here)) {
    // Another variant: the members of the previous one go (json_document.hpp, MergeRules).
    parent = json::object();
    if (c.doc) {
      const SourceLocation kept = c.doc->LocationOf(parent_pointer);
      c.Record(parent_pointer, nullptr);
      Provenance{c.doc->sources, c.doc->source_pointers}.Set(parent_pointer, kept);
    }
  }
  parent[token] = std::move(value);
  c.Record(here, &here);
}

// The member `token` of the object `parent` on the way down; refused, with the nearest sibling,
// when it does not exist.
json& MemberOnTheWay(const OverrideContext& c, json& parent, const std::string& parent_pointer,
                     const std::string& token) {
  const auto it = parent.find(token);
  if (it == parent.end()) {
    std::vector<std::string> siblings;
    for (const auto& item : parent.items()) siblings.push_back(item.key());
    std::optional<std::string> nearest = Nearest(token, siblings);
    if (nearest) nearest = AppendPointer(parent_pointer, *nearest);
    throw InputError("--set", c.pointer,
                     Quote(AppendPointer(parent_pointer, token)) + " does not exist" + c.in_file +
                         DidYouMean(nearest));
  }
  return *it;
}

// The element of the array `parent` that `token` names; refused when it is no index or past the
// end.
std::size_t ElementIndex(const OverrideContext& c, const json& parent,
                         const std::string& parent_pointer, const std::string& token) {
  const std::optional<std::size_t> index = ArrayIndex(token);
  if (!index) {
    throw InputError("--set", c.pointer,
                     Quote(parent_pointer) + c.in_file + " is an array and " + Quote(token) +
                         " is not an index");
  }
  if (*index >= parent.size()) {
    throw InputError("--set", c.pointer,
                     "index " + token + " is out of range for " + Quote(parent_pointer) +
                         c.in_file + " (size " + std::to_string(parent.size()) + ")");
  }
  return *index;
}

// Applies the override to `document`, following `doc`'s rules and recording "--set" in its
// provenance when `doc` is given (then `document` is doc->root).
void SetOverride(json& document, std::string_view assignment, JsonDocument* doc) {
  ParsedAssignment parsed = ParseAssignment(assignment);
  const std::vector<std::string>& tokens = parsed.tokens;
  json& value = parsed.value;
  const MergeRules no_rules;
  const OverrideContext c{parsed.pointer, doc ? doc->rules : no_rules,
                          doc ? " in " + Quote(doc->file) : std::string(), doc};

  json* parent = &document;
  std::string parent_pointer;
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string& token = tokens[i];
    const bool last = i + 1 == tokens.size();
    const std::string here = AppendPointer(parent_pointer, token);
    if (parent->is_object()) {
      if (last) return SetMember(c, *parent, parent_pointer, token, value);
      parent = &MemberOnTheWay(c, *parent, parent_pointer, token);
    } else if (parent->is_array()) {
      if (last && token == "-") {
        const std::string appended = AppendPointer(parent_pointer, parent->size());
        parent->push_back(std::move(value));
        c.Record(appended, &appended);
        return;
      }
      const std::size_t index = ElementIndex(c, *parent, parent_pointer, token);
      if (last) {
        (*parent)[index] = std::move(value);
        c.Record(here, &here);
        return;
      }
      parent = &(*parent)[index];
    } else {
      throw InputError(
          "--set", c.pointer,
          (parent_pointer.empty() ? std::string("the document") : Quote(parent_pointer)) +
              c.in_file + " is a " + std::string(parent->type_name()) +
              ", not an object or an array");
    }
    parent_pointer = here;
  }
}

}  // namespace

bool IsBareName(std::string_view ref) {
  const bool json_suffix = ref.size() > 5 && ref.substr(ref.size() - 5) == ".json";
  return ref.find('/') == std::string_view::npos && !json_suffix;
}

using nlohmann::json;
using namespace json_internal;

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

std::filesystem::path JsonDocument::DirectoryOf(std::string_view pointer) const {
  const std::string& source = SourceOf(pointer);
  return source == "--set" ? std::filesystem::path() : std::filesystem::path(source).parent_path();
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

void CheckSetOverride(std::string_view assignment) {
  (void)ParseAssignment(assignment);
}

}  // namespace cranebench
