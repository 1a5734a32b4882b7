// JSON documents: a file with its `extends` resolved and `--set` overrides applied, and for every
// value the file (or "--set") that set it, so that messages name the right file. It knows nothing
// about what the documents mean: the scenario loader reads them through json_reader.hpp. Parsing
// and pointers are json_text.hpp's.
//
// extends (docs/design.md#scenarios): a top-level "extends": "parent.json" (or a list, applied in
// order) names files relative to the extending file's directory. Resolution is RFC 7386 JSON merge
// patch:
//   resolved(F) = MergePatch(MergePatch(MergePatch({}, resolved(P1)), resolved(P2)) ..., F)
// where MergePatch(T, P) = P if P is not an object; otherwise, for each (k, v) in P: v null →
// delete T[k], else T[k] = MergePatch(T[k], v) (T becomes {} if it was not an object). So objects
// merge, arrays and scalars replace, null deletes. The top file goes through the same rule, which
// means a null member anywhere in an object is the same as an absent member. Two rules of the
// loader (MergeRules) refine it for members that mean something to another document:
//   - a patch member (a scenario's /gain_overrides) is itself a merge patch: below it a null is
//     kept, so the patches of an extends chain compose, MergePatch(MergePatch(G, P1), P2) =
//     MergePatch(G, Compose(P1, P2)), and the null deletes in the target (the gain set);
//   - a discriminator (/ship/model): a patch that changes its value replaces the object holding it
//     instead of merging into it, so the keys of the previous variant are dropped.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "json/json_text.hpp"

namespace cranebench {

// Pointers (RFC 6901, absolute) to which the merge rules at the top of this file apply.
struct MergeRules {
  std::vector<std::string> patch_members;   // e.g. "/gain_overrides"
  std::vector<std::string> discriminators;  // e.g. "/ship/model"
};

// Where a value was set: the file (or "--set") and the pointer of the value in that file.
struct SourceLocation {
  std::string file;
  std::string pointer;
};

// A member that a null deleted (merge patch, --set): its key and where the null was written.
struct DeletedMember {
  std::string key;
  SourceLocation source;
};

// A resolved document and, for error messages, where each value came from.
struct JsonDocument {
  nlohmann::json root;
  std::string file;  // the file that was loaded, as given
  // pointer -> the last file (or "--set") that set the value at that pointer; a pointer not listed
  // inherits from its nearest listed ancestor.
  std::map<std::string, std::string, std::less<>> sources;
  // pointer (a key of `sources`) -> the pointer of that value in its source file, for values that
  // sit elsewhere there (a scenario's /gain_overrides/alpha patched onto a gain set's /alpha).
  // Not listed: the same pointer.
  std::map<std::string, std::string, std::less<>> source_pointers;
  MergeRules rules;  // the rules it was resolved with; ApplySetOverride follows them too
  // pointer -> the member a null deleted there (in a file of the chain, a --set or a patch), so
  // that JsonReader::Finish refuses a null for a key the reader does not know: a misspelt key is
  // an error even when its value is null.
  std::map<std::string, DeletedMember, std::less<>> deleted;

  // The file that set the value at `pointer` (falls back to `file`).
  const std::string& SourceOf(std::string_view pointer) const;
  // The file and the pointer in it of the value at `pointer`.
  SourceLocation LocationOf(std::string_view pointer) const;
  // The folder a relative path written at `pointer` is relative to: that of the file that set it
  // (a parent's "gains": "start.json" is the parent's start.json, as its extends are); empty, the
  // working directory, for a --set value.
  std::filesystem::path DirectoryOf(std::string_view pointer) const;
};

// Maps a bare extends name (no ".json" suffix, no '/'), e.g. "c1-waves", to a shipped file; nullopt
// when the name is unknown.
using NamedResourceResolver =
    std::function<std::optional<std::filesystem::path>(std::string_view name)>;

// Why a bare extends name that resolve_name does not know is refused, for the file `file` holding
// it (its own members in `own`): UnknownShippedReason, and which kind the file looks like.
using UnknownNameReason = std::function<std::string(std::string_view name, const std::string& file,
                                                    const nlohmann::json& own)>;

// A bare name: no '/' and no ".json" suffix. An `extends` entry that is one goes to
// LoadOptions::resolve_name (the shipped files, for the tool's readers); any other is a path
// relative to the file that names it.
bool IsBareName(std::string_view ref);

struct LoadOptions {
  NamedResourceResolver resolve_name;  // empty: bare names are plain relative paths
  UnknownNameReason unknown_name;      // empty: "not a .json path and not a shipped file"
  MergeRules rules;                    // empty: plain RFC 7386
};

// LoadJsonFile + extends resolution (see the top of this file). Errors on an extends entry name the
// file holding it and "/extends" (or "/extends/i" for a list):
//   "cannot open 'x.json': No such file or directory",
//   "cycle in extends: a.json -> b.json -> a.json", "extends chain deeper than 32 files",
//   "extends must be a file name or a list of file names, got number".
// The resolved root carries no "extends" member.
JsonDocument LoadJsonDocument(const std::filesystem::path& path, const LoadOptions& options = {});

// RFC 7386 MergePatch(document.root, patch) for a patch that is the member at `patch_pointer` of
// another resolved document (a scenario's "/gain_overrides"): `patch_sources` are that document's
// sources, and each value the patch sets is located at patch_pointer + its pointer in the file
// that set it (JsonDocument::LocationOf), so messages about it name the scenario, not the target.
void ApplyMergePatch(JsonDocument& document, const nlohmann::json& patch,
                     const std::map<std::string, std::string, std::less<>>& patch_sources,
                     const std::string& patch_pointer, const std::string& patch_file);

// `--set` override "/json/pointer=value" (split at the first '='). The value is JSON if it parses
// as JSON (1.4, true, [1,2], {"a":1}, "quoted"), else the plain string. It replaces the value at
// the pointer, may create a new member of an existing object, may replace an array element or
// append with "-", and a null value deletes an object member (merge-patch semantics). Errors are
// InputError("--set", pointer, reason): malformed pointer, missing parent ("'/plnt' does not exist
// (did you mean '/plant'?)"), parent that is a scalar, bad array index. Pointers and values longer
// than kMaxJsonFileBytes, and values deeper than kMaxJsonDepth, are refused.
void ApplySetOverride(nlohmann::json& document, std::string_view assignment);
// The same, records "--set" as the source of the value, and follows the document's MergeRules: a
// null below a patch member is kept (it deletes in the patch's target), and a value that changes
// a discriminator drops the other members of its object. An error about the document's shape names
// its file: "'/plnt' does not exist in 's.json' (did you mean '/plant'?)".
void ApplySetOverride(JsonDocument& document, std::string_view assignment);
// What ApplySetOverride checks before it looks at a document: the '=', the pointer's syntax, the
// value's text. The same InputErrors; a file that holds overrides (a sweep's or a tune's "set")
// checks each where it is written.
void CheckSetOverride(std::string_view assignment);

}  // namespace cranebench
