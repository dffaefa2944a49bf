#!/usr/bin/env python3
"""Workload BIF with scipy / numpy, for benches/peers/run.sh.

Eq 17: y'' + g y' + a1 y + a2 y^3 + d = F cos(W t), g 0.05, a1 0.1, a2 0.5, d 0.01, F 0.5;
grid W_i = 0.2 + 1.8 i/(N-1); from rest; transient + recorded periods; Poincare points at
t_n = n 2pi/W.

  variant A: scipy.integrate.solve_ivp(method="RK45") (Dormand-Prince 5(4)), rtol = atol = tol,
             t_eval at the stroboscopic times (dense output), one point at a time.
  variant B: fixed-step RK4 with h = T/steps in numpy, vectorized over the points (scipy has no
             fixed-step RK4; this is the fastest plain-numpy form of the same workload).

Only `--subset K` grid points, spread evenly over the N-point grid, are integrated; the CPU
time is scaled by N/K to estimate the full workload. Prints one "RESULT key=value" line;
--dump FILE integrates W = --omega alone (untimed) and writes its Poincare points "y y'".
"""
import argparse
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

G, A1, A2, D, F = 0.05, 0.1, 0.5, 0.01, 0.5


def rhs(w):
    def f(t, x):
        y, v = x
        return [v, F * math.cos(w * t) - (G * v + y * (A1 + A2 * y * y) + D)]
    return f


def dp5_point(w, transient, record, tol):
    period = 2.0 * math.pi / w
    times = period * np.arange(transient + 1, transient + record + 1)
    sol = solve_ivp(rhs(w), (0.0, times[-1]), [0.0, 0.0], method="RK45",
                    rtol=tol, atol=tol, t_eval=times)
    assert sol.success, sol.message
    return sol.y.T, sol.nfev


def rk4_points(ws, transient, record, steps):
    ws = np.asarray(ws, dtype=float)
    h = 2.0 * math.pi / ws / steps
    y = np.zeros_like(ws)
    v = np.zeros_like(ws)

    def acc(t, y, v):
        return F * np.cos(ws * t) - (G * v + y * (A1 + A2 * y * y) + D)

    out = []
    for n in range(transient + record):
        for j in range(steps):
            t = (n * steps + j) * h
            k1y, k1v = v, acc(t, y, v)
            k2y, k2v = v + 0.5 * h * k1v, acc(t + 0.5 * h, y + 0.5 * h * k1y, v + 0.5 * h * k1v)
            k3y, k3v = v + 0.5 * h * k2v, acc(t + 0.5 * h, y + 0.5 * h * k2y, v + 0.5 * h * k2v)
            k4y, k4v = v + h * k3v, acc(t + h, y + h * k3y, v + h * k3v)
            y = y + h / 6.0 * (k1y + 2.0 * (k2y + k3y) + k4y)
            v = v + h / 6.0 * (k1v + 2.0 * (k2v + k3v) + k4v)
        if n + 1 > transient:
            out.append(np.stack([y, v], axis=1))
    return np.stack(out, axis=1)  # (points, record, 2)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--variant", default="A", choices=["A", "B"])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--subset", type=int, default=4)
    ap.add_argument("--transient", type=int, default=500)
    ap.add_argument("--record", type=int, default=200)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--tol", type=float, default=1e-9)
    ap.add_argument("--omega", type=float, default=1.8)
    ap.add_argument("--dump")
    a = ap.parse_args()
    grid = [0.2 + 1.8 * i / (a.n - 1) for i in range(a.n)] if a.n > 1 else [a.omega]
    k = max(1, min(a.subset, a.n))
    idx = [round(i * (a.n - 1) / max(k - 1, 1)) for i in range(k)] if k > 1 else [a.n // 2]
    ws = [grid[i] for i in idx]
    c0 = time.process_time()
    if a.variant == "A":
        steps = 0
        nfev = 0
        for w in ws:
            _, ne = dp5_point(w, a.transient, a.record, a.tol)
            nfev += ne
        # RK45 is FSAL: 6 evaluations per step attempt.
        steps = nfev // 6
    else:
        rk4_points(ws, a.transient, a.record, a.steps)
        steps = len(ws) * (a.transient + a.record) * a.steps
    cpu = time.process_time() - c0
    scale = a.n / len(ws)
    print(f"RESULT tool=scipy variant={a.variant} n={a.n} subset={len(ws)} "
          f"steps={int(steps * scale)} cpu_s={cpu * scale:.4f} cpu_subset_s={cpu:.4f} "
          f"ns_per_step={cpu * 1e9 / max(steps, 1):.3f}")
    if a.dump:
        if a.variant == "A":
            pts, _ = dp5_point(a.omega, a.transient, a.record, a.tol)
        else:
            pts = rk4_points([a.omega], a.transient, a.record, a.steps)[0]
        with open(a.dump, "w") as f:
            for y, v in pts:
                f.write(f"{y:.17e} {v:.17e}\n")


if __name__ == "__main__":
    main()
