// The JSON library's helpers that the readers above it use for their own messages: quoting a
// user's text, did-you-mean suggestions, reading a user's file safely, UTF-8 checks.
#pragma once

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "json/json_text.hpp"

namespace cranebench {

// 'text', clipped: a hostile 10 MB key or value is not echoed whole into a message (a path up to
// 1 KiB is).
std::string Quote(std::string_view text);

// Optimal string alignment distance (Levenshtein plus adjacent transpositions).
std::size_t EditDistance(std::string_view a, std::string_view b);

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

std::string DidYouMean(const std::optional<std::string>& nearest);

template <typename Range>
std::string Suggestion(std::string_view word, const Range& candidates) {
  return DidYouMean(Nearest(word, candidates));
}

// A file's bytes, or why they could not be read (cannot_open: opening failed).
struct FileText {
  std::string text;
  std::string error;
  bool cannot_open = false;
};
// Every user file is read through it: opened non-blocking, refused unless a regular file (so a FIFO
// without a writer cannot hang a run), at most `max_bytes`.
FileText ReadFileText(const std::filesystem::path& path, std::size_t max_bytes = kMaxJsonFileBytes);

// Offset of the first byte of `text` that does not begin a well-formed UTF-8 sequence, or nullopt;
// NotUtf8 says it: "is not valid UTF-8 (byte 0xF0 at offset 3)". nlohmann::json cannot serialize a
// string that is not UTF-8 (type_error 316).
std::optional<std::size_t> InvalidUtf8At(std::string_view text);
std::string NotUtf8(std::string_view text, std::size_t offset);

}  // namespace cranebench
