//! TR-BDF2 (Bank et al. 1985; error estimate and analysis: Hosea & Shampine 1996, the method
//! of MATLAB's ode23tb): a trapezoidal stage to `t + gamma*h` and a BDF2 stage to `t + h`,
//! `gamma = 2 - sqrt(2)`. L-stable, stiffly accurate, second order, one Newton matrix
//! `I - d*h*J` (d = gamma/2) for both stages. The embedded third-order solution gives the
//! error estimate, filtered through the Newton matrix so that stiff components do not
//! inflate it. Jacobian by forward differences, kept across steps while Newton converges in a
//! few iterations (refreshed after contact changes and input changes); LU with partial
//! pivoting, all in preallocated buffers. Dense output: cubic Hermite on the step.
// Index loops over parallel buffers are the clearest form of these kernels.
#![allow(clippy::needless_range_loop)]

use super::OdeSystem;

const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;
const D: f64 = GAMMA / 2.0;
/// Weights of the BDF2 stage: `y1 = y0 + h*(W*f0 + W*f2 + D*f3)`.
const W: f64 = std::f64::consts::SQRT_2 / 4.0;
/// Embedded third-order weights minus the second-order ones.
const E1: f64 = (1.0 - W) / 3.0 - W;
const E2: f64 = (3.0 * W + 1.0) / 3.0 - W;
const E3: f64 = D / 3.0 - D;
const MAX_NEWTON: usize = 10;
/// Newton stops when the update is this small in the error norm.
const NEWTON_TOL: f64 = 1e-3;
/// More iterations than this and the Jacobian is refreshed at the next step.
const SLOW_NEWTON: usize = 4;

#[derive(Debug, Clone)]
pub struct TrBdf2 {
    len: usize,
    /// Components solved by Newton; the rest are quadratures computed explicitly.
    n_dyn: usize,
    f0: Vec<f64>,
    z2: Vec<f64>,
    f2: Vec<f64>,
    z3: Vec<f64>,
    f3: Vec<f64>,
    tmp: Vec<f64>,
    ftmp: Vec<f64>,
    res: Vec<f64>,
    err: Vec<f64>,
    y0: Vec<f64>,
    jac: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    h: f64,
    /// The Jacobian is current, and the step size its LU was formed with.
    jac_valid: bool,
    lu_h: f64,
    pub newton_failures: u64,
}

impl TrBdf2 {
    pub fn new(len: usize, n_dyn: usize) -> TrBdf2 {
        let v = || vec![0.0; len];
        TrBdf2 {
            len,
            n_dyn,
            f0: v(),
            z2: v(),
            f2: v(),
            z3: v(),
            f3: v(),
            tmp: v(),
            ftmp: v(),
            res: v(),
            err: v(),
            y0: v(),
            jac: vec![0.0; n_dyn * n_dyn],
            lu: vec![0.0; n_dyn * n_dyn],
            piv: vec![0; n_dyn],
            h: 0.0,
            jac_valid: false,
            lu_h: f64::NAN,
            newton_failures: 0,
        }
    }

    pub fn f0_mut(&mut self) -> &mut [f64] {
        &mut self.f0
    }

    pub fn f0(&self) -> &[f64] {
        &self.f0
    }

    pub fn y_new(&self) -> &[f64] {
        &self.z3
    }

    pub fn f_new(&self) -> &[f64] {
        &self.f3
    }

    pub fn err(&self) -> &[f64] {
        &self.err
    }

    fn jacobian<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64]) {
        let nd = self.n_dyn;
        self.tmp.copy_from_slice(y);
        for j in 0..nd {
            let scale = y[j].abs().max(1e6 * sys.atol()[j]);
            let eps = f64::EPSILON.sqrt() * scale;
            self.tmp[j] = y[j] + eps;
            let inv = 1.0 / (self.tmp[j] - y[j]);
            sys.rhs(t, &self.tmp, &mut self.ftmp);
            self.tmp[j] = y[j];
            for i in 0..nd {
                self.jac[i * nd + j] = (self.ftmp[i] - self.f0[i]) * inv;
            }
        }
    }

    fn factor(&mut self, h: f64) -> bool {
        let nd = self.n_dyn;
        for i in 0..nd {
            for j in 0..nd {
                let id = if i == j { 1.0 } else { 0.0 };
                self.lu[i * nd + j] = id - D * h * self.jac[i * nd + j];
            }
        }
        lu_factor(&mut self.lu, nd, &mut self.piv)
    }

    /// Solve the stage equation `z = base + D*h*f(tz, z)` by simplified Newton, `z` holding the
    /// predictor on entry; `base` is in `self.tmp`. Leaves `f(tz, z)` in `fz`. Returns the number
    /// of iterations, `None` when Newton does not converge.
    fn newton<S: OdeSystem>(sys: &S, parts: NewtonParts<'_>, tz: f64, h: f64) -> Option<usize> {
        let NewtonParts {
            z,
            fz,
            base,
            res,
            lu,
            piv,
            n_dyn,
        } = parts;
        let mut last = f64::INFINITY;
        for it in 1..=MAX_NEWTON {
            sys.rhs(tz, z, fz);
            for i in 0..n_dyn {
                res[i] = base[i] + D * h * fz[i] - z[i];
            }
            lu_solve(lu, n_dyn, piv, &mut res[..n_dyn]);
            let mut norm = 0.0;
            for i in 0..n_dyn {
                z[i] += res[i];
                let sc = sys.atol()[i] + sys.rtol()[i] * z[i].abs();
                norm += (res[i] / sc).powi(2);
            }
            let norm = (norm / n_dyn.max(1) as f64).sqrt();
            if !norm.is_finite() || norm > 2.0 * last && last < f64::INFINITY {
                return None;
            }
            last = norm;
            if norm <= NEWTON_TOL {
                sys.rhs(tz, z, fz);
                for i in n_dyn..z.len() {
                    z[i] = base[i] + D * h * fz[i];
                }
                return Some(it);
            }
        }
        None
    }

    /// The kept Jacobian, whether it is current and the step size of its LU; the LU is formed
    /// again from them (a deterministic function of both), so a restored solver continues with
    /// the Newton matrix the saved one had.
    pub fn visit_cache<V: crate::codec::Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        use crate::codec::Codec;
        crate::codec::fixed(v, &mut self.jac, "TR-BDF2 Jacobian")?;
        self.jac_valid.visit(v)?;
        self.lu_h.visit(v)?;
        self.newton_failures.visit(v)?;
        if self.jac_valid && self.lu_h.is_finite() && !self.factor(self.lu_h) {
            self.jac_valid = false;
            self.lu_h = f64::NAN;
        }
        Ok(())
    }

    /// Forget the Jacobian (the contact mode or an input changed).
    pub fn invalidate(&mut self) {
        self.jac_valid = false;
    }

    /// One attempted step; `f0` must hold `f(t, y)`. The Jacobian is kept across steps while
    /// Newton converges quickly; a failure with a kept Jacobian retries with a fresh one.
    /// Returns false when Newton failed (the caller shrinks the step).
    pub fn attempt<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) -> bool {
        self.h = h;
        self.y0.copy_from_slice(y);
        for retry in 0..2 {
            let fresh = !self.jac_valid || retry == 1;
            if fresh {
                self.jacobian(sys, t, y);
                self.jac_valid = true;
                self.lu_h = f64::NAN;
            }
            if self.lu_h != h {
                if !self.factor(h) {
                    self.jac_valid = false;
                    return false;
                }
                self.lu_h = h;
            }
            match self.stages(sys, t, y, h) {
                Some(iterations) => {
                    if iterations > SLOW_NEWTON {
                        self.jac_valid = false;
                    }
                    return true;
                }
                None if fresh => break,
                None => {}
            }
        }
        self.newton_failures += 1;
        self.jac_valid = false;
        false
    }

    /// Both stages and the error estimate with the current Newton matrix; the largest number of
    /// Newton iterations, `None` if a stage did not converge.
    fn stages<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) -> Option<usize> {
        let len = self.len;
        for i in 0..len {
            self.tmp[i] = y[i] + D * h * self.f0[i];
            self.z2[i] = y[i] + GAMMA * h * self.f0[i];
        }
        let it2 = Self::newton(
            sys,
            NewtonParts {
                z: &mut self.z2,
                fz: &mut self.f2,
                base: &self.tmp,
                res: &mut self.res,
                lu: &self.lu,
                piv: &self.piv,
                n_dyn: self.n_dyn,
            },
            t + GAMMA * h,
            h,
        )?;
        for i in 0..len {
            self.tmp[i] = y[i] + W * h * (self.f0[i] + self.f2[i]);
            self.z3[i] = self.tmp[i] + D * h * self.f2[i];
        }
        let it3 = Self::newton(
            sys,
            NewtonParts {
                z: &mut self.z3,
                fz: &mut self.f3,
                base: &self.tmp,
                res: &mut self.res,
                lu: &self.lu,
                piv: &self.piv,
                n_dyn: self.n_dyn,
            },
            t + h,
            h,
        )?;
        for i in 0..len {
            self.err[i] = h * (E1 * self.f0[i] + E2 * self.f2[i] + E3 * self.f3[i]);
        }
        lu_solve(&self.lu, self.n_dyn, &self.piv, &mut self.err[..self.n_dyn]);
        Some(it2.max(it3))
    }

    /// State at fraction `theta` of the attempted step (cubic Hermite).
    pub fn dense(&self, theta: f64, out: &mut [f64]) {
        let (s, h) = (theta, self.h);
        let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        let h10 = s * (1.0 - s) * (1.0 - s);
        let h01 = s * s * (3.0 - 2.0 * s);
        let h11 = s * s * (s - 1.0);
        for (i, o) in out.iter_mut().enumerate().take(self.len) {
            *o = h00 * self.y0[i] + h * h10 * self.f0[i] + h01 * self.z3[i] + h * h11 * self.f3[i];
        }
    }

    pub fn accept(&mut self) {
        self.f0.copy_from_slice(&self.f3);
    }
}

struct NewtonParts<'a> {
    z: &'a mut [f64],
    fz: &'a mut [f64],
    base: &'a [f64],
    res: &'a mut [f64],
    lu: &'a [f64],
    piv: &'a [usize],
    n_dyn: usize,
}

/// In-place LU with partial pivoting of the row-major `n x n` matrix `a`. False if singular.
fn lu_factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    for k in 0..n {
        let mut p = k;
        for i in k + 1..n {
            if a[i * n + k].abs() > a[p * n + k].abs() {
                p = i;
            }
        }
        piv[k] = p;
        if a[p * n + k] == 0.0 || !a[p * n + k].is_finite() {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let inv = 1.0 / a[k * n + k];
        for i in k + 1..n {
            let l = a[i * n + k] * inv;
            a[i * n + k] = l;
            if l != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= l * a[k * n + j];
                }
            }
        }
    }
    true
}

fn lu_solve(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    for k in 0..n {
        b.swap(k, piv[k]);
    }
    for i in 0..n {
        let mut s = b[i];
        for j in 0..i {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_weights_are_third_order() {
        // c = [0, gamma, 1]; a21 = a22 = D; a31 = a32 = W, a33 = D.
        let c = [0.0, GAMMA, 1.0];
        let b = [W, W, D];
        let bh = [E1 + W, E2 + W, E3 + D];
        let a = [[0.0, 0.0, 0.0], [D, D, 0.0], [W, W, D]];
        let sum = |w: &[f64; 3], f: &dyn Fn(usize) -> f64| (0..3).map(|i| w[i] * f(i)).sum::<f64>();
        for w in [&b, &bh] {
            assert!((sum(w, &|_| 1.0) - 1.0).abs() < 1e-15);
            assert!((sum(w, &|i| c[i]) - 0.5).abs() < 1e-15);
        }
        assert!((sum(&bh, &|i| c[i] * c[i]) - 1.0 / 3.0).abs() < 1e-15);
        let ac = |i: usize| (0..3).map(|j| a[i][j] * c[j]).sum::<f64>();
        assert!((sum(&bh, &ac) - 1.0 / 6.0).abs() < 1e-15);
        for i in 0..3 {
            let row: f64 = a[i].iter().sum();
            assert!((row - c[i]).abs() < 1e-15);
        }
    }

    #[test]
    fn lu_solves_a_pivoting_system() {
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let mut piv = vec![0; 3];
        assert!(lu_factor(&mut a, 3, &mut piv));
        let mut b = vec![5.0, 3.0, 4.0]; // x = [1, 2, 1]
        lu_solve(&a, 3, &piv, &mut b);
        for (x, e) in b.iter().zip([1.0, 2.0, 1.0]) {
            assert!((x - e).abs() < 1e-14);
        }
    }
}
