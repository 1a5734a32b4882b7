// The message of the error a call throws, for tests that check messages whole:
//
//   EXPECT_EQ(ErrorOf([&] { LoadScenario(path); }), path + ":/plant: expected an object, got
//   array"); EXPECT_EQ(ErrorOf<OutputError>([&] { WriteFileAtomically(path, "x"); }), "cannot
//   ..."); EXPECT_EQ(ErrorOf([&] { LoadGainSet(path); }), kNoError);
//
// ErrorOf<E> returns E's what(); kNoError when nothing is thrown; for another exception a marker
// naming its type and message, so that a wrong kind of error fails the comparison visibly.
#pragma once

#include <exception>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <utility>

#include "core/error.hpp"

namespace cranebench::test_support {

inline constexpr const char* kNoError = "<no error>";

template <typename Error>
constexpr const char* ErrorName() {
  if constexpr (std::is_same_v<Error, InputError>) return "an InputError";
  if constexpr (std::is_same_v<Error, OutputError>) return "an OutputError";
  return "the expected error";
}

template <typename Error = InputError, typename F>
std::string ErrorOf(F&& f) {
  try {
    std::forward<F>(f)();
  } catch (const Error& error) {
    return error.what();
  } catch (const std::exception& error) {
    return std::string("<not ") + ErrorName<Error>() + ": " + typeid(error).name() + ": " +
           error.what() + ">";
  }
  return kNoError;
}

}  // namespace cranebench::test_support
