//! Dormand-Prince 5(4) with the FSAL property and Hairer's 4th-order continuous extension
//! (Hairer, Norsett, Wanner: Solving ODEs I, section II.5/II.6; `dopri5.f`).
// Index loops over parallel buffers are the clearest form of these kernels.
#![allow(clippy::needless_range_loop)]

use super::super::system::System;

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A2: [f64; 1] = [0.2];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [
    19372.0 / 6561.0,
    -25360.0 / 2187.0,
    64448.0 / 6561.0,
    -212.0 / 729.0,
];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
/// Fifth-order weights (also the 7th stage's row: FSAL).
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// b - b_hat.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Dense-output coefficients.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

#[derive(Debug, Clone)]
pub struct Dopri5 {
    len: usize,
    /// Stage derivatives k1..k7, flat; k1 is f at the step start (FSAL).
    k: Vec<f64>,
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
    yerr: Vec<f64>,
    /// Continuous extension r1..r5, flat.
    r: Vec<f64>,
}

impl Dopri5 {
    pub fn new(len: usize) -> Dopri5 {
        Dopri5 {
            len,
            k: vec![0.0; 7 * len],
            ytmp: vec![0.0; len],
            ynew: vec![0.0; len],
            yerr: vec![0.0; len],
            r: vec![0.0; 5 * len],
        }
    }

    pub fn f0_mut(&mut self) -> &mut [f64] {
        &mut self.k[..self.len]
    }

    pub fn f0(&self) -> &[f64] {
        &self.k[..self.len]
    }

    pub fn y_new(&self) -> &[f64] {
        &self.ynew
    }

    pub fn f_new(&self) -> &[f64] {
        &self.k[6 * self.len..]
    }

    pub fn err(&self) -> &[f64] {
        &self.yerr
    }

    fn stage(&mut self, sys: &System, t: f64, y: &[f64], h: f64, s: usize, a: &[f64]) {
        let len = self.len;
        for i in 0..len {
            let mut acc = 0.0;
            for (j, aj) in a.iter().enumerate() {
                acc += aj * self.k[j * len + i];
            }
            self.ytmp[i] = y[i] + h * acc;
        }
        let (_, rest) = self.k.split_at_mut(s * len);
        sys.rhs(t + C[s] * h, &self.ytmp, &mut rest[..len]);
    }

    /// One attempted step of size `h` from `(t, y)`; `f0` must hold `f(t, y)`. Leaves the
    /// candidate in `y_new`, `f_new` and the local error estimate in `err`.
    pub fn attempt(&mut self, sys: &System, t: f64, y: &[f64], h: f64) {
        self.stage(sys, t, y, h, 1, &A2);
        self.stage(sys, t, y, h, 2, &A3);
        self.stage(sys, t, y, h, 3, &A4);
        self.stage(sys, t, y, h, 4, &A5);
        self.stage(sys, t, y, h, 5, &A6);
        self.stage(sys, t, y, h, 6, &B);
        let len = self.len;
        self.ynew.copy_from_slice(&self.ytmp);
        for i in 0..len {
            let mut acc = 0.0;
            for (j, ej) in E.iter().enumerate() {
                acc += ej * self.k[j * len + i];
            }
            self.yerr[i] = h * acc;
        }
    }

    /// Build the continuous extension of the attempted step (call before `accept`).
    pub fn prepare_dense(&mut self, y: &[f64], h: f64) {
        let len = self.len;
        for i in 0..len {
            let k1 = self.k[i];
            let k7 = self.k[6 * len + i];
            let dy = self.ynew[i] - y[i];
            let bspl = h * k1 - dy;
            let mut d = 0.0;
            for (j, dj) in D.iter().enumerate() {
                d += dj * self.k[j * len + i];
            }
            self.r[i] = y[i];
            self.r[len + i] = dy;
            self.r[2 * len + i] = bspl;
            self.r[3 * len + i] = dy - h * k7 - bspl;
            self.r[4 * len + i] = h * d;
        }
    }

    /// State at fraction `theta` of the attempted step.
    pub fn dense(&self, theta: f64, out: &mut [f64]) {
        let len = self.len;
        let th1 = 1.0 - theta;
        for (i, o) in out.iter_mut().enumerate().take(len) {
            let r = |m: usize| self.r[m * len + i];
            *o = r(0) + theta * (r(1) + th1 * (r(2) + theta * (r(3) + th1 * r(4))));
        }
    }

    /// The candidate becomes the new step start: `f0 = f_new` (FSAL).
    pub fn accept(&mut self) {
        let len = self.len;
        self.k.copy_within(6 * len..7 * len, 0);
    }
}
