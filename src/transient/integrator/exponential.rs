//! Exponential integrator for linear time-invariant models (every mesh without backlash and
//! at constant stiffness, linear bearings, speed-driven): `x' = A x + B w(t)`, where
//! `x = [q, q']` and `w_j = F_ext + k_m e + c_m e'` is the excitation of mesh `j`, which depends
//! on time and the mesh phase only.
//!
//! The homogeneous part is exact (`e^{A h}`, so the step is not limited by the highest mode);
//! within each step the excitation is the quintic through its values at the six
//! Gauss-Legendre nodes, and its response is integrated exactly. Because the nodes are Gauss
//! points, the local error is of order `h^13`, not `h^7`. The work integrals are the 4-point
//! Gauss quadratures (order 8) of their powers at the states at those nodes, and the receiver
//! source is interpolated between these states.
//!
//! The propagators depend on the step length only. They are cached for one length (kept in the
//! serialized state, so that a restored state continues bit-identically); computing them (a
//! matrix exponential per node) allocates, a step with the cached length does not.

use nalgebra::DMatrix;

/// Gauss-Legendre nodes of the excitation on [0, 1].
pub const QF: usize = 6;
pub const FORCING_NODES: [f64; QF] = [
    0.5 - 0.466_234_757_101_576,
    0.5 - 0.330_604_693_233_132_3,
    0.5 - 0.119_309_593_041_598_5,
    0.5 + 0.119_309_593_041_598_5,
    0.5 + 0.330_604_693_233_132_3,
    0.5 + 0.466_234_757_101_576,
];

/// Gauss-Legendre nodes on [0, 1] and weights of the work integrals, where the state is also
/// handed to the receiver model.
pub const Q: usize = 4;
pub const NODES: [f64; Q] = [
    0.5 - 0.430_568_155_797_026_3,
    0.5 - 0.169_990_521_792_428_1,
    0.5 + 0.169_990_521_792_428_1,
    0.5 + 0.430_568_155_797_026_3,
];
pub const WEIGHTS: [f64; Q] = [
    0.173_927_422_568_726_9,
    0.326_072_577_431_273_1,
    0.326_072_577_431_273_1,
    0.173_927_422_568_726_9,
];

/// Propagators of one step length: for each Gauss node and the step end, `e^{A tau}` and the
/// response to the excitation monomials `1, s/h, (s/h)^2` of every mesh, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Exponential {
    dim: usize,
    nm: usize,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    /// Velocity scale that balances `A` before the matrix exponential, 1/s.
    scale: f64,
    h: f64,
    /// Nodes `0..Q`, then the step end: `dim x dim`.
    phi: [Vec<f64>; Q + 1],
    /// Nodes `0..Q`, then the step end: `dim x QF nm`, columns (monomial, mesh).
    gam: [Vec<f64>; Q + 1],
    /// Monomial coefficients from the excitation node values, QF x QF.
    vinv: [[f64; QF]; QF],
}

impl Exponential {
    /// `a`: `2n x 2n` system matrix; `b`: `2n x nm` excitation input matrix.
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>) -> Exponential {
        let dim = a.nrows();
        let nm = b.ncols();
        let n = dim / 2;
        // sqrt of the largest stiffness-to-mass entry: the fastest natural frequency's scale.
        let mut w2: f64 = 1.0;
        for i in n..dim {
            for j in 0..n {
                w2 = w2.max(a[(i, j)].abs());
            }
        }
        Exponential {
            dim,
            nm,
            a,
            b,
            scale: w2.sqrt(),
            h: f64::NAN,
            phi: std::array::from_fn(|_| vec![0.0; dim * dim]),
            gam: std::array::from_fn(|_| vec![0.0; dim * QF * nm]),
            vinv: vandermonde_inverse(),
        }
    }

    /// The step length the propagators are built for (NaN before the first step).
    pub fn step_length(&self) -> f64 {
        self.h
    }

    /// Make the propagators of step length `h` available. A length within 1e-10 of the cached
    /// one (a master's rounded communication grid) reuses it; another one is computed, which
    /// allocates.
    pub fn prepare(&mut self, h: f64) {
        if (h - self.h).abs() > 1e-10 * self.h || self.h.is_nan() {
            self.set_step_length(h);
        }
    }

    /// Build the propagators of exactly `h` (a restored state's length).
    pub fn set_step_length(&mut self, h: f64) {
        if h == self.h {
            return;
        }
        self.h = h;
        for (k, c) in NODES.iter().chain(&[1.0]).enumerate() {
            let (phi, gam) = self.propagator(h, c * h);
            self.phi[k] = phi;
            self.gam[k] = gam;
        }
    }

    /// `exp(M tau)` of the augmented system whose last states generate the monomials of the
    /// step of length `h`; velocities are scaled to balance the matrix.
    fn propagator(&self, h: f64, tau: f64) -> (Vec<f64>, Vec<f64>) {
        let (dim, nm) = (self.dim, self.nm);
        let n = dim / 2;
        let big = dim + QF * nm;
        let s = self.scale;
        // Balanced state: positions, velocities / s.
        let sc = |i: usize| if i < n || i >= dim { 1.0 } else { 1.0 / s };
        let mut m = DMatrix::zeros(big, big);
        for i in 0..dim {
            for j in 0..dim {
                m[(i, j)] = self.a[(i, j)] * sc(i) / sc(j) * tau;
            }
            for j in 0..nm {
                m[(i, dim + j)] = self.b[(i, j)] * sc(i) * tau;
            }
        }
        // v_p' = (p + 1) v_{p+1} / h with v_p(0) = a_p: v_0(s) = sum a_p (s/h)^p.
        for p in 0..QF - 1 {
            for j in 0..nm {
                m[(dim + p * nm + j, dim + (p + 1) * nm + j)] = (p + 1) as f64 * tau / h;
            }
        }
        let e = m.exp();
        let mut phi = vec![0.0; dim * dim];
        let mut gam = vec![0.0; dim * QF * nm];
        for i in 0..dim {
            for j in 0..dim {
                phi[i * dim + j] = e[(i, j)] / sc(i) * sc(j);
            }
            for j in 0..QF * nm {
                gam[i * QF * nm + j] = e[(i, dim + j)] / sc(i);
            }
        }
        (phi, gam)
    }

    /// Monomial coefficients `[a0 (nm), a1 (nm), ...]` from the excitation at the nodes
    /// (`w[node * nm + mesh]`).
    pub fn coefficients(&self, w: &[f64], coef: &mut [f64]) {
        let nm = self.nm;
        for j in 0..nm {
            for (p, row) in self.vinv.iter().enumerate() {
                coef[p * nm + j] = row.iter().enumerate().map(|(i, r)| r * w[i * nm + j]).sum();
            }
        }
    }

    /// State `[q, q']` at node `k` (`0..Q`) or the step end (`k = Q`) from the start `x0`.
    #[inline]
    pub fn apply(&self, k: usize, x0: &[f64], coef: &[f64], out: &mut [f64]) {
        let (dim, nc) = (self.dim, QF * self.nm);
        let (phi, gam) = (&self.phi[k], &self.gam[k]);
        for (i, o) in out[..dim].iter_mut().enumerate() {
            let row = &phi[i * dim..(i + 1) * dim];
            let mut v: f64 = row.iter().zip(x0).map(|(a, b)| a * b).sum();
            let g = &gam[i * nc..(i + 1) * nc];
            v += g.iter().zip(coef).map(|(a, b)| a * b).sum::<f64>();
            *o = v;
        }
    }

    pub fn meshes(&self) -> usize {
        self.nm
    }
}

/// Inverse of the Vandermonde matrix of the excitation nodes: `a = V^-1 [w(c_1), ...]`.
fn vandermonde_inverse() -> [[f64; QF]; QF] {
    let v = nalgebra::SMatrix::<f64, QF, QF>::from_fn(|i, p| FORCING_NODES[i].powi(p as i32));
    let inv = v.try_inverse().unwrap_or_else(nalgebra::SMatrix::zeros);
    std::array::from_fn(|p| std::array::from_fn(|i| inv[(p, i)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Undamped oscillator `q'' = -w^2 q + f cos(W t)`: the exact solution is known.
    #[test]
    fn forced_oscillator_matches_the_closed_form() {
        let (w, ww, f) = (2.0e4_f64, 7.0e3_f64, 3.0);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let mut ex = Exponential::new(a, b);
        let h = 2e-5;
        ex.prepare(h);
        let mut x = [0.0, 0.0];
        let mut next = [0.0; 2];
        let (mut wn, mut coef) = ([0.0; QF], [0.0; QF]);
        let steps = 500;
        for k in 0..steps {
            let t0 = k as f64 * h;
            for i in 0..QF {
                wn[i] = f * (ww * (t0 + FORCING_NODES[i] * h)).cos();
            }
            ex.coefficients(&wn, &mut coef);
            ex.apply(Q, &x, &coef, &mut next);
            x = next;
        }
        let t = steps as f64 * h;
        // q(0) = q'(0) = 0: q = f/(w^2 - W^2) (cos W t - cos w t).
        let q = f / (w * w - ww * ww) * ((ww * t).cos() - (w * t).cos());
        let amp = 2.0 * f / (w * w - ww * ww);
        assert!((x[0] - q).abs() < 1e-9 * amp, "{} vs {q}", x[0]);
    }

    #[test]
    fn rounded_lengths_reuse_the_propagators() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1e8, -10.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let mut ex = Exponential::new(a, b);
        ex.prepare(1e-4);
        let phi = ex.phi.clone();
        ex.prepare(0.3 + 1e-4 - 0.3);
        assert_eq!(ex.step_length(), 1e-4);
        assert_eq!(ex.phi, phi);
        ex.prepare(2e-4);
        assert_eq!(ex.step_length(), 2e-4);
        assert_ne!(ex.phi, phi);
    }
}
