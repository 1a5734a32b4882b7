/* ngo-hong-smc-c: the Ngo–Hong sliding-mode controller (38)–(39) written again in plain C99
 * against cranebench/law.h alone, a twin of the built-in `ngo-hong-smc`
 * (docs/design.md#controllers, controllers/controller.cpp NgoHongSmcStep):
 *
 *   u = −Γ⁻¹Ψ − Γ⁻¹ K_smc sat(σ/Φ)                                                   (38)–(39)
 *   σ = ė_a + λ1 e_a + λ2 ė_u + λ3 e_u,  e_a = q_a − q_a,d,  e_u = (δ, θ)              (13)
 *   Ψ = η_a − q̈_a,d + λ1 ė_a + λ2 η_u + λ3 ė_u,  Γ = b_a + λ2 b_u                      (16)
 *   q̈ = [η_a; η_u] + [b_a; b_u] u_a from M q̈ + n = [u_a; 0]  (the decoupled model (5)–(10))
 *
 * with M and n of the crane on the NOMINAL parameters and the measured ship motion. Its gain keys
 * are the built-in law's, with the same names, defaults (37), (39) and ranges; the reference
 * acceleration q̈_a,d is always in Ψ, as the built-in law's default
 * include_reference_acceleration = true (the paper's (11) drops it; this twin has no switch).
 *
 * Why a twin: it shows that a law written outside the project, through the C interface alone,
 * runs exactly like a built-in one. It reproduces the built-in law bit for bit, so every
 * computation below is the built-in code's, operation for operation and in the same order:
 * plant/crane_model.cpp (ComputeCraneModel: M and n), plant/crane_model.hpp (Ldlt2,
 * InvertByBlocks, SolveByBlocks), controllers/sliding_mode.cpp (Decouple, ComputeSlidingTerms),
 * controllers/controller.cpp (the 2×2 inverse of Eigen, NgoHongSmcStep) and core/sincos.hpp
 * (SinCos: the project's own sine and cosine, not the C library's). Eigen's fixed-size products
 * and dots are written out as it evaluates them (a 3-vector dot as (a0 b0 + a1 b1) + a2 b2), and a
 * negated matrix is negated before the product (−A x is (−a00) x0 + (−a01) x1: the same number as
 * −(a00 x0 + a01 x1) except for the sign of an exact zero). Compiled with -ffp-contract=off: a
 * fused multiply-add would round once where the built-in code rounds twice
 * (tests/laws/test_ngo_hong_smc_c.cpp compares the forces bit for bit). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cranebench/law.h"

/* The gain slots, in the order of kFields: every field is per axis (x, y). */
enum { kLambda1 = 0, kLambda2 = 2, kLambda3 = 4, kKSmc = 6, kBoundaryLayer = 8, kGainCount = 10 };

static const cranebench_field kFields[] = {
    {.key = "lambda1",
     .unit = "1/s",
     .doc = "λ11, λ12 of (13), on the trolley tracking error (condition (14): > 0)",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {220.0, 150.0},
     .minimum = 0.0,
     .maximum = HUGE_VAL,
     .minimum_exclusive = 1,
     .maximum_exclusive = 0},
    {.key = "lambda2",
     .unit = "m/rad",
     .doc = "λ21, λ22 of (13), on the swing rates (condition (14): the sign of λ3)",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {1e-4, -1e-4},
     .minimum = -HUGE_VAL,
     .maximum = HUGE_VAL,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "lambda3",
     .unit = "m/(rad·s)",
     .doc = "λ31, λ32 of (13), on the swing angles (condition (14): λ3i/λ2i > 0)",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {21.0, -16.0},
     .minimum = -HUGE_VAL,
     .maximum = HUGE_VAL,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "k_smc_N",
     .unit = "m/s² (it multiplies Γ⁻¹, despite the _N)",
     .doc = "K_smc of the Ngo–Hong SMC (39), per axis",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {80.0, 150.0},
     .minimum = 0.0,
     .maximum = HUGE_VAL,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "boundary_layer",
     .unit = "m/s",
     .doc = "Φ of sat(σ/Φ) in the Ngo–Hong SMC, per axis (not in the paper)",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {0.5, 0.5},
     .minimum = 0.0,
     .maximum = HUGE_VAL,
     .minimum_exclusive = 1,
     .maximum_exclusive = 0},
};

/* The traced signals: the built-in law's channels of the same names. */
static const cranebench_signal kSignals[] = {
    {"sigma", "m/s", "σ (13), per axis", 2},
    {"u_eq", "N", "equivalent control −Γ⁻¹Ψ (38), per axis", 2},
    {"u_sw", "N", "switching control −Γ⁻¹ K_smc sat(σ/Φ) (38)–(39), per axis", 2},
    {"psi", "m/s²", "Ψ (16), per axis", 2},
};

/* Per run: the crane the law believes in (step gets no init arguments). */
typedef struct memory {
  cranebench_crane nominal;
} memory;

/* ---- core/sincos.hpp: SinCosScalar (SinCos, its SSE2 form, gives the same bits) ---- */

typedef struct sin_cos {
  double sin, cos;
} sin_cos;

static const double kTwoOverPi = 6.36619772367581382433e-01;
static const double kP1 = 1.57079632673412561417e+00;  /* π/2, first 33 bits */
static const double kP1t = 6.07710050650619224932e-11; /* π/2 − kP1 */
static const double kRound = 6755399441055744.0;       /* 1.5 · 2^52 */
static const double kS[7] = {-1.0 / 6,        1.0 / 120,        -1.0 / 5040,         1.0 / 362880,
                             -1.0 / 39916800, 1.0 / 6227020800, -1.0 / 1307674368000};
static const double kC[7] = {
    1.0 / 24,        -1.0 / 720,         1.0 / 40320,         -1.0 / 3628800,
    1.0 / 479001600, -1.0 / 87178291200, 1.0 / 20922789888000};

static sin_cos SinCos(double x) {
  sin_cos out;
  double k, r, r2, sp, cp, s, c, half_r2, w;
  int i;
  if (!(fabs(x) < 1e5)) {
    out.sin = sin(x);
    out.cos = cos(x);
    return out;
  }
  if (x == 0.0) {
    out.sin = x;
    out.cos = 1.0;
    return out;
  }
  k = (x * kTwoOverPi + kRound) - kRound;
  r = (x - k * kP1) - k * kP1t;
  r2 = r * r;
  sp = kS[6];
  cp = kC[6];
  for (i = 5; i >= 0; --i) {
    sp = kS[i] + r2 * sp;
    cp = kC[i] + r2 * cp;
  }
  s = r + r * r2 * sp;
  half_r2 = 0.5 * r2;
  w = 1.0 - half_r2;
  c = w + (((1.0 - w) - half_r2) + r2 * r2 * cp);
  switch ((long)k & 3) {
    case 0:
      out.sin = s;
      out.cos = c;
      break;
    case 1:
      out.sin = c;
      out.cos = -s;
      break;
    case 2:
      out.sin = -s;
      out.cos = -c;
      break;
    default:
      out.sin = -c;
      out.cos = s;
      break;
  }
  return out;
}

/* ---- plant/crane_model.cpp: the ship rotation applied to vectors (c = cos, s = sin) ---- */

static void RotX(sin_cos a, const double v[3], double out[3]) {
  out[0] = v[0];
  out[1] = a.cos * v[1] - a.sin * v[2];
  out[2] = a.sin * v[1] + a.cos * v[2];
}
static void RotXd(sin_cos a, const double v[3], double out[3]) {
  out[0] = 0.0;
  out[1] = -a.sin * v[1] - a.cos * v[2];
  out[2] = a.cos * v[1] - a.sin * v[2];
}
static void RotXdd(sin_cos a, const double v[3], double out[3]) {
  out[0] = 0.0;
  out[1] = -a.cos * v[1] + a.sin * v[2];
  out[2] = -a.sin * v[1] - a.cos * v[2];
}
static void RotY(sin_cos a, const double v[3], double out[3]) {
  out[0] = a.cos * v[0] + a.sin * v[2];
  out[1] = v[1];
  out[2] = -a.sin * v[0] + a.cos * v[2];
}
static void RotYd(sin_cos a, const double v[3], double out[3]) {
  out[0] = -a.sin * v[0] + a.cos * v[2];
  out[1] = 0.0;
  out[2] = -a.cos * v[0] - a.sin * v[2];
}
static void RotYdd(sin_cos a, const double v[3], double out[3]) {
  out[0] = -a.cos * v[0] - a.sin * v[2];
  out[1] = 0.0;
  out[2] = a.sin * v[0] - a.cos * v[2];
}

/* Eigen's fixed-size 3-vector dot: the first two products summed as one packet, then the third. */
static double Dot3(const double a[3], const double b[3]) {
  return (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
}

/* M (column-major 4×4, m[row + 4 col]) and n of the crane, ComputeCraneModel: only what the
 * decoupled model needs (not the positions, velocities or the payload's Jacobian). */
static void CraneModel(const cranebench_crane* p, const cranebench_measurement* meas, double m[16],
                       double n[4]) {
  const double* q = meas->q;
  const double* qd = meas->qd;
  const cranebench_ship* ship = &meas->ship;
  const sin_cos rx = SinCos(ship->roll_rad), ry = SinCos(ship->pitch_rad);
  const sin_cos delta = SinCos(q[2]), theta = SinCos(q[3]);
  const double roll_rate = ship->roll_rate_radps, pitch_rate = ship->pitch_rate_radps;
  const double crane_point[3] = {q[0], q[1], p->crane_height_m};
  const double crane_velocity[3] = {qd[0], qd[1], 0.0};
  double xc[3], xdc[3], xddc[3], t1[3], t2[3], t3[3], t4[3], t5[3];
  double rd_v[3], rdd_c[3], xv[3], xdv[3], trolley_acc0[3], payload_acc0[3];
  double rail_x[3], rail_y[3], r_d[3], r_t[3], r_dd[3], r_dt[3], r_tt[3];
  double payload_load[3], trolley_load[3], rail_load[3];
  double sd, cd, st, ct, l, dd, dt, mt, mp, g, mpl;
  int i, axis;

  /* Ṙ c and R̈ c with R = R_y(ψ) R_x(φ) (rd_c itself is the trolley's velocity: not needed):
   *   R̈ = ψ̇² R_y'' R_x + ψ̈ R_y' R_x + 2ψ̇φ̇ R_y' R_x' + φ̇² R_y R_x'' + φ̈ R_y R_x'. */
  RotX(rx, crane_point, xc);
  RotXd(rx, crane_point, xdc);
  RotYdd(ry, xc, t1);
  RotYd(ry, xc, t2);
  RotYd(ry, xdc, t3);
  RotXdd(rx, crane_point, xddc);
  RotY(ry, xddc, t4);
  RotY(ry, xdc, t5);
  for (i = 0; i < 3; ++i) {
    rdd_c[i] = (pitch_rate * pitch_rate) * t1[i] + ship->pitch_acc_radps2 * t2[i] +
               (2.0 * pitch_rate * roll_rate) * t3[i] + (roll_rate * roll_rate) * t4[i] +
               ship->roll_acc_radps2 * t5[i];
  }
  RotX(rx, crane_velocity, xv);
  RotYd(ry, xv, t1);
  RotXd(rx, crane_velocity, xdv);
  RotY(ry, xdv, t2);
  for (i = 0; i < 3; ++i) rd_v[i] = pitch_rate * t1[i] + roll_rate * t2[i];
  /* The rails' directions R e_1, R e_2. */
  rail_x[0] = ry.cos;
  rail_x[1] = 0.0;
  rail_x[2] = -ry.sin;
  rail_y[0] = ry.sin * rx.sin;
  rail_y[1] = rx.cos;
  rail_y[2] = ry.cos * rx.sin;

  /* a_t⁰ = 2 Ṙ ċ + R̈ c + z̈ e_Z. */
  for (i = 0; i < 3; ++i) trolley_acc0[i] = 2.0 * rd_v[i] + rdd_c[i];
  trolley_acc0[2] += ship->heave_acc_mps2;

  /* The rope direction r(δ,θ) = (−cosθ sinδ, sinθ, −cosθ cosδ) and its partial derivatives. */
  sd = delta.sin;
  cd = delta.cos;
  st = theta.sin;
  ct = theta.cos;
  r_d[0] = -ct * cd;
  r_d[1] = 0.0;
  r_d[2] = ct * sd;
  r_t[0] = st * sd;
  r_t[1] = ct;
  r_t[2] = st * cd;
  r_dd[0] = ct * sd;
  r_dd[1] = 0.0;
  r_dd[2] = ct * cd;
  r_dt[0] = st * cd;
  r_dt[1] = 0.0;
  r_dt[2] = -st * sd;
  r_tt[0] = ct * sd;
  r_tt[1] = -st;
  r_tt[2] = ct * cd;

  l = p->rope_length_m;
  dd = qd[2];
  dt = qd[3];
  for (i = 0; i < 3; ++i) {
    payload_acc0[i] = trolley_acc0[i] +
                      l * (r_dd[i] * (dd * dd) + 2.0 * r_dt[i] * (dd * dt) + r_tt[i] * (dt * dt));
  }

  /* M = m_t J_tᵀJ_t + m_p J_lᵀJ_l with the Gram matrix's structure (plant/crane_model.cpp). */
  mt = p->trolley_mass_kg;
  mp = p->payload_mass_kg;
  g = p->gravity_mps2;
  mpl = mp * l;
  m[0 + 4 * 0] = m[1 + 4 * 1] = mt + mp;
  m[0 + 4 * 1] = m[1 + 4 * 0] = 0.0;
  m[0 + 4 * 2] = m[2 + 4 * 0] = mpl * Dot3(rail_x, r_d);
  m[0 + 4 * 3] = m[3 + 4 * 0] = mpl * Dot3(rail_x, r_t);
  m[1 + 4 * 2] = m[2 + 4 * 1] = mpl * Dot3(rail_y, r_d);
  m[1 + 4 * 3] = m[3 + 4 * 1] = mpl * Dot3(rail_y, r_t);
  m[2 + 4 * 2] = mpl * l * (ct * ct);
  m[3 + 4 * 3] = mpl * l;
  m[2 + 4 * 3] = m[3 + 4 * 2] = 0.0;

  /* n = J_lᵀ m_p (a_l⁰ + g e_Z) + J_tᵀ m_t (a_t⁰ + g e_Z). */
  for (i = 0; i < 3; ++i) {
    payload_load[i] = mp * payload_acc0[i];
    trolley_load[i] = mt * trolley_acc0[i];
  }
  payload_load[2] += mp * g;
  trolley_load[2] += mt * g;
  for (i = 0; i < 3; ++i) rail_load[i] = payload_load[i] + trolley_load[i];
  n[0] = Dot3(rail_x, rail_load);
  n[1] = Dot3(rail_y, rail_load);
  n[2] = l * Dot3(r_d, payload_load);
  n[3] = l * Dot3(r_t, payload_load);

  /* The rig effects, skipped when zero as the built-in model skips them. */
  if (p->trolley_viscous_friction_Nspm != 0.0 || p->trolley_coulomb_friction_N != 0.0) {
    for (axis = 0; axis < 2; ++axis) {
      const double v = qd[axis];
      n[axis] += p->trolley_viscous_friction_Nspm * v +
                 p->trolley_coulomb_friction_N * tanh(v / p->coulomb_smoothing_mps);
    }
  }
  if (p->swing_damping_Nmsprad != 0.0) {
    n[2] += p->swing_damping_Nmsprad * dd;
    n[3] += p->swing_damping_Nmsprad * dt;
  }
}

/* ---- plant/crane_model.hpp: Ldlt2, a symmetric 2×2 factored as L diag(d1, d2) Lᵀ ---- */

typedef struct ldlt2 {
  double inv_d1, l, inv_d2;
} ldlt2;

/* A 2×2 matrix as its four entries, a(row, col) = a[row + 2 col] (Eigen's column-major). */
static ldlt2 Factor(const double a[4]) {
  ldlt2 f;
  f.inv_d1 = 1.0 / a[0];
  f.l = a[1] * f.inv_d1;
  f.inv_d2 = a[1] == 0.0 && a[3] == a[0] ? f.inv_d1 : 1.0 / (a[3] - f.l * a[1]);
  return f;
}

static void Solve(const ldlt2* f, double v0, double v1, double out[2]) {
  const double x2 = (v1 - f->l * v0) * f->inv_d2;
  out[0] = v0 * f->inv_d1 - f->l * x2;
  out[1] = x2;
}

/* Column by column. */
static void SolveMatrix(const ldlt2* f, const double a[4], double out[4]) {
  Solve(f, a[0], a[1], out);
  Solve(f, a[2], a[3], out + 2);
}

/* ---- controllers/sliding_mode.cpp: Decouple (the Schur complement of the trolley block) ---- */

typedef struct decoupled {
  double eta_a[2], eta_u[2];
  double b_a[4], b_u[4]; /* column-major 2×2 */
} decoupled;

static void Decouple(const double m[16], const double n[4], decoupled* out) {
  /* InvertByBlocks: M = [A B; Bᵀ D], S = D − Bᵀ A⁻¹ B. */
  const double a[4] = {m[0], m[1], m[4], m[5]};
  const double b[4] = {m[8], m[9], m[12], m[13]};
  const double d[4] = {m[10], m[11], m[14], m[15]};
  double a_inv_b[4], schur[4], a_inv_b_t[4], fu[2], xu[2], xa[2], s_inv_c[4], a_inv[4];
  static const double kIdentity[4] = {1.0, 0.0, 0.0, 1.0};
  ldlt2 fa, fs;
  int i, j;
  fa = Factor(a);
  SolveMatrix(&fa, b, a_inv_b);
  for (j = 0; j < 2; ++j) {
    for (i = 0; i < 2; ++i) {
      /* (Bᵀ A⁻¹B)(i, j) = B(0, i) A⁻¹B(0, j) + B(1, i) A⁻¹B(1, j) */
      schur[i + 2 * j] =
          d[i + 2 * j] - (b[0 + 2 * i] * a_inv_b[0 + 2 * j] + b[1 + 2 * i] * a_inv_b[1 + 2 * j]);
    }
  }
  fs = Factor(schur);

  /* η = −M⁻¹n by SolveByBlocks: x_u = S⁻¹(n_u − (A⁻¹B)ᵀ n_a), x_a = A⁻¹ n_a − A⁻¹B x_u. */
  for (i = 0; i < 2; ++i) {
    fu[i] = n[2 + i] - (a_inv_b[0 + 2 * i] * n[0] + a_inv_b[1 + 2 * i] * n[1]);
  }
  Solve(&fs, fu[0], fu[1], xu);
  Solve(&fa, n[0], n[1], xa);
  for (i = 0; i < 2; ++i) {
    out->eta_a[i] = -(xa[i] - (a_inv_b[i + 2 * 0] * xu[0] + a_inv_b[i + 2 * 1] * xu[1]));
    out->eta_u[i] = -xu[i];
  }

  /* b_u = M̄21 = −S⁻¹(A⁻¹B)ᵀ, b_a = M̄11 = A⁻¹ − A⁻¹B M̄21. */
  a_inv_b_t[0] = a_inv_b[0];
  a_inv_b_t[1] = a_inv_b[2];
  a_inv_b_t[2] = a_inv_b[1];
  a_inv_b_t[3] = a_inv_b[3];
  SolveMatrix(&fs, a_inv_b_t, s_inv_c);
  for (i = 0; i < 4; ++i) out->b_u[i] = -s_inv_c[i];
  SolveMatrix(&fa, kIdentity, a_inv);
  for (j = 0; j < 2; ++j) {
    for (i = 0; i < 2; ++i) {
      out->b_a[i + 2 * j] = a_inv[i + 2 * j] - (a_inv_b[i + 2 * 0] * out->b_u[0 + 2 * j] +
                                                a_inv_b[i + 2 * 1] * out->b_u[1 + 2 * j]);
    }
  }
}

/* ---- init and step ---- */

static void Message(char* message, size_t size, const char* text) {
  if (size > 0) snprintf(message, size, "%s", text);
}

static int Init(const cranebench_init_args* args, void* raw_memory, char* message,
                size_t message_size) {
  memory* mem = (memory*)raw_memory;
  const double* gains = args->gains;
  int i;
  if (args->gain_count != kGainCount) {
    Message(message, message_size, "ngo-hong-smc-c: the host passed the wrong number of gains");
    return CRANEBENCH_FAILED;
  }
  for (i = 0; i < 2; ++i) {
    /* (14): λ3i/λ2i > 0; a zero λ2i is allowed (then the surface ignores the swing rate), as
     * ControllerGains::Validate. */
    const double lambda2 = gains[kLambda2 + i], lambda3 = gains[kLambda3 + i];
    if (lambda2 != 0.0 && !(lambda3 / lambda2 > 0.0)) {
      if (message_size > 0) {
        snprintf(message, message_size,
                 "lambda3/%d: must have the sign of lambda2/%d (condition (14)), got %.17g", i, i,
                 lambda3);
      }
      return CRANEBENCH_FAILED;
    }
  }
  mem->nominal = args->nominal;
  return CRANEBENCH_OK;
}

static int Step(void* raw_memory, const double* gains, const cranebench_measurement* meas,
                const cranebench_reference* ref, cranebench_output* output) {
  const memory* mem = (const memory*)raw_memory;
  const double* lambda1 = gains + kLambda1;
  const double* lambda2 = gains + kLambda2;
  const double* lambda3 = gains + kLambda3;
  const double* k_smc = gains + kKSmc;
  const double* phi = gains + kBoundaryLayer;
  double m[16], n[4], e_a[2], ed_a[2], sigma[2], psi[2], gamma[4], gamma_inv[4], neg_inv[4];
  double u_eq[2], u_sw[2], sat[2], ks[2], det, invdet;
  double* signals = output->signals;
  decoupled model;
  int i, j;

  CraneModel(&mem->nominal, meas, m, n);
  Decouple(m, n, &model);

  /* ComputeSlidingTerms: (13), (16) with −q̈_a,d in Ψ. */
  for (i = 0; i < 2; ++i) {
    e_a[i] = meas->q[i] - ref->position_m[i];
    ed_a[i] = meas->qd[i] - ref->velocity_mps[i];
    sigma[i] =
        ed_a[i] + lambda1[i] * e_a[i] + lambda2[i] * meas->qd[2 + i] + lambda3[i] * meas->q[2 + i];
    psi[i] = model.eta_a[i] + lambda1[i] * ed_a[i] + lambda2[i] * model.eta_u[i] +
             lambda3[i] * meas->qd[2 + i];
    psi[i] -= ref->acceleration_mps2[i];
  }
  for (j = 0; j < 2; ++j) {
    for (i = 0; i < 2; ++i)
      gamma[i + 2 * j] = model.b_a[i + 2 * j] + lambda2[i] * model.b_u[i + 2 * j];
  }

  /* Γ⁻¹ as Eigen's closed-form 2×2 inverse: 1/det, then the adjugate's entries times it. */
  det = gamma[0] * gamma[3] - gamma[1] * gamma[2];
  invdet = 1.0 / det;
  gamma_inv[0] = gamma[3] * invdet;
  gamma_inv[1] = -gamma[1] * invdet;
  gamma_inv[2] = -gamma[2] * invdet;
  gamma_inv[3] = gamma[0] * invdet;
  for (i = 0; i < 4; ++i) neg_inv[i] = -gamma_inv[i];

  /* (38) with sgn → sat(σ/Φ), (39). sat as Eigen's cwiseMax(−1).cwiseMin(1) (std::max, std::min:
   * a NaN passes through). */
  for (i = 0; i < 2; ++i) {
    double v = sigma[i] / phi[i];
    v = v < -1.0 ? -1.0 : v;
    v = 1.0 < v ? 1.0 : v;
    sat[i] = v;
    ks[i] = k_smc[i] * sat[i];
  }
  for (i = 0; i < 2; ++i) {
    u_eq[i] = neg_inv[i + 2 * 0] * psi[0] + neg_inv[i + 2 * 1] * psi[1];
    u_sw[i] = neg_inv[i + 2 * 0] * ks[0] + neg_inv[i + 2 * 1] * ks[1];
    output->force_N[i] = u_eq[i] + u_sw[i];
  }

  /* The signals in declaration order: sigma, u_eq, u_sw, psi. */
  for (i = 0; i < 2; ++i) {
    signals[0 + i] = sigma[i];
    signals[2 + i] = u_eq[i];
    signals[4 + i] = u_sw[i];
    signals[6 + i] = psi[i];
  }
  return CRANEBENCH_OK;
}

static const cranebench_law kLaw = {
    CRANEBENCH_LAW_SIZES,
    .name = "ngo-hong-smc-c",
    .description =
        "the Ngo–Hong SMC (38)–(39) written again in C against cranebench/law.h: the built-in "
        "ngo-hong-smc bit for bit",
    .fields = kFields,
    .field_count = sizeof kFields / sizeof kFields[0],
    .signals = kSignals,
    .signal_count = sizeof kSignals / sizeof kSignals[0],
    .memory_size = sizeof(memory),
    .init = Init,
    .step = Step,
};

CRANEBENCH_LAW_EXPORT const cranebench_law* cranebench_law_v1(void) {
  return &kLaw;
}
