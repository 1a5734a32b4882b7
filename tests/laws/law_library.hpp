// A law library opened the way cranebench opens one (dlopen, the entry cranebench_law_v1, never
// closed), and one run of it: the host's side of include/cranebench/law.h in its plainest form,
// for the tests of the example laws. (cranebench's own loader, with its checks and messages, is
// controllers/'s; these tests need only the calls.)
#pragma once

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cranebench/law.h"

namespace cranebench::law_test {

// The description of the law in the library at `path`; a test failure (and nullptr) when it does
// not load. The library stays loaded, as cranebench never unloads a law.
inline const cranebench_law* OpenLaw(const char* path) {
  void* handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    ADD_FAILURE() << "dlopen(" << path << "): " << dlerror();
    return nullptr;
  }
  using Entry = const cranebench_law* (*)();
  void* symbol = dlsym(handle, CRANEBENCH_LAW_ENTRY_NAME);
  if (symbol == nullptr) {
    ADD_FAILURE() << path << ": no symbol " << CRANEBENCH_LAW_ENTRY_NAME;
    return nullptr;
  }
  Entry entry;
  static_assert(sizeof entry == sizeof symbol);
  std::memcpy(&entry, &symbol, sizeof entry);
  return entry();
}

// The gain slots of the law's defaults: one per scalar field, two per per-axis field.
inline std::vector<double> DefaultGains(const cranebench_law& law) {
  std::vector<double> gains;
  for (uint32_t i = 0; i < law.field_count; ++i) {
    const cranebench_field& field = law.fields[i];
    gains.push_back(field.default_value[0]);
    if (field.shape == CRANEBENCH_PER_AXIS) gains.push_back(field.default_value[1]);
  }
  return gains;
}

// The first slot of the field `key`; a test failure and -1 when the law has none.
inline int GainSlot(const cranebench_law& law, const char* key) {
  int slot = 0;
  for (uint32_t i = 0; i < law.field_count; ++i) {
    if (std::strcmp(law.fields[i].key, key) == 0) return slot;
    slot += law.fields[i].shape == CRANEBENCH_PER_AXIS ? 2 : 1;
  }
  ADD_FAILURE() << law.name << ": no field " << key;
  return -1;
}

inline std::size_t SignalValues(const cranebench_law& law) {
  std::size_t n = 0;
  for (uint32_t i = 0; i < law.signal_count; ++i) n += law.signals[i].columns;
  return n;
}

// One run: the host-owned memory (zeroed, aligned for any type), gains, signals and message.
class LawRun {
 public:
  LawRun(const cranebench_law& law, std::vector<double> gains)
      : law_(law),
        gains_(std::move(gains)),
        memory_(new std::max_align_t[law.memory_size / sizeof(std::max_align_t) + 1]()),
        signals_(SignalValues(law), 0.0) {}

  // init's status; message() says why on CRANEBENCH_FAILED.
  int Init(const cranebench_crane& nominal, double sample_period_s = 1e-3,
           double force_limit_N = HUGE_VAL) {
    cranebench_init_args args{};
    args.gains = gains_.data();
    args.gain_count = static_cast<uint32_t>(gains_.size());
    args.nominal = nominal;
    args.sample_period_s = sample_period_s;
    args.force_limit_N = force_limit_N;
    message_[0] = '\0';
    return law_.init(&args, memory_.get(), message_, sizeof message_);
  }

  // step's status; force_N is NaN before it, as the host sets it.
  int Step(const cranebench_measurement& m, const cranebench_reference& ref) {
    output_.force_N[0] = output_.force_N[1] = std::numeric_limits<double>::quiet_NaN();
    output_.signals = signals_.data();
    output_.message = message_;
    output_.message_size = sizeof message_;
    message_[0] = '\0';
    return law_.step(memory_.get(), gains_.data(), &m, &ref, &output_);
  }

  const cranebench_output& output() const { return output_; }
  const std::vector<double>& signals() const { return signals_; }
  std::string message() const { return message_; }

 private:
  const cranebench_law& law_;
  std::vector<double> gains_;
  std::unique_ptr<std::max_align_t[]> memory_;
  std::vector<double> signals_;
  cranebench_output output_{};
  char message_[256] = {};
};

}  // namespace cranebench::law_test
