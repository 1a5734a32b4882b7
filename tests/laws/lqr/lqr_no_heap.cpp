// lqr_no_heap LQR.so: the law's init and step never touch the heap. malloc and its kin are
// interposed here (the executable's definitions come first for every library it loads) and
// counted while armed: around init (with and without integral action, and a refused one) and
// 20000 steps on a moving ship. A first armed malloc of our own checks that the count sees it.
// Exit status 0: no allocation; 1: some (printed); 2: bad usage or the library did not load.
#include <dlfcn.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cranebench/law.h"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);
}

namespace {
std::atomic<bool> armed{false};
std::atomic<long> allocations{0};
void Count() {
  if (armed.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  Count();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  Count();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  Count();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  Count();
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
void free(void* pointer) {
  __libc_free(pointer);
}
}

namespace {

// Per-run buffers, static: nothing of ours allocates while armed.
alignas(std::max_align_t) unsigned char memory[1 << 16];
double gains[64];
double signals[64];
char message[256];

long Armed(void (*work)()) {
  allocations = 0;
  armed = true;
  work();
  armed = false;
  return allocations.load();
}

const cranebench_law* law = nullptr;

cranebench_init_args Args() {
  cranebench_init_args args{};
  args.gains = gains;
  args.gain_count = 0;
  for (uint32_t i = 0; i < law->field_count; ++i) {
    const cranebench_field& f = law->fields[i];
    gains[args.gain_count++] = f.default_value[0];
    if (f.shape == CRANEBENCH_PER_AXIS) gains[args.gain_count++] = f.default_value[1];
  }
  args.nominal = {3.0, 0.73, 0.32, 0.9, 9.81, 0.0, 0.0, 1e-3, 0.0};
  args.sample_period_s = 1e-3;
  args.force_limit_N = 50.0;
  return args;
}

int init_status[3];

void InitThreeWays() {
  cranebench_init_args args = Args();
  init_status[0] = law->init(&args, memory, message, sizeof message);
  gains[8] = gains[9] = 100.0;  // q_integral_per_m2s2: integral action, five states
  args.nominal.trolley_viscous_friction_Nspm = 5.0;
  init_status[1] = law->init(&args, memory, message, sizeof message);
  gains[0] = gains[8] = 0.0;  // q_position_per_m2/0 = 0 without integral: refused
  init_status[2] = law->init(&args, memory, message, sizeof message);
}

void Steps() {
  cranebench_init_args args = Args();
  gains[8] = gains[9] = 100.0;
  if (law->init(&args, memory, message, sizeof message) != CRANEBENCH_OK) return;
  cranebench_output out{};
  out.signals = signals;
  out.message = message;
  out.message_size = sizeof message;
  for (int k = 0; k < 20000; ++k) {
    const double t = 1e-3 * k;
    cranebench_measurement m{};
    m.t_s = t;
    m.q[0] = 0.3 + 0.1 * std::sin(t);
    m.q[1] = 0.2 * std::cos(0.7 * t);
    m.q[2] = 0.2 * std::sin(6.0 * t);
    m.q[3] = -0.3 * std::cos(6.0 * t);
    m.ship.roll_rad = 0.03 * std::sin(0.8 * t);
    m.ship.roll_rate_radps = 0.024 * std::cos(0.8 * t);
    m.ship.pitch_rad = 0.02 * std::sin(0.6 * t);
    cranebench_reference ref{};
    ref.position_m[0] = 0.3;
    ref.position_m[1] = 0.42;
    ref.acceleration_mps2[0] = 0.01;
    law->step(memory, gains, &m, &ref, &out);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: lqr_no_heap LQR.so\n");
    return 2;
  }
  void* handle = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  void* entry = handle != nullptr ? dlsym(handle, CRANEBENCH_LAW_ENTRY_NAME) : nullptr;
  if (entry == nullptr) {
    std::fprintf(stderr, "%s: %s\n", argv[1], dlerror());
    return 2;
  }
  const cranebench_law* (*get)();
  std::memcpy(&get, &entry, sizeof get);
  law = get();
  // The count sees an allocation (else a pass would prove nothing).
  static void* volatile probe;
  const long seen = Armed([] { probe = std::malloc(16); });
  std::free(probe);
  const long init = Armed(InitThreeWays);
  const long step = Armed(Steps);
  std::printf("probe: %ld allocation(s); init (x3: %d %d %d): %ld; init + 20000 steps: %ld\n", seen,
              init_status[0], init_status[1], init_status[2], init, step);
  if (seen != 1 || init_status[0] != CRANEBENCH_OK || init_status[1] != CRANEBENCH_OK ||
      init_status[2] != CRANEBENCH_FAILED) {
    std::fprintf(stderr, "the probe or the inits did not go as planned\n");
    return 2;
  }
  return init == 0 && step == 0 ? 0 : 1;
}
