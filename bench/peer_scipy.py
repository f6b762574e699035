"""Peer for `cargo bench --bench transient`: the same transient models integrated with SciPy's
`solve_ivp` (DOP853, terminal events at every contact change, restarted in the new contact mode),
written independently of the Rust code from docs/model.md section 2.

Cases (all the benchmark model of docs/model.md section 1, pinion speed in rpm):
  linear    3000 rpm, 100 N at 1x GMF, no backlash, 0.2 s from rest
  backlash  3000 rpm, F0 = 100 N, 300 N at 1x GMF, backlash 0.1 um, 0.1 s from static equilibrium
  runup     1000 -> 6000 rpm in 2 s (linear ramp), 100 N at 1x GMF, no backlash, from rest

Usage: peer_scipy.py RTOL ATOL [CASE...]. Prints one JSON object: per case the wall time (s),
simulated time, right-hand-side evaluations, events and the final state [q, q'], plus the cost of
one right-hand-side call (ns).
"""
import json
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

M = np.array([1.8, 2.4, 12.0, 25.0])
K1, KG, K23, K34, K4 = 3.0e8, 1.2e9, 2.0e8, 4.0e8, 1.5e8
ALPHA, BETA = 84.97, 2.864e-6
KS = np.array([
    [K1, 0.0, 0.0, 0.0],
    [0.0, K23, -K23, 0.0],
    [0.0, -K23, K23 + K34, -K34],
    [0.0, 0.0, -K34, K34 + K4],
])
CS = ALPHA * np.diag(M) + BETA * KS
CM = BETA * KG
G = np.array([1.0, -1.0, 0.0, 0.0])
Z = 23.0
RPM_TO_RAD = np.pi / 30.0


class Case:
    def __init__(self, backlash, f0, force, rpm0, rpm_rate, t_end):
        self.b, self.f0, self.force = backlash, f0, force
        self.rpm0, self.rate, self.t_end = rpm0, rpm_rate, t_end
        self.mode = 1  # 1 drive, 0 free, -1 back
        self.nfev = 0

    def omega(self, t):
        return (self.rpm0 + self.rate * t) * RPM_TO_RAD

    def rhs(self, t, y):
        self.nfev += 1
        q, v = y[0:4], y[4:8]
        x = q[0] - q[1]
        xd = v[0] - v[1]
        if self.b == 0.0:
            fm = KG * x + CM * xd
        elif self.mode == 1:
            fm = max(KG * x + CM * xd, 0.0)
        elif self.mode == -1:
            fm = min(KG * (x + self.b) + CM * xd, 0.0)
        else:
            fm = 0.0
        fe = self.f0 + self.force * np.cos(Z * y[8])
        a = (G * (fe - fm) - KS @ q - CS @ v) / M
        return np.concatenate((v, a, [self.omega(t)]))

    def events(self):
        up = lambda t, y: y[0] - y[1]
        lo = lambda t, y: y[0] - y[1] + self.b
        for f in (up, lo):
            f.terminal = True
        if self.b == 0.0:
            return []
        if self.mode == 1:
            up.direction = -1
            return [up]
        if self.mode == -1:
            lo.direction = 1
            return [lo]
        up.direction = 1
        lo.direction = -1
        return [up, lo]

    def initial(self):
        kt = KS + KG * np.outer(G, G)
        q0 = np.linalg.solve(kt, G * self.f0)
        return np.concatenate((q0, np.zeros(4), [0.0]))

    def run(self, rtol, atol):
        y = self.initial()
        t = 0.0
        events = 0
        while t < self.t_end:
            evs = self.events()
            sol = solve_ivp(self.rhs, (t, self.t_end), y, method="DOP853", rtol=rtol,
                            atol=atol, events=evs or None, max_step=1e-5)
            if sol.status == -1:
                raise RuntimeError(sol.message)
            t, y = sol.t[-1], sol.y[:, -1]
            if sol.status == 1:
                events += 1
                which = next(i for i, te in enumerate(sol.t_events) if len(te))
                t, y = sol.t_events[which][0], sol.y_events[which][0]
                self.switch(evs[which])
        return y, events

    def switch(self, ev):
        # Leaving a flank -> free flight; entering from free flight -> that flank.
        if self.mode != 0:
            self.mode = 0
        elif ev.direction == 1:
            self.mode = 1
        else:
            self.mode = -1


CASES = {
    "linear": lambda: Case(0.0, 0.0, 100.0, 3000.0, 0.0, 0.2),
    "backlash": lambda: Case(1e-7, 100.0, 300.0, 3000.0, 0.0, 0.1),
    "runup": lambda: Case(0.0, 0.0, 100.0, 1000.0, 2500.0, 2.0),
}


def rhs_ns():
    c = CASES["backlash"]()
    y = c.initial()
    n = 20000
    t0 = time.perf_counter()
    for _ in range(n):
        c.rhs(0.0, y)
    return (time.perf_counter() - t0) / n * 1e9


def main():
    rtol, atol = float(sys.argv[1]), float(sys.argv[2])
    names = sys.argv[3:] or list(CASES)
    out = {"rtol": rtol, "atol": atol, "rhs_ns": rhs_ns(), "cases": {}}
    for name in names:
        c = CASES[name]()
        # atol applies to every component; theta (rad) is large but exact to rounding.
        t0 = time.perf_counter()
        y, events = c.run(rtol, atol)
        wall = time.perf_counter() - t0
        out["cases"][name] = {"wall": wall, "t_end": c.t_end, "nfev": c.nfev,
                              "events": events, "final": list(map(float, y[:8]))}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
