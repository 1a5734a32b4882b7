#include "lqr_design.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unsupported/Eigen/MatrixFunctions>

namespace cranebench::lqr {
namespace {

// snprintf into the caller's buffer, which may be empty.
template <class... Args>
void Say(char* message, std::size_t size, const char* format, Args... args) {
  if (size > 0) std::snprintf(message, size, format, args...);
}

bool PositiveFinite(double v) {
  return std::isfinite(v) && v > 0.0;
}
bool NonNegativeFinite(double v) {
  return std::isfinite(v) && v >= 0.0;
}

}  // namespace

const char* ChannelName(Channel channel) {
  return channel == Channel::kXDelta ? "x-delta" : "y-theta";
}

bool CheckNominal(const NominalCrane& c, char* message, std::size_t message_size) {
  const struct {
    const char* key;
    double value;
    bool positive;
  } checks[] = {{"trolley_mass_kg", c.trolley_mass_kg, true},
                {"payload_mass_kg", c.payload_mass_kg, true},
                {"rope_length_m", c.rope_length_m, true},
                {"gravity_mps2", c.gravity_mps2, true},
                {"trolley_viscous_friction_Nspm", c.trolley_viscous_friction_Nspm, false},
                {"swing_damping_Nmsprad", c.swing_damping_Nmsprad, false}};
  for (const auto& check : checks) {
    if (check.positive ? !PositiveFinite(check.value) : !NonNegativeFinite(check.value)) {
      Say(message, message_size, "%s: the nominal crane's value must be finite and %s, got %.6g",
          check.key, check.positive ? "> 0" : ">= 0", check.value);
      return false;
    }
  }
  return true;
}

LinearSystem<4> LinearizeChannel(const NominalCrane& c, Channel channel) {
  const double s = CouplingSign(channel);
  const double mt = c.trolley_mass_kg, mp = c.payload_mass_kg, l = c.rope_length_m;
  const double g = c.gravity_mps2, b = c.trolley_viscous_friction_Nspm;
  const double d = c.swing_damping_Nmsprad;
  LinearSystem<4> out;
  out.a(0, 2) = 1.0;
  out.a(1, 3) = 1.0;
  // ä = (F − b ȧ − s m_p g u − s (d/l) u̇)/m_t
  out.a(2, 1) = -s * mp * g / mt;
  out.a(2, 2) = -b / mt;
  out.a(2, 3) = -s * d / (l * mt);
  // ü = s (F − b ȧ)/(m_t l) − g (m_t + m_p) u/(m_t l) − d (m_t + m_p) u̇/(m_t m_p l²)
  out.a(3, 1) = -g * (mt + mp) / (mt * l);
  out.a(3, 2) = -s * b / (mt * l);
  out.a(3, 3) = -d * (mt + mp) / (mt * mp * l * l);
  out.b(2) = 1.0 / mt;
  out.b(3) = s / (mt * l);
  return out;
}

LinearSystem<4> DiscretizeZeroOrderHold(const LinearSystem<4>& continuous, double sample_period_s) {
  Matrix<5> augmented = Matrix<5>::Zero();
  augmented.topLeftCorner<4, 4>() = continuous.a * sample_period_s;
  augmented.topRightCorner<4, 1>() = continuous.b * sample_period_s;
  const Matrix<5> exponential = augmented.exp();
  LinearSystem<4> out;
  out.a = exponential.topLeftCorner<4, 4>();
  out.b = exponential.topRightCorner<4, 1>();
  return out;
}

LinearSystem<5> AddIntegralAction(const LinearSystem<4>& discrete, double sample_period_s) {
  LinearSystem<5> out;
  out.a.topLeftCorner<4, 4>() = discrete.a;
  out.a(4, 0) = sample_period_s;
  out.a(4, 4) = 1.0;
  out.b.head<4>() = discrete.b;
  return out;
}

template <int N>
double RiccatiResidual(const LinearSystem<N>& system, const Vector<N>& q_diagonal, double r,
                       const Matrix<N>& p) {
  const Matrix<N>& a = system.a;
  const Vector<N>& b = system.b;
  const Vector<N> pb = p * b;
  const double denominator = r + b.dot(pb);
  const Row<N> bpa = pb.transpose() * a;  // BᵀPA (P symmetric)
  const Matrix<N> residual = a.transpose() * p * a - (bpa.transpose() * bpa) / denominator +
                             Matrix<N>(q_diagonal.asDiagonal()) - p;
  const double norm = p.norm();
  return norm > 0.0 ? residual.norm() / norm : residual.norm();
}

template <int N>
bool SolveRiccati(const LinearSystem<N>& system, const Vector<N>& q_diagonal, double r,
                  RiccatiSolution<N>* solution, char* message, std::size_t message_size) {
  *solution = RiccatiSolution<N>{};
  if (!(r > 0.0) || !std::isfinite(r) || !q_diagonal.allFinite() ||
      (q_diagonal.array() < 0.0).any()) {
    Say(message, message_size, "the weights must be finite, Q >= 0 and R > 0");
    return false;
  }
  const Matrix<N> identity = Matrix<N>::Identity();
  Matrix<N> a = system.a;
  Matrix<N> g = (system.b * system.b.transpose()) / r;
  Matrix<N> h = q_diagonal.asDiagonal();
  bool converged = false;
  int k = 0;
  while (k < kMaxDoublings && !converged) {
    ++k;
    const Eigen::PartialPivLU<Matrix<N>> w(identity + g * h);
    const Matrix<N> w_a = w.solve(a);  // W⁻¹ A
    const Matrix<N> w_g = w.solve(g);  // W⁻¹ G
    const Matrix<N> h_next = h + a.transpose() * h * w_a;
    g += a * w_g * a.transpose();
    a = a * w_a;
    if (!h_next.allFinite() || !g.allFinite() || !a.allFinite()) {
      solution->doublings = k;
      Say(message, message_size,
          "the doubling of the Riccati equation broke down at iteration %d (a non-finite "
          "value): no stabilising solution",
          k);
      return false;
    }
    const double change = (h_next - h).norm();
    h = h_next;
    converged = change <= kDoublingTolerance * h.norm();
  }
  solution->doublings = k;
  if (!converged) {
    Say(message, message_size,
        "the doubling of the Riccati equation did not converge in %d iterations: no "
        "stabilising solution",
        kMaxDoublings);
    return false;
  }
  const double norm = h.norm();
  solution->asymmetry = norm > 0.0 ? (h - h.transpose()).norm() / norm : 0.0;
  const Matrix<N> p = 0.5 * (h + h.transpose());
  solution->p = p;
  const Vector<N> pb = p * system.b;
  solution->k = (pb.transpose() * system.a) / (r + system.b.dot(pb));
  solution->relative_residual = RiccatiResidual<N>(system, q_diagonal, r, p);
  const Eigen::SelfAdjointEigenSolver<Matrix<N>> p_eigen(p, Eigen::EigenvaluesOnly);
  solution->min_eigenvalue = p_eigen.eigenvalues().minCoeff();
  solution->max_eigenvalue = p_eigen.eigenvalues().maxCoeff();
  const Matrix<N> closed = system.a - system.b * solution->k;
  const Eigen::EigenSolver<Matrix<N>> closed_eigen(closed, false);
  solution->spectral_radius = closed_eigen.eigenvalues().cwiseAbs().maxCoeff();

  if (!(solution->relative_residual <= kResidualLimit)) {
    Say(message, message_size,
        "the Riccati solution's relative residual %.3g is above %.0e (an ill-conditioned "
        "problem: weights too far apart?)",
        solution->relative_residual, kResidualLimit);
    return false;
  }
  if (!(solution->asymmetry <= kSymmetryLimit)) {
    Say(message, message_size, "the Riccati solution is not symmetric (relative asymmetry %.3g)",
        solution->asymmetry);
    return false;
  }
  if (!(solution->min_eigenvalue >=
        -kDefinitenessLimit * std::max(solution->max_eigenvalue, 0.0))) {
    Say(message, message_size,
        "the Riccati solution is not positive semidefinite (eigenvalue %.3g against %.3g)",
        solution->min_eigenvalue, solution->max_eigenvalue);
    return false;
  }
  if (!(solution->spectral_radius < 1.0 - kStabilityMargin)) {
    Say(message, message_size,
        "the gain leaves a closed-loop pole on or outside the unit circle (spectral radius "
        "%.15g): no stabilising solution",
        solution->spectral_radius);
    return false;
  }
  return true;
}

template double RiccatiResidual<4>(const LinearSystem<4>&, const Vector<4>&, double,
                                   const Matrix<4>&);
template double RiccatiResidual<5>(const LinearSystem<5>&, const Vector<5>&, double,
                                   const Matrix<5>&);
template bool SolveRiccati<4>(const LinearSystem<4>&, const Vector<4>&, double, RiccatiSolution<4>*,
                              char*, std::size_t);
template bool SolveRiccati<5>(const LinearSystem<5>&, const Vector<5>&, double, RiccatiSolution<5>*,
                              char*, std::size_t);

bool DesignChannel(const NominalCrane& crane, Channel channel, double sample_period_s,
                   const Weights& weights, ChannelDesign* design, char* message,
                   std::size_t message_size) {
  *design = ChannelDesign{};
  if (!CheckNominal(crane, message, message_size)) return false;
  if (!PositiveFinite(sample_period_s)) {
    Say(message, message_size, "sample_period_s: must be finite and > 0, got %.6g",
        sample_period_s);
    return false;
  }
  const struct {
    const char* key;
    double value;
  } state_weights[] = {{kPositionKey, weights.position},
                       {kAngleKey, weights.angle},
                       {kVelocityKey, weights.velocity},
                       {kAngleRateKey, weights.angle_rate},
                       {kIntegralKey, weights.integral}};
  for (const auto& w : state_weights) {
    if (!NonNegativeFinite(w.value)) {
      Say(message, message_size, "%s: must be finite and >= 0, got %.6g", w.key, w.value);
      return false;
    }
  }
  if (!PositiveFinite(weights.input)) {
    Say(message, message_size, "%s: must be finite and > 0, got %.6g", kInputKey, weights.input);
    return false;
  }
  const bool integral = weights.integral_action;
  // Detectability of the modes on the unit circle (the header, 4.): the integrator whose
  // eigenvector is one state is seen by that state's weight alone.
  if (integral && weights.integral == 0.0) {
    Say(message, message_size,
        "%s: with integral action and a zero weight on the integral of the trolley error the "
        "integral mode (an integrator at z = 1) is not detectable, so no stabilising LQR gain "
        "exists",
        kIntegralKey);
    return false;
  }
  if (!integral && weights.position == 0.0) {
    Say(message, message_size,
        "%s: with a zero weight on the trolley position (and no integral action) the position "
        "mode (an integrator at z = 1) is not detectable, so no stabilising LQR gain exists",
        kPositionKey);
    return false;
  }

  design->continuous = LinearizeChannel(crane, channel);
  design->discrete = DiscretizeZeroOrderHold(design->continuous, sample_period_s);
  design->q_diagonal << weights.position, weights.angle, weights.velocity, weights.angle_rate,
      integral ? weights.integral : 0.0;
  char reason[192] = "";
  bool solved = false;
  if (integral) {
    design->states = 5;
    design->system = AddIntegralAction(design->discrete, sample_period_s);
    solved = SolveRiccati<5>(design->system, design->q_diagonal, weights.input, &design->riccati,
                             reason, sizeof reason);
  } else {
    design->states = 4;
    design->system.a.topLeftCorner<4, 4>() = design->discrete.a;
    design->system.b.head<4>() = design->discrete.b;
    RiccatiSolution<4> four;
    solved = SolveRiccati<4>(design->discrete, design->q_diagonal.head<4>(), weights.input, &four,
                             reason, sizeof reason);
    RiccatiSolution<5>& out = design->riccati;
    out.p.topLeftCorner<4, 4>() = four.p;
    out.k.head<4>() = four.k;
    out.doublings = four.doublings;
    out.relative_residual = four.relative_residual;
    out.asymmetry = four.asymmetry;
    out.min_eigenvalue = four.min_eigenvalue;
    out.max_eigenvalue = four.max_eigenvalue;
    out.spectral_radius = four.spectral_radius;
  }
  if (!solved) {
    Say(message, message_size, "%s, %s, %s, %s%s%s, %s: %s channel: %s", kPositionKey, kAngleKey,
        kVelocityKey, kAngleRateKey, integral ? ", " : "", integral ? kIntegralKey : "", kInputKey,
        ChannelName(channel), reason);
    return false;
  }
  return true;
}

}  // namespace cranebench::lqr
