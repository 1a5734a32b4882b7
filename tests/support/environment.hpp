// An environment variable set (or unset) for one scope, restored after it: the process's
// environment, so a binary started inside the scope (RunCranebench) sees it too.
//
//   const test_support::ScopedEnvironment data("CRANEBENCH_DATA_DIR", dir.string());
#pragma once

#include <cstdlib>
#include <optional>
#include <string>

namespace cranebench::test_support {

class ScopedEnvironment {
 public:
  // nullopt unsets the variable.
  ScopedEnvironment(std::string name, const std::optional<std::string>& value)
      : name_(std::move(name)) {
    if (const char* old = std::getenv(name_.c_str())) previous_ = old;
    if (value) {
      ::setenv(name_.c_str(), value->c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }
  ~ScopedEnvironment() {
    if (previous_) {
      ::setenv(name_.c_str(), previous_->c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }
  ScopedEnvironment(const ScopedEnvironment&) = delete;
  ScopedEnvironment& operator=(const ScopedEnvironment&) = delete;

 private:
  std::string name_;
  std::optional<std::string> previous_;
};

}  // namespace cranebench::test_support
