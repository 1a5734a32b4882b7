// bench-law: the cost of one step of any law library, with Google Benchmark and the header alone.
//   bench-law LAW.so [--benchmark_...]
// The law runs with its default gains on the paper's crane (3 kg, 0.73 kg, 0.32 m, 0.9 m) at
// T_s = 1 ms; every iteration is one step on the next of 1000 measurements of a swinging payload
// on a rolling ship (a step sees a new sample every time, as in a run, not one value the branch
// predictor learns). The host's own work per sample (the actuator, the recorder) is not in it.
#include <benchmark/benchmark.h>
#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cranebench/law.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

const cranebench_law* Open(const char* path) {
  void* handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    std::fprintf(stderr, "bench-law: %s\n", dlerror());
    return nullptr;
  }
  void* symbol = dlsym(handle, CRANEBENCH_LAW_ENTRY_NAME);
  if (symbol == nullptr) {
    std::fprintf(stderr, "bench-law: %s: no %s\n", path, CRANEBENCH_LAW_ENTRY_NAME);
    return nullptr;
  }
  const cranebench_law* (*entry)(void);
  std::memcpy(&entry, &symbol, sizeof entry);
  const cranebench_law* law = entry();
  if (law->abi_version != CRANEBENCH_LAW_ABI_VERSION || law->law_size != sizeof(cranebench_law)) {
    std::fprintf(stderr, "bench-law: %s: built against another cranebench/law.h\n", path);
    return nullptr;
  }
  return law;
}

void BM_LawStep(benchmark::State& state, const cranebench_law* law) {
  std::vector<double> gains;
  for (uint32_t i = 0; i < law->field_count; ++i) {
    gains.push_back(law->fields[i].default_value[0]);
    if (law->fields[i].shape == CRANEBENCH_PER_AXIS)
      gains.push_back(law->fields[i].default_value[1]);
  }
  cranebench_init_args args{};
  args.gains = gains.data();
  args.gain_count = static_cast<uint32_t>(gains.size());
  args.nominal = {3.0, 0.73, 0.32, 0.9, 9.81, 0.0, 0.0, 1e-3, 0.0};
  args.sample_period_s = 1e-3;
  args.force_limit_N = 50.0;
  std::unique_ptr<std::max_align_t[]> memory(
      new std::max_align_t[law->memory_size / sizeof(std::max_align_t) + 1]());
  char message[256] = "";
  if (law->init(&args, memory.get(), message, sizeof message) != CRANEBENCH_OK) {
    state.SkipWithError(message);
    return;
  }
  // 1000 samples of 1 s: a 0.3 rad swing at the pendulum's frequency, a 2° roll at 0.125 Hz,
  // the trolley near the paper's circle.
  std::vector<cranebench_measurement> samples(1000);
  std::vector<cranebench_reference> references(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = 1e-3 * static_cast<double>(k), w = std::sqrt(9.81 / 0.32);
    cranebench_measurement& m = samples[k];
    m.t_s = t;
    m.q[0] = 0.3 + 0.01 * std::sin(t);
    m.q[1] = 0.4 + 0.01 * std::cos(t);
    m.q[2] = 0.3 * std::sin(w * t);
    m.q[3] = -0.3 * std::cos(w * t);
    m.qd[0] = 0.01 * std::cos(t);
    m.qd[1] = -0.01 * std::sin(t);
    m.qd[2] = 0.3 * w * std::cos(w * t);
    m.qd[3] = 0.3 * w * std::sin(w * t);
    const double roll_w = 2.0 * kPi * 0.125, roll_a = 2.0 * kPi / 180.0;
    m.ship.roll_rad = roll_a * std::sin(roll_w * t);
    m.ship.roll_rate_radps = roll_a * roll_w * std::cos(roll_w * t);
    m.ship.roll_acc_radps2 = -roll_a * roll_w * roll_w * std::sin(roll_w * t);
    references[k].position_m[0] = 0.3;
    references[k].position_m[1] = 0.42;
  }
  std::size_t signal_values = 0;
  for (uint32_t i = 0; i < law->signal_count; ++i) signal_values += law->signals[i].columns;
  std::vector<double> signals(signal_values, 0.0);
  cranebench_output out{};
  out.signals = signals.data();
  out.message = message;
  out.message_size = sizeof message;
  std::size_t k = 0;
  for (auto _ : state) {
    out.force_N[0] = out.force_N[1] = NAN;
    const int status = law->step(memory.get(), gains.data(), &samples[k], &references[k], &out);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.force_N);
    if (++k == samples.size()) k = 0;
  }
  state.SetLabel(law->name);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (argc != 2) {
    std::fprintf(stderr, "usage: bench-law LAW.so [--benchmark_...]\n");
    return 2;
  }
  const cranebench_law* law = Open(argv[1]);
  if (law == nullptr) return 1;
  benchmark::RegisterBenchmark((std::string("BM_LawStep/") + law->name).c_str(), BM_LawStep, law);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
