#include "sincos_ref.hpp"
#include "sc2.hpp"
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>
#include <time.h>
static double cpu() { timespec ts; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts); return ts.tv_sec + 1e-9 * ts.tv_nsec; }
int main() {
  std::mt19937_64 e(1); std::uniform_real_distribution<double> u(-20, 20), sm(-0.5, 0.5);
  long bad = 0;
  for (int i = 0; i < 10000000; ++i) { double x = i % 2 ? u(e) : sm(e) * (i % 7 ? 1 : 1e-8);
    auto a = cranebench::SinCos(x); auto b = v2::SinCos(x);
    if (memcmp(&a, &b, 16)) ++bad; }
  printf("mismatches %ld\n", bad);
  std::vector<double> xs(4096); for (auto& x : xs) x = sm(e);
  for (int rep = 0; rep < 3; ++rep) {
  double acc = 0; double t0 = cpu();
  for (int it = 0; it < 20000; ++it) for (size_t i = 0; i < xs.size(); i += 4) {
    auto a = cranebench::SinCos(xs[i]), b = cranebench::SinCos(xs[i+1]), c = cranebench::SinCos(xs[i+2]), d = cranebench::SinCos(xs[i+3]);
    acc += a.sin * b.cos + c.sin * d.cos + a.cos*b.sin + c.cos*d.sin; }
  double t1 = cpu();
  for (int it = 0; it < 20000; ++it) for (size_t i = 0; i < xs.size(); i += 4) {
    auto a = v2::SinCos(xs[i]), b = v2::SinCos(xs[i+1]), c = v2::SinCos(xs[i+2]), d = v2::SinCos(xs[i+3]);
    acc += a.sin * b.cos + c.sin * d.cos + a.cos*b.sin + c.cos*d.sin; }
  double t2 = cpu();
  printf("ref %.2f ns/sincos, v2 %.2f ns/sincos (%g)\n", (t1-t0)/(20000.0*4096)*1e9, (t2-t1)/(20000.0*4096)*1e9, acc);
  }
}
