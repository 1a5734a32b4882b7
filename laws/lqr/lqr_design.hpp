// The design of the lqr law (laws/lqr/lqr.cpp): one swing channel of the crane linearised about
// the hanging payload, discretised exactly for the zero-order hold, optionally augmented with the
// integral of the trolley error, and the discrete LQR gain from the algebraic Riccati equation.
// Pure functions: no I/O, no heap (Eigen fixed-size matrices only), no exceptions; a failure is a
// false return with the reason written into the caller's message buffer, its first word the field
// key at fault, as the law's init reports it.
//
// 1. The linearisation. Ship still (φ = ψ = z = 0), per channel c with its trolley coordinate a
//    and swing angle u: x–δ (s_c = +1) and y–θ (s_c = −1), the sign of the rope direction
//    r = [−cosθ sinδ, sinθ, −cosθ cosδ] of plant/crane_model.hpp: to first order the payload sits
//    at a − s_c l u along the rail. To second order in (u, rates) about u = 0, with the nominal's
//    viscous trolley friction b (force b ȧ on the rail) and swing damping d (torque d u̇ on the
//    angle) as the Rayleigh function D = ½ b ȧ² + ½ d u̇²:
//      T = ½ m_t ȧ² + ½ m_p (ȧ − s_c l u̇)²,   V = const + ½ m_p g l u²,
//    and Lagrange's equations with dissipation, d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ = Q:
//      a: (m_t + m_p) ä − s_c m_p l ü + b ȧ = F
//      u: m_p l² ü − s_c m_p l ä + m_p g l u + d u̇ = 0,  i.e.  l ü = s_c ä − g u − d u̇/(m_p l).
//    Putting the second into the first (s_c² = 1) leaves m_t ä = F − b ȧ − s_c m_p g u − s_c d u̇/l,
//    and that back into the second:
//      ä = (F − b ȧ − s_c m_p g u − s_c (d/l) u̇)/m_t
//      ü = s_c (F − b ȧ)/(m_t l) − g (m_t + m_p) u/(m_t l) − d (m_t + m_p) u̇/(m_t m_p l²).
//    With b = d = 0 this is controllers/sliding_analysis.hpp's linearisation (`analyze`'s):
//    ä = (F − s_c m_p g u)/m_t, ü = s_c F/(m_t l) − g (m_t + m_p) u/(m_t l). States
//    x = [a, u, ȧ, u̇] (the law feeds their errors from the reference), input F:
//      A = [0 0 1 0; 0 0 0 1; 0 −s_c m_p g/m_t −b/m_t −s_c d/(m_t l);
//           0 −g(m_t+m_p)/(m_t l) −s_c b/(m_t l) −d(m_t+m_p)/(m_t m_p l²)],
//      B = [0; 0; 1/m_t; s_c/(m_t l)].
//    Its first column is zero: nothing pulls the trolley back to a place, the position is an
//    integrator (an eigenvalue 0, z = 1 once sampled) whatever b and d. The swing pair is undamped
//    (on the imaginary axis, on the unit circle once sampled) exactly when b = d = 0, the shipped
//    nominal: with b > 0 the swing moves the trolley against its friction and decays too.
//
// 2. The discretisation. F held over [kT_s, (k+1)T_s) (the host's zero-order hold):
//      x_{k+1} = A_d x_k + B_d F_k,   [A_d B_d; 0 1] = exp([A B; 0 0] T_s)
//    (Van Loan's block form of A_d = e^{A T_s}, B_d = ∫_0^{T_s} e^{A s} ds B), the 5×5 exponential
//    by scaling and squaring with a Padé approximant of degree 3 to 13 chosen from the 1-norm
//    (Higham 2005; Eigen's unsupported MatrixFunctions, fixed size, no heap).
//
// 3. The integral action (optional). z_{k+1} = z_k + T_s (a_k − a_ref,k), the law's integrator
//    exactly (explicit Euler, as the law accumulates it), appended as a fifth state:
//      A_i = [A_d 0; T_s e_1ᵀ 1],   B_i = [B_d; 0].
//    It adds a second eigenvalue at z = 1; its eigenvector is the integral alone, e_5.
//
// 4. The gain. The cost Σ_k x_kᵀ Q x_k + R F_k² (Q = diag of the weights, R > 0) is minimised by
//    F_k = −K x_k, K = (R + BᵀPB)⁻¹ BᵀPA, with P the stabilising solution of the discrete
//    algebraic Riccati equation (DARE)
//      P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q.
//    Solved by the structure-preserving doubling algorithm (SDA: Chu, Fan, Lin, Wang 2004/2005):
//      A_0 = A, G_0 = B R⁻¹ Bᵀ, H_0 = Q,   W_k = I + G_k H_k,
//      A_{k+1} = A_k W_k⁻¹ A_k,  G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ,  H_{k+1} = H_k + A_kᵀ H_k
//      W_k⁻¹ A_k.
//    H_k → P quadratically, the error shrinking like ρ(A − BK)^(2^(k+1)): doubling k sums the cost
//    over 2^k samples. A closed-loop pole at 1 − 1e-7 (a pole of 1e-4 1/s at T_s = 1 ms) takes
//    some 30 doublings; the limit is 64 (2^64 samples). Stopped when the relative change of H
//    falls below 1e-14 (Frobenius). Then checked, and refused when any fails:
//      the relative residual ‖P − AᵀPA + AᵀPB K − Q‖_F / ‖P‖_F ≤ 1e-9;
//      P symmetric (‖P − Pᵀ‖_F ≤ 1e-10 ‖P‖_F, then symmetrised) and positive semidefinite (its
//      smallest eigenvalue ≥ −1e-10 times its largest);
//      the spectral radius of A − BK below 1 − 1e-12 (every closed-loop pole inside the circle).
//    A stabilising solution exists exactly when (A, B) is stabilisable (the channel is
//    controllable) and no mode on the unit circle is unobservable through Q^½ (detectability on
//    the circle; Q ≥ 0 diagonal, so a mode is seen by the weights of the states its eigenvector
//    touches). The modes on the circle, from 1. and 3.: the position integrator, eigenvector e_1
//    (seen by q_position alone); with integral action the integral, e_5 (q_integral alone: the
//    position mode becomes its Jordan partner and needs no weight of its own); the undamped swing
//    pair when b = d = 0, whose eigenvector moves a, u, ȧ, u̇ (and z) all at once, so any state
//    weight sees it. Hence the two refusals before any solving: q_position = 0 without integral
//    action, q_integral = 0 with it; the checks above catch what remains (the doubling not
//    converging, a sampling period that hides the swing: T_s a multiple of π/ω).
#pragma once

#include <Eigen/Core>
#include <cstddef>

namespace cranebench::lqr {

// The field keys of the law's weights (lqr.cpp's fields): a refusal names the key at fault.
inline constexpr const char kPositionKey[] = "q_position_per_m2";
inline constexpr const char kAngleKey[] = "q_angle_per_rad2";
inline constexpr const char kVelocityKey[] = "q_velocity_s2_per_m2";
inline constexpr const char kAngleRateKey[] = "q_angle_rate_s2_per_rad2";
inline constexpr const char kIntegralKey[] = "q_integral_per_m2s2";
inline constexpr const char kInputKey[] = "r_per_N2";

// The checks of 4.
inline constexpr double kResidualLimit = 1e-9;
inline constexpr double kSymmetryLimit = 1e-10;
inline constexpr double kDefinitenessLimit = 1e-10;
inline constexpr double kStabilityMargin = 1e-12;
inline constexpr int kMaxDoublings = 64;
inline constexpr double kDoublingTolerance = 1e-14;

// The crane the design believes in (the scenario's nominal; Coulomb friction is no linear term).
struct NominalCrane {
  double trolley_mass_kg = 3.0;
  double payload_mass_kg = 0.73;
  double rope_length_m = 0.32;
  double gravity_mps2 = 9.81;
  double trolley_viscous_friction_Nspm = 0.0;  // b
  double swing_damping_Nmsprad = 0.0;          // d
};

enum class Channel { kXDelta = 0, kYTheta = 1 };
// s_c: +1 for x–δ, −1 for y–θ.
constexpr double CouplingSign(Channel channel) {
  return channel == Channel::kXDelta ? 1.0 : -1.0;
}
// "x-delta", "y-theta".
const char* ChannelName(Channel channel);

template <int N>
using Matrix = Eigen::Matrix<double, N, N>;
template <int N>
using Vector = Eigen::Matrix<double, N, 1>;
template <int N>
using Row = Eigen::Matrix<double, 1, N>;

// A linear channel: x' = A x + B F (continuous) or x_{k+1} = A x_k + B F_k (discrete).
template <int N>
struct LinearSystem {
  Matrix<N> a = Matrix<N>::Zero();
  Vector<N> b = Vector<N>::Zero();
};

// 1. A, B of the channel about the hanging payload, states [a, u, ȧ, u̇]. The crane must be valid
// (masses, length, g > 0; b, d ≥ 0): CheckNominal says so.
LinearSystem<4> LinearizeChannel(const NominalCrane& crane, Channel channel);
// false, and the nominal key at fault in the message, for a crane LinearizeChannel cannot take.
bool CheckNominal(const NominalCrane& crane, char* message, std::size_t message_size);

// 2. The exact zero-order-hold discretisation at T_s > 0.
LinearSystem<4> DiscretizeZeroOrderHold(const LinearSystem<4>& continuous, double sample_period_s);

// 3. The discrete channel with the integral of the trolley error as a fifth state.
LinearSystem<5> AddIntegralAction(const LinearSystem<4>& discrete, double sample_period_s);

// 4. The DARE's stabilising solution and its checks.
template <int N>
struct RiccatiSolution {
  Matrix<N> p = Matrix<N>::Zero();
  Row<N> k = Row<N>::Zero();
  int doublings = 0;               // SDA iterations taken
  double relative_residual = 0.0;  // ‖P − AᵀPA + AᵀPB K − Q‖_F / ‖P‖_F
  double asymmetry = 0.0;          // ‖P − Pᵀ‖_F / ‖P‖_F before symmetrising
  double min_eigenvalue = 0.0;     // of P
  double max_eigenvalue = 0.0;     // of P
  double spectral_radius = 0.0;    // of A − BK
};

// The relative residual ‖P − AᵀPA + AᵀPB (R + BᵀPB)⁻¹BᵀPA − Q‖_F / ‖P‖_F of any symmetric P.
template <int N>
double RiccatiResidual(const LinearSystem<N>& system, const Vector<N>& q_diagonal, double r,
                       const Matrix<N>& p);

// The SDA and the checks of 4. for Q = diag(q_diagonal) ≥ 0, R = r > 0. false with the reason
// (no field named: the caller knows which weights it passed) when a check fails; *solution holds
// what was computed either way.
template <int N>
bool SolveRiccati(const LinearSystem<N>& system, const Vector<N>& q_diagonal, double r,
                  RiccatiSolution<N>* solution, char* message, std::size_t message_size);

extern template double RiccatiResidual<4>(const LinearSystem<4>&, const Vector<4>&, double,
                                          const Matrix<4>&);
extern template double RiccatiResidual<5>(const LinearSystem<5>&, const Vector<5>&, double,
                                          const Matrix<5>&);
extern template bool SolveRiccati<4>(const LinearSystem<4>&, const Vector<4>&, double,
                                     RiccatiSolution<4>*, char*, std::size_t);
extern template bool SolveRiccati<5>(const LinearSystem<5>&, const Vector<5>&, double,
                                     RiccatiSolution<5>*, char*, std::size_t);

// The law's weights of one channel: the diagonal of Q over [a − a_ref, u − u_ref, ȧ − v_ref, u̇, z]
// and R. integral_action adds the fifth state z (the law turns it on where q_integral > 0; a
// design with it on and a zero weight on z is refused: the integral would be undetectable).
struct Weights {
  bool integral_action = false;
  double position = 0.0;    // [1/m²]
  double angle = 0.0;       // [1/rad²]
  double velocity = 0.0;    // [s²/m²]
  double angle_rate = 0.0;  // [s²/rad²]
  double integral = 0.0;    // [1/(m² s²)]
  double input = 0.0;       // R [1/N²], > 0
};

// The whole design of one channel, zero-padded to five states without integral action.
struct ChannelDesign {
  int states = 4;  // 4, or 5 with the integral
  LinearSystem<4> continuous;
  LinearSystem<4> discrete;
  LinearSystem<5> system;  // the one the DARE was solved for (padded with zeros at 4 states)
  Vector<5> q_diagonal = Vector<5>::Zero();
  RiccatiSolution<5> riccati;  // P, K padded with zeros at 4 states
};

// 1.–4. for the nominal crane, the channel, T_s and the weights. false when no stabilising gain
// exists (or a check fails), the message naming the field key(s) first:
//   "q_position_per_m2: with a zero weight on the trolley position ..."
bool DesignChannel(const NominalCrane& crane, Channel channel, double sample_period_s,
                   const Weights& weights, ChannelDesign* design, char* message,
                   std::size_t message_size);

}  // namespace cranebench::lqr
