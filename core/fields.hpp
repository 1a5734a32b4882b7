// Field tables: every input struct describes its JSON keys once, next to its members, the way
// VisitWindowMetrics (core/metrics.hpp) describes the metric names and Drake's
// Serialize(DRAKE_NVP(...)) a struct's fields. Each struct has
//
//   template <class Self, class Visitor>  // Self = S or const S
//   void VisitFields(Self& s, Visitor&& visit) {
//     visit(Field("payload_mass_kg", "m_p, the container").Range(Positive()), s.payload_mass_kg);
//     ...
//   }
//
// calling visit(spec, member) once per key, in the order the reader reads them. The default of a
// key is the member of a default-constructed struct (never written a second time), so the spec
// holds only what the member cannot: the key (unit suffix included), one line of documentation, the
// range or kind, what an absent key means when the default cannot be written in JSON (±∞, NaN), and
// for gains the laws that use the key and whether `tune` may vary it. Member types: double, the
// integers, bool, enums (FieldSpec::choices names them), Vec2/Vec3/Vec4 (a JSON array, pointer
// "key/0"; or, with FieldSpec::components, an object of named components, pointer "key/x_m"), and a
// struct with a VisitFields of its own (a nested object).
//
// The single-field range rules live here and only here: CheckFieldRanges walks a table and throws a
// ParameterError naming the field, so a struct's Validate() keeps only the rules between fields and
// the file reader (scenarios/reader/field_reader.hpp) and a struct built in code are checked by the
// same code.
#pragma once

#include <cmath>
#include <concepts>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Core>

#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {

// One range rule: "must be " + relation [+ " " + note] [+ ", got " + value].
struct FieldRule {
  enum class Kind {
    kNone,         // any value of the type
    kFinite,       // "finite"
    kPositive,     // "> 0"
    kNonNegative,  // ">= 0"
    kInRange,      // "in [min, max]"
    kAtLeast,      // ">= min"
    kAtMost,       // "<= max"
    kNotPlusInf,   // "a number or -inf" (a floor: −∞ means none)
    // Finite, within [min, max], either end strict (min_exclusive, max_exclusive) and either end
    // infinite for none: "in (0, 10]", "> 0", "<= 5", "finite". A loaded law's gain fields.
    kBounded,
  };
  Kind kind = Kind::kNone;
  double min = 0.0;
  double max = 0.0;
  std::string_view note;        // after the relation: "(inf = no limit)", "(a gantry trolley)"
  bool allow_infinity = false;  // kPositive: +∞ passes (a limit that is "none")
  bool allow_nan = false;       // NaN passes (a default resolved elsewhere, e.g. a band edge)
  bool show_value = true;       // the message ends ", got <value>"
  bool min_exclusive = false;   // kBounded: min itself refused
  bool max_exclusive = false;   // kBounded: max itself refused
};

namespace fields_internal {
constexpr FieldRule Rule(FieldRule::Kind kind, double min, double max, std::string_view note) {
  FieldRule rule;
  rule.kind = kind;
  rule.min = min;
  rule.max = max;
  rule.note = note;
  return rule;
}
}  // namespace fields_internal

constexpr FieldRule Finite() {
  return fields_internal::Rule(FieldRule::Kind::kFinite, 0.0, 0.0, {});
}
constexpr FieldRule Positive(std::string_view note = {}) {
  return fields_internal::Rule(FieldRule::Kind::kPositive, 0.0, 0.0, note);
}
// > 0 or +∞ ("none"); the note says what ∞ means.
constexpr FieldRule PositiveOrInfinity(std::string_view note) {
  FieldRule rule = Positive(note);
  rule.allow_infinity = true;
  return rule;
}
constexpr FieldRule NonNegative(std::string_view note = {}) {
  return fields_internal::Rule(FieldRule::Kind::kNonNegative, 0.0, 0.0, note);
}
constexpr FieldRule InRange(double min, double max, std::string_view note = {}) {
  return fields_internal::Rule(FieldRule::Kind::kInRange, min, max, note);
}
constexpr FieldRule AtLeast(double min, std::string_view note = {}) {
  return fields_internal::Rule(FieldRule::Kind::kAtLeast, min, 0.0, note);
}
constexpr FieldRule AtMost(double max, std::string_view note = {}) {
  return fields_internal::Rule(FieldRule::Kind::kAtMost, 0.0, max, note);
}
constexpr FieldRule Bounded(double min, bool min_exclusive, double max, bool max_exclusive) {
  FieldRule rule = fields_internal::Rule(FieldRule::Kind::kBounded, min, max, {});
  rule.min_exclusive = min_exclusive;
  rule.max_exclusive = max_exclusive;
  return rule;
}
constexpr FieldRule NotPlusInfinity() {
  return fields_internal::Rule(FieldRule::Kind::kNotPlusInf, 0.0, 0.0, {});
}
constexpr FieldRule WithoutValue(FieldRule rule) {
  rule.show_value = false;
  return rule;
}
constexpr FieldRule NanAllowed(FieldRule rule) {
  rule.allow_nan = true;
  return rule;
}

// The JSON name of one value of an enum member.
struct FieldChoice {
  std::string_view name;
  int value;  // static_cast<int>(enumerator)
};

// A set of control laws, bit static_cast<int>(law) (ControlLaw lives in controllers/; LawBits
// there builds one).
using LawMask = std::uint32_t;

// One key of a table, built as Field("alpha", "α, the adaptation rate of K* (18)")
//   .Range(Positive()).Laws(kAdaptiveLaws).Tunable().
struct FieldSpec {
  std::string_view key;                  // the JSON key, unit suffix included
  std::string_view doc;                  // one line
  FieldRule rule;                        // checked first
  FieldRule also;                        // checked second (e.g. a plausibility bound after > 0)
  std::span<const FieldChoice> choices;  // enums: every name, in the order messages list
  std::span<const std::string_view> components;  // Vec*: the keys of an object of components
  // What an absent key means when the default cannot be written in JSON (±∞, NaN): "no limit".
  std::string_view absent;
  // The unit, for documents (schemas, key tables): "1/s", "N"; "-" for a pure number; empty for a
  // switch or a name.
  std::string_view unit;
  // Gains: the laws that use the key, and whether `tune` may vary it (else why not, when the type
  // does not say it: a bool is a switch).
  LawMask laws = 0;
  bool tunable = false;
  std::string_view not_tunable_because;
  bool required = false;  // no default: the key must be given
  // A range documents (schemas) state that CheckTableRanges leaves to the struct's Validate(),
  // whose message says more (> 0 beside the Nyquist bound; the band's order).
  FieldRule validated;

 private:
  // A copy with one member changed (the builders below). Defined before its callers: clang 14
  // cannot evaluate a member template defined later in the class in a constant expression.
  template <class M>
  constexpr FieldSpec With(M FieldSpec::*member, M value) const {
    FieldSpec copy = *this;
    copy.*member = value;
    return copy;
  }

 public:
  constexpr FieldSpec Range(FieldRule r) const { return With(&FieldSpec::rule, r); }
  constexpr FieldSpec ThenRange(FieldRule r) const { return With(&FieldSpec::also, r); }
  constexpr FieldSpec ValidatedRange(FieldRule r) const { return With(&FieldSpec::validated, r); }
  constexpr FieldSpec Names(std::span<const FieldChoice> c) const {
    return With(&FieldSpec::choices, c);
  }
  constexpr FieldSpec Parts(std::span<const std::string_view> c) const {
    return With(&FieldSpec::components, c);
  }
  constexpr FieldSpec Unit(std::string_view u) const { return With(&FieldSpec::unit, u); }
  constexpr FieldSpec WhenAbsent(std::string_view meaning) const {
    return With(&FieldSpec::absent, meaning);
  }
  constexpr FieldSpec Laws(LawMask mask) const { return With(&FieldSpec::laws, mask); }
  constexpr FieldSpec Tunable() const { return With(&FieldSpec::tunable, true); }
  constexpr FieldSpec NotTunable(std::string_view because) const {
    return With(&FieldSpec::not_tunable_because, because);
  }
  constexpr FieldSpec Required() const { return With(&FieldSpec::required, true); }
};

constexpr FieldSpec Field(std::string_view key, std::string_view doc) {
  FieldSpec spec;
  spec.key = key;
  spec.doc = doc;
  return spec;
}

// A fixed-size Eigen column vector (Vec2, Vec3, Vec4).
template <class T>
concept FieldVector = std::is_base_of_v<Eigen::MatrixBase<T>, T> && T::ColsAtCompileTime == 1 &&
                      T::RowsAtCompileTime > 0;

template <class T>
concept FieldStruct = requires(T& s) {
  VisitFields(s, [](const FieldSpec&, auto&) {});
};

// A struct's own table as a callable, for the functions below that also take a table that is not
// a struct's VisitFields (e.g. the initial state, eight keys over a Vec8).
struct VisitFieldsOf {
  template <class Self, class Visitor>
  void operator()(Self& s, Visitor&& visit) const {
    VisitFields(s, visit);
  }
};

namespace fields_internal {

inline std::string Relation(const FieldRule& rule, bool integral) {
  auto number = [integral](double v) {
    return integral ? FormatNumber(static_cast<long long>(v)) : FormatNumber(v);
  };
  switch (rule.kind) {
    case FieldRule::Kind::kNone:
      return "";
    case FieldRule::Kind::kFinite:
      return "finite";
    case FieldRule::Kind::kPositive:
      return "> 0";
    case FieldRule::Kind::kNonNegative:
      return ">= 0";
    case FieldRule::Kind::kInRange:
      return "in [" + number(rule.min) + ", " + number(rule.max) + "]";
    case FieldRule::Kind::kAtLeast:
      return ">= " + number(rule.min);
    case FieldRule::Kind::kAtMost:
      return "<= " + number(rule.max);
    case FieldRule::Kind::kNotPlusInf:
      return "a number or -inf";
    case FieldRule::Kind::kBounded: {
      const bool low = std::isfinite(rule.min), high = std::isfinite(rule.max);
      if (low && high) {
        return "in " + std::string(rule.min_exclusive ? "(" : "[") + number(rule.min) + ", " +
               number(rule.max) + (rule.max_exclusive ? ")" : "]");
      }
      if (low) return (rule.min_exclusive ? "> " : ">= ") + number(rule.min);
      if (high) return (rule.max_exclusive ? "< " : "<= ") + number(rule.max);
      return "finite";
    }
  }
  return "";
}

inline bool Satisfies(const FieldRule& rule, double v) {
  if (rule.allow_nan && std::isnan(v)) return true;
  switch (rule.kind) {
    case FieldRule::Kind::kNone:
      return true;
    case FieldRule::Kind::kFinite:
      return std::isfinite(v);
    case FieldRule::Kind::kPositive:
      return v > 0.0 && (std::isfinite(v) || rule.allow_infinity);
    case FieldRule::Kind::kNonNegative:
      return std::isfinite(v) && v >= 0.0;
    case FieldRule::Kind::kInRange:
      return v >= rule.min && v <= rule.max;
    case FieldRule::Kind::kAtLeast:
      return v >= rule.min;
    case FieldRule::Kind::kAtMost:
      return !(v > rule.max);
    case FieldRule::Kind::kNotPlusInf:
      return !std::isnan(v) && v != std::numeric_limits<double>::infinity();
    case FieldRule::Kind::kBounded:
      return std::isfinite(v) && (rule.min_exclusive ? v > rule.min : v >= rule.min) &&
             (rule.max_exclusive ? v < rule.max : v <= rule.max);
  }
  return true;
}

}  // namespace fields_internal

// "in (0, 10]", "> 0 (inf = no limit)": what `rule` requires, for documents and listings.
inline std::string FieldRuleText(const FieldRule& rule) {
  std::string text = fields_internal::Relation(rule, false);
  if (!rule.note.empty()) text += " " + std::string(rule.note);
  return text;
}

// The reason `rule` refuses `value` ("must be > 0 (inf = no limit), got -1"), or "" when it holds.
template <class T>
std::string FieldRuleViolation(const FieldRule& rule, T value) {
  const double v = static_cast<double>(value);
  if (fields_internal::Satisfies(rule, v)) return "";
  std::string reason = "must be " + fields_internal::Relation(rule, std::is_integral_v<T>);
  if (!rule.note.empty()) reason += " " + std::string(rule.note);
  if (rule.show_value) reason += ", got " + FormatNumber(value);
  return reason;
}

// Throws ParameterError(field, reason) for the first of spec.rule, spec.also that `value` breaks.
template <class T>
void CheckFieldValue(const FieldSpec& spec, const std::string& field, T value) {
  for (const FieldRule* rule : {&spec.rule, &spec.also}) {
    std::string reason = FieldRuleViolation(*rule, value);
    if (!reason.empty()) throw ParameterError(field, std::move(reason));
  }
}

// The name of component i of a vector field: its component key, else the index.
inline std::string ComponentName(const FieldSpec& spec, int i) {
  return spec.components.empty() ? std::to_string(i)
                                 : std::string(spec.components[static_cast<std::size_t>(i)]);
}

// Checks the range rules of every field of `table` over `s` in table order (a vector's components
// one by one, field "key/0" or "key/x_m"; a nested struct's fields as "key/field"). ParameterError
// naming the first field out of range.
template <class S, class Table>
void CheckTableRanges(const S& s, Table table, const std::string& prefix = "") {
  table(s, [&prefix](const FieldSpec& spec, const auto& member) {
    using T = std::remove_cvref_t<decltype(member)>;
    const std::string field = prefix + std::string(spec.key);
    if constexpr (FieldVector<T>) {
      for (int i = 0; i < member.size(); ++i) {
        CheckFieldValue(spec, field + "/" + ComponentName(spec, i), member[i]);
      }
    } else if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      CheckFieldValue(spec, field, member);
    } else if constexpr (FieldStruct<T>) {
      CheckTableRanges(member, VisitFieldsOf{}, field + "/");
    }
  });
}

// The same over the struct's own table (VisitFields): what a Validate() calls first.
template <FieldStruct S>
void CheckFieldRanges(const S& s, const std::string& prefix = "") {
  CheckTableRanges(s, VisitFieldsOf{}, prefix);
}

// The name of an enum value in `choices` ("" if it has none), and the value of a name.
template <class E>
requires std::is_enum_v<E>
constexpr std::string_view ChoiceName(std::span<const FieldChoice> choices, E value) {
  for (const FieldChoice& c : choices) {
    if (c.value == static_cast<int>(value)) return c.name;
  }
  return "";
}
template <class E>
requires std::is_enum_v<E>
constexpr bool ParseChoice(std::span<const FieldChoice> choices, std::string_view name, E* value) {
  for (const FieldChoice& c : choices) {
    if (c.name == name) {
      *value = static_cast<E>(c.value);
      return true;
    }
  }
  return false;
}

}  // namespace cranebench
