// lqr_design_dump: the lqr designs of tests/laws/lqr_cases.hpp as JSON on stdout, for
// lqr_vs_scipy.py to solve the same Riccati equations with SciPy. Per case and channel: the
// discrete system the Riccati equation was solved for (A_d, B_d: with integral action the
// augmented 5-state one), Q (its diagonal), R, and the design's P, K, relative residual, spectral
// radius of A_d − B_d K and number of doublings. Every number with 17 significant digits, so the
// comparison sees the design's doubles. A case whose design fails is printed with its message
// (and fails the Python test). Exit status 0.
#include <cstdio>

#include "../lqr_cases.hpp"
#include "lqr_design.hpp"

namespace {

using cranebench::law_test::LqrCase;
using cranebench::law_test::LqrCases;
namespace lqr = cranebench::lqr;

void PrintRow(const double* values, int n) {
  std::printf("[");
  for (int j = 0; j < n; ++j) std::printf("%s%.17g", j > 0 ? ", " : "", values[j]);
  std::printf("]");
}

template <class M>
void PrintMatrix(const M& m, int n) {
  std::printf("[");
  for (int i = 0; i < n; ++i) {
    double row[5];
    for (int j = 0; j < n; ++j) row[j] = m(i, j);
    if (i > 0) std::printf(", ");
    PrintRow(row, n);
  }
  std::printf("]");
}

template <class V>
void PrintVector(const V& v, int n) {
  double values[5];
  for (int j = 0; j < n; ++j) values[j] = v(j);
  PrintRow(values, n);
}

}  // namespace

int main() {
  std::printf("{\"cases\": [\n");
  bool first = true;
  for (const LqrCase& c : LqrCases()) {
    for (lqr::Channel channel : {lqr::Channel::kXDelta, lqr::Channel::kYTheta}) {
      lqr::ChannelDesign design;
      char message[512] = "";
      const bool ok = lqr::DesignChannel(c.crane, channel, c.sample_period_s, c.weights, &design,
                                         message, sizeof message);
      const int n = design.states;
      std::printf("%s  {\"name\": \"%s\", \"channel\": \"%s\", \"ok\": %s, \"message\": \"%s\",\n",
                  first ? "" : ",\n", c.name, lqr::ChannelName(channel), ok ? "true" : "false",
                  message);
      first = false;
      std::printf("   \"sample_period_s\": %.17g, \"states\": %d,\n", c.sample_period_s, n);
      std::printf("   \"A_d\": ");
      PrintMatrix(design.system.a, n);
      std::printf(",\n   \"B_d\": ");
      PrintVector(design.system.b, n);
      std::printf(",\n   \"Q\": ");
      PrintVector(design.q_diagonal, n);
      std::printf(",\n   \"R\": %.17g,\n   \"P\": ", c.weights.input);
      PrintMatrix(design.riccati.p, n);
      std::printf(",\n   \"K\": ");
      PrintVector(design.riccati.k, n);
      std::printf(
          ",\n   \"relative_residual\": %.17g, \"spectral_radius\": %.17g, "
          "\"doublings\": %d}",
          design.riccati.relative_residual, design.riccati.spectral_radius,
          design.riccati.doublings);
    }
  }
  std::printf("\n]}\n");
  return 0;
}
