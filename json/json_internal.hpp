// Internals of the JSON library shared by json_text.cpp, json_document.cpp and json_reader.cpp;
// private to json/ (tests/layers/check_layers.py refuses an include of it from another folder).
// What the readers above may use is in json/json_support.hpp.
#pragma once

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "json/json_support.hpp"
#include "json/json_text.hpp"

namespace cranebench::json_internal {

enum class ParseStatus { kOk, kMalformed, kRefused };
// Parses into `out`. kMalformed: the text is not JSON; kRefused: it is JSON that breaks a limit or
// a rule; `pointer` and `reason` say where and why.
ParseStatus RunParser(std::string_view text, nlohmann::json& out, std::string& pointer,
                      std::string& reason);

// Whether `pointer` is `ancestor` or below it.
bool IsSameOrBelow(std::string_view pointer, std::string_view ancestor);
// Array index per RFC 6901: "0" or digits without a leading zero.
std::optional<std::size_t> ArrayIndex(const std::string& token);

// The public helpers, under their old qualified names too (json_internal::Quote, ...).
using ::cranebench::DidYouMean;
using ::cranebench::EditDistance;
using ::cranebench::FileText;
using ::cranebench::InvalidUtf8At;
using ::cranebench::Nearest;
using ::cranebench::NotUtf8;
using ::cranebench::Quote;
using ::cranebench::ReadFileText;
using ::cranebench::Suggestion;

}  // namespace cranebench::json_internal
