"""Peer for `cargo bench --bench benchmark`: the seed benchmark table computed with NumPy/SciPy.

It is an independent implementation of the same computation (modes by scipy.linalg.eigh, direct
complex solves, a 501-point order sweep refined by scipy's bounded scalar minimiser, one-at-a-
time variations and a 3000-sample Monte Carlo with NumPy's generator), timed without imports.
Prints one JSON line: {"seconds": median wall time of one full table, "values": {...}}.
"""
import json
import sys
import time

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import minimize_scalar

M = np.diag([1.8, 2.4, 12.0, 25.0])
ALPHA, BETA = 84.97, 2.864e-6
RHO, S, R = 1.21, 0.08, 1.0


def stiffness(k1=3.0e8, kg=1.2e9, k23=2.0e8, k34=4.0e8, k4=1.5e8):
    return np.array([
        [k1 + kg, -kg, 0.0, 0.0],
        [-kg, kg + k23, -k23, 0.0],
        [0.0, -k23, k23 + k34, -k34],
        [0.0, 0.0, -k34, k34 + k4],
    ])


def panel(f_hz, K, alpha=ALPHA, beta=BETA, force=100.0):
    w = 2 * np.pi * f_hz
    C = alpha * M + beta * K
    F = np.array([force, -force, 0.0, 0.0], dtype=complex)
    q = np.linalg.solve(K - w * w * M + 1j * w * C, F)
    return q, w


def spl(rpm, **kw):
    f = 23 * rpm / 60.0
    damp = kw.pop("damp", 1.0)
    force = kw.pop("force", 100.0)
    K = stiffness(**kw)
    q, w = panel(f, K, ALPHA * damp, BETA * damp, force)
    v = w * abs(q[3])
    p_rms = RHO * w * S * v / (2 * np.pi * R * np.sqrt(2))
    return 20 * np.log10(p_rms / 20e-6)


def table(samples=3000, seed=2026):
    K = stiffness()
    lam, phi = eigh(K, M)
    omega = np.sqrt(lam)
    zeta = ALPHA / (2 * omega) + BETA * omega / 2
    rpm = np.linspace(1000, 6000, 501)
    levels = np.array([spl(r) for r in rpm])
    i = int(np.argmax(levels))
    res = minimize_scalar(lambda r: -spl(r), bounds=(rpm[i - 1], rpm[i + 1]),
                          method="bounded", options={"xatol": 1e-6})

    def modal_err(f_hz, n):
        q, w = panel(f_hz, K)
        F = np.array([100.0, -100.0, 0.0, 0.0])
        qm = sum(phi[:, r] * (phi[:, r] @ F) /
                 (omega[r] ** 2 - w * w + 2j * zeta[r] * omega[r] * w) for r in range(n))
        return 100 * abs(abs(qm[3]) - abs(q[3])) / abs(q[3])

    oat = [spl(3000, force=80.0), spl(3000, force=120.0), spl(3000, damp=0.75),
           spl(3000, damp=1.25), spl(3000, k34=3.2e8), spl(3000, k34=4.8e8)]
    rng = np.random.default_rng(seed)
    sds = [0.10, 0.10, 0.08, 0.10, 0.20]
    mc = []
    for _ in range(samples):
        f = []
        for sd in sds:
            x = rng.normal(1.0, sd)
            while x <= 0:
                x = rng.normal(1.0, sd)
            f.append(x)
        mc.append(spl(3000, force=100 * f[0], k23=2e8 * f[1], k34=4e8 * f[2],
                      k4=1.5e8 * f[3], damp=f[4]))
    mc = np.array(mc)
    return {
        "f_hz": (omega / (2 * np.pi)).tolist(), "zeta": zeta.tolist(),
        "spl_3000": spl(3000), "sweep_max_rpm": res.x, "sweep_max_spl": -res.fun,
        "modal_err": [modal_err(1150, 2), modal_err(1150, 3), modal_err(2300, 3)],
        "oat": oat, "mc_mean": mc.mean(), "mc_median": float(np.median(mc)),
        "mc_p025": float(np.percentile(mc, 2.5)), "mc_p975": float(np.percentile(mc, 97.5)),
    }


def main():
    reps = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    times = []
    values = None
    for _ in range(reps):
        t0 = time.perf_counter()
        values = table()
        times.append(time.perf_counter() - t0)
    print(json.dumps({"seconds": float(np.median(times)), "values": values}))


if __name__ == "__main__":
    main()
