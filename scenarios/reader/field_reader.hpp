// The one reader of a field table (core/fields.hpp) through JsonReader: each key of the table read
// with its type (a number, an integer that fits, a bool, one of the enum's names, an array or an
// object of components, a nested object), an absent key leaving the member as it is (the default,
// or what the caller put there), then the struct's checks. Messages are JsonReader's: "file:
// /pointer: reason", the file being the one that set the value (`extends` provenance), and an
// unknown key left for Finish ("did you mean").
//
//   CraneParameters p;
//   ReadFields(reader, p);                       // types; ranges not yet checked
//   ValidateAt(reader, [&] { p.Validate(); });   // the table's ranges, then the rules between
//                                                // fields, each named at its member
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.hpp"
#include "core/fields.hpp"
#include "json/json_reader.hpp"

namespace cranebench {

// Reads every key of `table` over `s` from `r` (types only: the ranges are the struct's checks).
template <class S, class Table>
void ReadTableFields(JsonReader& r, S& s, Table table) {
  table(s, [&r](const FieldSpec& spec, auto& member) {
    using T = std::remove_cvref_t<decltype(member)>;
    const std::string_view key = spec.key;
    if constexpr (std::is_same_v<T, bool>) {
      member = r.Bool(key, member);
    } else if constexpr (std::is_floating_point_v<T>) {
      member = spec.required ? r.Number(key) : r.Number(key, member);
    } else if constexpr (std::is_integral_v<T>) {
      member = spec.required ? r.Integer<T>(key) : r.Integer<T>(key, member);
    } else if constexpr (std::is_enum_v<T>) {
      std::vector<std::string_view> names;
      for (const FieldChoice& c : spec.choices) names.push_back(c.name);
      const std::string name =
          spec.required ? r.Enum(key, names) : r.Enum(key, names, ChoiceName(spec.choices, member));
      ParseChoice(spec.choices, name, &member);
    } else if constexpr (FieldVector<T>) {
      if (!spec.components.empty()) {
        // An object of named components, each defaulting to the member's.
        if (auto o = r.OptionalObject(key)) {
          for (int i = 0; i < member.size(); ++i) {
            member[i] = o->Number(spec.components[static_cast<std::size_t>(i)], member[i]);
          }
        }
      } else if (r.Has(key) || spec.required) {
        const std::vector<double> values = r.Numbers(key, static_cast<std::size_t>(member.size()));
        for (int i = 0; i < member.size(); ++i) member[i] = values[static_cast<std::size_t>(i)];
      } else {
        r.Skip(key);
      }
    } else {
      static_assert(FieldStruct<T>, "a field is a number, a bool, an enum, a vector or a table");
      if (auto o = r.OptionalObject(key)) ReadTableFields(*o, member, VisitFieldsOf{});
    }
  });
}

template <FieldStruct S>
void ReadFields(JsonReader& r, S& s) {
  ReadTableFields(r, s, VisitFieldsOf{});
}

// Runs `check` (a Validate, CheckFieldRanges, …); its ParameterError "a/b/0" becomes the InputError
// of the member <r>/a/b/0, named in the file that set it.
template <class Check>
void ValidateAt(const JsonReader& r, Check&& check) {
  try {
    check();
  } catch (const ParameterError& e) {
    r.Fail(e);
  }
}

// ReadFields then the table's ranges, for the structs without rules between their fields.
template <FieldStruct S>
S ReadRanged(JsonReader r, S s) {
  ReadFields(r, s);
  ValidateAt(r, [&] { CheckFieldRanges(s); });
  return s;
}

// ReadFields then the struct's Validate(args...), for the structs whose checks are all there.
template <FieldStruct S, class... Args>
S ReadValidated(JsonReader r, S s, const Args&... args) {
  ReadFields(r, s);
  ValidateAt(r, [&] { s.Validate(args...); });
  return s;
}

}  // namespace cranebench
