#!/usr/bin/env python3
"""The closed loop of one scenario integrated with SciPy's solve_ivp, for the speed table of the
README (measured once; not part of the test suite).

    build/sjacert show-config > bantam.toml
    /usr/bin/python3 tests/bench/scipy_reference.py bantam.toml [--rk4-only]

Needs python3-scipy (Debian). The model is that of docs/paper-notes.md sections 1-2: plant (1),
SJA arrays (2), robust inverse (5) with the guard (6), reference (7), gust (4), and the controller
u_d = K(mu0 - mu1), mu0 = -(k_s + I)[e - e(0) + gamma int e], mu1' = +beta sgn(e); state
y = [x, x_m, int e, mu1]. Prints the wall time per case and the final ||e||.

Like for like with sjacert's simulator it also runs the fixed-step RK4 of [simulation] step in
NumPy: one case, and 1000 cases vectorised (theta1, theta2 drawn uniformly in the box), and
prints the time per case and RK4 step of each.
"""
import sys
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp


def main(path, skip_solve_ivp=False):
    with open(path, "rb") as f:
        c = tomllib.load(f)
    A = np.array(c["plant"]["A"]); B = np.array(c["plant"]["B"])
    B_hat = np.array(c["plant"].get("B_hat", c["plant"]["B"]))
    n, m = B.shape
    th1_hat = np.array(c["sja"]["theta1_hat"]); th2_hat = np.array(c["sja"]["theta2_hat"])
    th1 = np.array(c["sja"].get("theta1", th1_hat)); th2 = np.array(c["sja"].get("theta2", th2_hat))
    Am = np.array(c["reference"]["A_m"]); Bm = np.array(c["reference"]["B_m"])
    ref = c["reference"]["input"]
    g = c["gust"]
    gdir = np.array(g["direction"])
    ks = np.diag(np.broadcast_to(np.array(c["gains"]["k_s"], dtype=float), (n,)))
    beta = np.broadcast_to(np.array(c["gains"]["beta"], dtype=float), (n,))
    gamma = c["gains"]["gamma"]
    eps_sat = c["controller"]["epsilon_sat"]
    K = np.array(c["controller"]["allocation"]) if "allocation" in c["controller"] else np.linalg.pinv(B_hat)
    x0 = np.array(c["initial"]["x0"]); xm0 = np.array(c["initial"].get("xm0", np.zeros(n)))
    T = c["simulation"]["horizon"]
    e0 = x0 - xm0
    I = np.eye(n)

    def delta(t):
        return ref["amplitude"] * np.sin(ref["frequency"] * t + ref.get("phase", 0.0))

    def gust(t):
        if not g.get("enabled", True):
            return np.zeros(n)
        s = g["V0"] * (t - g["onset"])
        if s < 0.0 or s > 2.0 * g["H"]:
            return np.zeros(n)
        return gdir * (1.0 / g["V0"]) * (g["U_ds"] / 2.0) * (1.0 - np.cos(np.pi * s / g["H"]))

    def rhs(t, y):
        x, xm, ie, mu1 = y[:n], y[n:2 * n], y[2 * n:3 * n], y[3 * n:]
        e = x - xm
        mu0 = -(ks + I) @ (e - e0 + gamma * ie)
        ud = np.minimum(K @ (mu0 - mu1), th2_hat - eps_sat)  # guard (6)
        v = th1_hat / (th2_hat - ud)                          # inverse (5)
        u = th2 - th1 / v                                     # arrays (2)
        return np.concatenate([A @ x + B @ u + gust(t), Am @ xm + Bm * delta(t), e, beta * np.sign(e)])

    y0 = np.concatenate([x0, xm0, np.zeros(n), np.zeros(n)])
    h = c["simulation"]["step"]
    steps = int(round(T / h))

    def rk4(f, y, label, cases):
        start = time.perf_counter()
        for k in range(steps):
            t = k * h
            k1 = f(t, y)
            k2 = f(t + 0.5 * h, y + 0.5 * h * k1)
            k3 = f(t + 0.5 * h, y + 0.5 * h * k2)
            k4 = f(t + h, y + h * k3)
            y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        elapsed = time.perf_counter() - start
        print(f"NumPy RK4 {label} (step {h}, {steps} steps): {elapsed / cases * 1e3:.1f} ms per case, "
              f"{elapsed / cases / steps * 1e9:.0f} ns per case and step")
        return y

    rk4(rhs, y0.copy(), "one case", 1)

    # Vectorised over C cases: rows are cases.
    C = 1000
    rng = np.random.default_rng(1)
    dev1 = c["uncertainty"]["theta1_deviation"]; dev2 = c["uncertainty"]["theta2_deviation"]
    T1 = th1_hat * (1.0 + dev1 * rng.uniform(-1.0, 1.0, (C, m)))
    T2 = th2_hat * (1.0 + dev2 * rng.uniform(-1.0, 1.0, (C, m)))
    KT, BT, AT, AmT, ksI = K.T, B.T, A.T, Am.T, (ks + I).T

    def rhs_batch(t, Y):
        x, xm, ie, mu1 = Y[:, :n], Y[:, n:2 * n], Y[:, 2 * n:3 * n], Y[:, 3 * n:]
        e = x - xm
        mu0 = -(e - e0 + gamma * ie) @ ksI
        ud = np.minimum((mu0 - mu1) @ KT, th2_hat - eps_sat)
        v = th1_hat / (th2_hat - ud)
        u = T2 - T1 / v
        return np.hstack([x @ AT + u @ BT + gust(t), xm @ AmT + Bm * delta(t), e, beta * np.sign(e)])

    rk4(rhs_batch, np.tile(y0, (C, 1)), f"vectorised over {C} cases", C)
    if skip_solve_ivp:
        return

    start = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, T), y0, method="RK45", rtol=1e-6, atol=1e-8)
    elapsed = time.perf_counter() - start
    e_end = sol.y[:n, -1] - sol.y[n:2 * n, -1]
    print(f"solve_ivp RK45 (rtol 1e-6, atol 1e-8): {elapsed * 1e3:.0f} ms per case, {sol.t.size} steps, "
          f"{sol.nfev} right-hand sides, final ||e|| = {np.linalg.norm(e_end):.3g}, status {sol.status}")


if __name__ == "__main__":
    main(sys.argv[1], "--rk4-only" in sys.argv[2:])
