#!/usr/bin/env python3
"""The lqr design's Riccati solutions against SciPy's (scipy.linalg.solve_discrete_are).

Runs lqr_design_dump (tests/laws/lqr), which prints for every case of tests/laws/lqr_cases.hpp
and both channels the discrete system (A_d, B_d), Q, R and the design's P and K. For each it
solves the same DARE with SciPy (K = (R + BᵀPB)⁻¹BᵀPA) and, as the referee, refines SciPy's P by
Newton's method (Hewer's iteration: K from P, then the Stein equation
P = (A − BK)ᵀP(A − BK) + Q + KᵀRK solved exactly) in 60-digit arithmetic (mpmath) until it stops
moving: the solution of the DARE for the dumped doubles, to far more digits than either solver
keeps. Asserts, norm-wise and relative (‖X − Y‖_F / ‖Y‖_F):
  - the design's P and K within 1e-9 of SciPy's, in every case where SciPy's own solution is
    within 1e-9 of the referee's; a case where it is not is printed as such (SciPy is the one off:
    a closed-loop pole within ~1e-9 of the unit circle makes the DARE that ill-conditioned for
    SciPy's Schur method), and the design is held to the referee alone there;
  - the design's P and K within 1e-9 of the referee's, in every case.
Prints every case's figures and the worst of each comparison.

Usage: lqr_vs_scipy.py LQR_DESIGN_DUMP   (exit 0: every check holds; 1: not)
"""
import json
import subprocess
import sys

import mpmath
import numpy as np
import scipy.linalg

LIMIT = 1e-9
mpmath.mp.dps = 60


def relative(x, y):
    return float(np.linalg.norm(x - y) / np.linalg.norm(y))


def residual(a, b, q, r, p):
    """‖P − AᵀPA + AᵀPB (R + BᵀPB)⁻¹ BᵀPA − Q‖_F / ‖P‖_F, the design's definition."""
    bpa = b.T @ p @ a
    res = a.T @ p @ a - bpa.T @ np.linalg.solve(r + b.T @ p @ b, bpa) + q - p
    return np.linalg.norm(res) / np.linalg.norm(p)


def gain(a, b, r, p):
    return (b.T * p * a) / (r + (b.T * p * b)[0, 0])


def referee(a, b, q, r, p0, steps=12):
    """Newton's method on the DARE from p0 in mpmath: (P, K) as numpy arrays, or None."""
    n = len(a)
    a, b, q, r = mpmath.matrix(a.tolist()), mpmath.matrix(b.tolist()), mpmath.matrix(q.tolist()), \
        mpmath.mpf(float(r[0, 0]))
    p = mpmath.matrix(p0.tolist())
    for _ in range(steps):
        k = gain(a, b, r, p)
        closed = a - b * k
        c = q + k.T * k * r
        # vec(P) column-major: (I − A_cᵀ ⊗ A_cᵀ) vec(P) = vec(C).
        m = mpmath.eye(n * n)
        for i in range(n):
            for j in range(n):
                for u in range(n):
                    for v in range(n):
                        m[j * n + i, v * n + u] -= closed[u, i] * closed[v, j]
        x = mpmath.lu_solve(m, mpmath.matrix([c[i % n, i // n] for i in range(n * n)]))
        p_next = mpmath.matrix(n, n)
        for i in range(n * n):
            p_next[i % n, i // n] = x[i]
        change = mpmath.mnorm(p_next - p, "f") / mpmath.mnorm(p_next, "f")
        p = p_next
        if change < mpmath.mpf(10) ** -40:
            k = gain(a, b, r, p)
            return (np.array([[float(p[i, j]) for j in range(n)] for i in range(n)]),
                    np.array([float(k[0, j]) for j in range(n)]))
    return None


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    dump = json.loads(subprocess.run([sys.argv[1]], check=True, capture_output=True,
                                     text=True).stdout)
    worst_scipy = (0.0, None)
    worst_referee = (0.0, None)
    failures = []
    scipy_off = []
    print(f"{'case':30} {'channel':8} {'n':>1} {'P-scipy':>9} {'K-scipy':>9} {'P-ref':>9} "
          f"{'K-ref':>9} {'scipy-ref':>9} {'residual':>9} {'res scipy':>9} {'rho(A-BK)':>17} "
          f"{'it':>2}")
    for case in dump["cases"]:
        label = f"{case['name']} {case['channel']}"
        if not case["ok"]:
            failures.append(f"{label}: the design failed: {case['message']}")
            continue
        a = np.array(case["A_d"], dtype=float)
        b = np.array(case["B_d"], dtype=float).reshape(-1, 1)
        q = np.diag(case["Q"])
        r = np.array([[case["R"]]])
        p = np.array(case["P"], dtype=float)
        k = np.array(case["K"], dtype=float)
        p_scipy = scipy.linalg.solve_discrete_are(a, b, q, r)
        k_scipy = np.linalg.solve(r + b.T @ p_scipy @ b, b.T @ p_scipy @ a).ravel()
        refereed = referee(a, b, q, r, p_scipy)
        if refereed is None:
            failures.append(f"{label}: Newton's method from SciPy's P did not converge")
            continue
        p_ref, k_ref = refereed
        d = {"P-scipy": relative(p, p_scipy), "K-scipy": relative(k, k_scipy),
             "P-ref": relative(p, p_ref), "K-ref": relative(k, k_ref)}
        scipy_error = max(relative(p_scipy, p_ref), relative(k_scipy, k_ref))
        print(f"{case['name']:30} {case['channel']:8} {case['states']:1d} "
              + " ".join(f"{d[key]:9.2e}" for key in ("P-scipy", "K-scipy", "P-ref", "K-ref"))
              + f" {scipy_error:9.2e} {residual(a, b, q, r, p):9.2e} "
              f"{residual(a, b, q, r, p_scipy):9.2e} {case['spectral_radius']:17.15f} "
              f"{case['doublings']:2d}")
        scipy_trusted = scipy_error <= LIMIT
        if not scipy_trusted:
            scipy_off.append(f"{label}: SciPy's own solution is {scipy_error:.3g} from the "
                             f"referee's (the design's: P {d['P-ref']:.3g}, K {d['K-ref']:.3g})")
        for key, value in d.items():
            against_scipy = key.endswith("scipy")
            if against_scipy and not scipy_trusted:
                continue
            worst = worst_scipy if against_scipy else worst_referee
            if value > worst[0]:
                worst = (value, f"{key[0]} of {label}")
                if against_scipy:
                    worst_scipy = worst
                else:
                    worst_referee = worst
            if not value <= LIMIT:
                failures.append(f"{label}: {key[0]} differs from "
                                f"{'SciPy' if against_scipy else 'the referee'}'s by {value:.3g} "
                                f"(relative, norm-wise), above {LIMIT:g}")
    n = len(dump["cases"])
    print(f"worst relative difference from SciPy: {worst_scipy[0]:.3g} ({worst_scipy[1]}) over "
          f"{n - len(scipy_off)} designs where SciPy is within {LIMIT:g} of the referee")
    print(f"worst relative difference from the referee: {worst_referee[0]:.3g} "
          f"({worst_referee[1]}) over {n} designs; limit {LIMIT:g}")
    for line in scipy_off:
        print("SciPy off:", line)
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
