#include "bench/operator_new_count.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_operator_new_calls{0};
}  // namespace

void* operator new(std::size_t size) {
  g_operator_new_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace cranebench::bench {

long OperatorNewCalls() {
  return g_operator_new_calls.load(std::memory_order_relaxed);
}

}  // namespace cranebench::bench
