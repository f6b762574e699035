//! Exponential integrator for linear time-invariant models (every mesh without backlash and
//! at constant stiffness, linear bearings, speed-driven): `x' = A x + B w(t)`, where
//! `x = [q, q']` and `w_j = F_ext + k_m e + c_m e'` is the excitation of mesh `j`, which depends
//! on time and the mesh phase only.
//!
//! The homogeneous part is exact (`e^{A h}`, so the step is not limited by the highest mode);
//! within each step the excitation is the quintic through its values at the six
//! Gauss-Legendre nodes, and its response is integrated exactly. Because the nodes are Gauss
//! points, the local error is of order `h^13`, not `h^7`. The states at the same nodes give
//! the work integrals (6-point Gauss quadrature of their powers, order 12) and the receiver
//! source, which is interpolated between them.
//!
//! The propagators depend on the step length only. They are cached for one length (kept in the
//! serialized state, so that a restored state continues bit-identically); computing them (a
//! matrix exponential per node) allocates, a step with the cached length does not.

use nalgebra::DMatrix;

/// Gauss-Legendre nodes on [0, 1] and their weights: the excitation is sampled there, and the
/// states there give the work integrals and feed the receiver model.
pub const Q: usize = 6;
pub const NODES: [f64; Q] = [
    0.5 - 0.466_234_757_101_576,
    0.5 - 0.330_604_693_233_132_3,
    0.5 - 0.119_309_593_041_598_5,
    0.5 + 0.119_309_593_041_598_5,
    0.5 + 0.330_604_693_233_132_3,
    0.5 + 0.466_234_757_101_576,
];
pub const WEIGHTS: [f64; Q] = [
    0.085_662_246_189_585_2,
    0.180_380_786_524_069_3,
    0.233_956_967_286_345_5,
    0.233_956_967_286_345_5,
    0.180_380_786_524_069_3,
    0.085_662_246_189_585_2,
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
    /// Nodes `0..Q`, then the step end: `[e^{A tau} | response to the monomials]`, column-major
    /// `dim x (dim + Q nm)`, applied to `[x0, coefficients]`.
    prop: [Vec<f64>; Q + 1],
    /// Monomial coefficients from the excitation node values, Q x Q.
    vinv: [[f64; Q]; Q],
    /// A linear functional of the accelerations (the receiver source) as a row on the state
    /// and on the excitation: `r . x + rw . w`.
    out_row: Vec<f64>,
    out_w: Vec<f64>,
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
            prop: std::array::from_fn(|_| vec![0.0; dim * (dim + Q * nm)]),
            vinv: vandermonde_inverse(),
            out_row: vec![0.0; dim],
            out_w: vec![0.0; nm],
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
            self.prop[k] = self.propagator(h, c * h);
        }
    }

    /// `exp(M tau)` of the augmented system whose last states generate the monomials of the
    /// step of length `h`; velocities are scaled to balance the matrix.
    fn propagator(&self, h: f64, tau: f64) -> Vec<f64> {
        let (dim, nm) = (self.dim, self.nm);
        let n = dim / 2;
        let big = dim + Q * nm;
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
        for p in 0..Q - 1 {
            for j in 0..nm {
                m[(dim + p * nm + j, dim + (p + 1) * nm + j)] = (p + 1) as f64 * tau / h;
            }
        }
        let e = m.exp();
        let mut prop = vec![0.0; dim * big];
        for j in 0..big {
            for i in 0..dim {
                prop[j * dim + i] = e[(i, j)] / sc(i) * sc(j);
            }
        }
        prop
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

    /// State `[q, q']` at node `k` (`0..Q`) or the step end (`k = Q`) from
    /// `z = [x0, coefficients]` (column by column: this vectorizes).
    #[inline]
    pub fn apply(&self, k: usize, z: &[f64], out: &mut [f64]) {
        let p = &self.prop[k];
        // Fixed sizes keep the accumulator in registers.
        match self.dim {
            2 => apply_fixed::<2>(p, z, out),
            4 => apply_fixed::<4>(p, z, out),
            6 => apply_fixed::<6>(p, z, out),
            8 => apply_fixed::<8>(p, z, out),
            10 => apply_fixed::<10>(p, z, out),
            12 => apply_fixed::<12>(p, z, out),
            16 => apply_fixed::<16>(p, z, out),
            dim => {
                let out = &mut out[..dim];
                out.fill(0.0);
                for (col, &zj) in p.chunks_exact(dim).zip(z) {
                    for (o, c) in out.iter_mut().zip(col) {
                        *o += c * zj;
                    }
                }
            }
        }
    }

    /// Take `f`, a linear functional of the acceleration vector, as the output of
    /// [`Self::output`].
    pub fn set_output(&mut self, f: impl Fn(&[f64]) -> f64) {
        let n = self.dim / 2;
        let col =
            |m: &DMatrix<f64>, j: usize| -> Vec<f64> { (n..self.dim).map(|i| m[(i, j)]).collect() };
        let row: Vec<f64> = (0..self.dim).map(|j| f(&col(&self.a, j))).collect();
        let w: Vec<f64> = (0..self.nm).map(|j| f(&col(&self.b, j))).collect();
        self.out_row = row;
        self.out_w = w;
    }

    /// The output functional at state `x` under excitation `w` (one value per mesh).
    #[inline]
    pub fn output(&self, x: &[f64], w: impl Iterator<Item = f64>) -> f64 {
        let a: f64 = self.out_row.iter().zip(x).map(|(r, v)| r * v).sum();
        a + self.out_w.iter().zip(w).map(|(r, v)| r * v).sum::<f64>()
    }

    pub fn meshes(&self) -> usize {
        self.nm
    }
}

#[inline(always)]
fn apply_fixed<const D: usize>(prop: &[f64], z: &[f64], out: &mut [f64]) {
    let mut acc = [0.0; D];
    for (col, &zj) in prop.chunks_exact(D).zip(z) {
        for (a, c) in acc.iter_mut().zip(col) {
            *a += c * zj;
        }
    }
    out[..D].copy_from_slice(&acc);
}

/// Inverse of the Vandermonde matrix of the excitation nodes: `a = V^-1 [w(c_1), ...]`.
fn vandermonde_inverse() -> [[f64; Q]; Q] {
    let v = nalgebra::SMatrix::<f64, Q, Q>::from_fn(|i, p| NODES[i].powi(p as i32));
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
        let (mut wn, mut z) = ([0.0; Q], [0.0; 2 + Q]);
        let steps = 500;
        for k in 0..steps {
            let t0 = k as f64 * h;
            for i in 0..Q {
                wn[i] = f * (ww * (t0 + NODES[i] * h)).cos();
            }
            z[..2].copy_from_slice(&x);
            ex.coefficients(&wn, &mut z[2..]);
            ex.apply(Q, &z, &mut next);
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
        let prop = ex.prop.clone();
        ex.prepare(0.3 + 1e-4 - 0.3);
        assert_eq!(ex.step_length(), 1e-4);
        assert_eq!(ex.prop, prop);
        ex.prepare(2e-4);
        assert_eq!(ex.step_length(), 2e-4);
        assert_ne!(ex.prop, prop);
    }
}
