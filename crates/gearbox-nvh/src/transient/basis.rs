//! A reduced basis for the transient (modal coordinates): `q = Psi eta`, with `Psi` the modes of
//! the linearized model below a cut-off and the static corrections of every direction a
//! nonlinear element or an input loads (mesh lines of action, nonlinear bearings, drive and
//! load torques, the run-up inertia), made mass-orthonormal by a Rayleigh-Ritz step. The meshes
//! and nonlinear bearings stay nonlinear in these coordinates: they are the only coupling
//! between otherwise nearly independent oscillators, so a superelement of thousands of DOFs
//! integrates with a few tens of coordinates.
//!
//! The static corrections make the basis exact for the quasi-static part of every load it can
//! receive (mode acceleration as Ritz vectors); what is lost is the dynamics of the modes above
//! the cut-off. [`Basis::truncation`] measures it: the largest change of each loaded
//! direction's drive-point receptance below half the cut-off when the basis is enriched (the
//! modes up to twice the cut-off), relative to that receptance's largest value there.

use crate::analysis::modes::Modes;
use crate::linalg::generalized_symmetric_eigen;
use crate::model::format::{CoordinateKind, Drive};
use crate::model::{Model, Structure};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

/// The basis of a model's transient in modal coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Basis {
    /// Physical coordinates.
    n: usize,
    /// Basis vectors.
    r: usize,
    /// Row-major `n x r`: physical coordinate `i` is `psi[i r..(i + 1) r] . eta`.
    psi: Vec<f64>,
    /// Row-major `r x n`: `Psi^T M`, the projection of a physical state (exact in the span).
    proj: Vec<f64>,
    /// Frequencies of the basis vectors (of the linearized model), Hz, ascending.
    pub frequencies_hz: Vec<f64>,
    /// Modes below the cut-off, and static corrections kept (independent of them).
    pub modes: usize,
    pub corrections: usize,
    pub cutoff_hz: f64,
    /// See the module documentation; 0 when the basis is complete.
    pub truncation: f64,
    /// Per physical coordinate: a displacement or angle (not a superelement's modal
    /// amplitude), for the error weights.
    pub measured: Vec<bool>,
}

/// Check frequencies of the truncation measure over (0, cut-off / 2].
const CHECK_POINTS: usize = 64;

impl Basis {
    /// The basis of `model` for a cut-off of `cutoff_hz` (> 0).
    pub fn build(model: &Model, cutoff_hz: f64) -> Result<Basis, String> {
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
            return Err(format!(
                "the modal cut-off must be a positive frequency, got {cutoff_hz} Hz"
            ));
        }
        let spec = model.spec();
        let s = Structure::linearized(spec);
        let k = s.k_total();
        let dirs = load_directions(model, &s);
        let (lambda, psi, modes, corrections) = ritz(&s, &k, cutoff_hz, &dirs)?;
        let truncation = if modes == s.dof() {
            0.0
        } else {
            let (l2, psi2, _, _) = ritz(&s, &k, 2.0 * cutoff_hz, &dirs)?;
            let c = s.c_total();
            let w = check_frequencies(&l2, cutoff_hz);
            let check = |l: &[f64], p: &DMatrix<f64>| receptances(&c, l, p, &dirs, &w);
            change(&check(&lambda, &psi), &check(&l2, &psi2))
        };
        let (n, r) = (s.dof(), psi.ncols());
        let proj = psi.transpose() * &s.m;
        Ok(Basis {
            n,
            r,
            psi: (0..n)
                .flat_map(|i| (0..r).map(move |j| (i, j)))
                .map(|(i, j)| psi[(i, j)])
                .collect(),
            proj: (0..r)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .map(|(i, j)| proj[(i, j)])
                .collect(),
            frequencies_hz: lambda
                .iter()
                .map(|l| l.max(0.0).sqrt() / (2.0 * PI))
                .collect(),
            modes,
            corrections,
            cutoff_hz,
            truncation,
            measured: s
                .kinds
                .iter()
                .map(|k| *k != CoordinateKind::Modal)
                .collect(),
        })
    }

    /// Physical coordinates.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Basis vectors (coordinates of the reduced equations).
    pub fn len(&self) -> usize {
        self.r
    }

    pub fn is_empty(&self) -> bool {
        self.r == 0
    }

    /// Physical coordinate `i` of the generalized coordinates `x` (`r` values).
    #[inline]
    pub fn physical(&self, i: usize, x: &[f64]) -> f64 {
        let row = &self.psi[i * self.r..(i + 1) * self.r];
        row.iter().zip(x).map(|(p, x)| p * x).sum()
    }

    /// Every physical coordinate's position, velocity and acceleration from the generalized
    /// ones, interleaved into `out` (`3 n` values: `q_i, v_i, a_i`): one pass over `Psi`.
    pub fn recover(&self, q: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
        let r = self.r;
        for (row, o) in self.psi.chunks_exact(r).zip(out.chunks_exact_mut(3)) {
            let (mut x, mut y, mut z) = (0.0, 0.0, 0.0);
            for k in 0..r {
                x += row[k] * q[k];
                y += row[k] * v[k];
                z += row[k] * a[k];
            }
            o[0] = x;
            o[1] = y;
            o[2] = z;
        }
    }

    /// Row `i` of `Psi`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.psi[i * self.r..(i + 1) * self.r]
    }

    /// Generalized coordinates of the physical vector `q` (`n` values): `Psi^T M q`, exact
    /// when `q` lies in the basis.
    pub fn project_state(&self, q: &[f64]) -> Vec<f64> {
        (0..self.r)
            .map(|i| {
                let row = &self.proj[i * self.n..(i + 1) * self.n];
                row.iter().zip(q).map(|(p, q)| p * q).sum()
            })
            .collect()
    }

    /// A physical quantity `sum c_i q_i` as terms over the basis: `sum c_i Psi[i, :]` (its
    /// non-zero entries).
    pub fn project_terms(&self, terms: &[(usize, f64)]) -> Vec<(usize, f64)> {
        let mut v = vec![0.0; self.r];
        for &(i, c) in terms {
            for (vj, p) in v.iter_mut().zip(self.row(i)) {
                *vj += c * p;
            }
        }
        v.into_iter()
            .enumerate()
            .filter(|(_, x)| *x != 0.0)
            .collect()
    }

    /// `Psi^T a` for a physical vector `a`.
    pub fn project_force(&self, a: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.r];
        for (row, &ai) in self.psi.chunks_exact(self.r).zip(a) {
            for (vj, p) in v.iter_mut().zip(row) {
                *vj += ai * p;
            }
        }
        v
    }

    /// `Psi^T A Psi` for a row-major physical `n x n` matrix.
    pub fn reduce(&self, a: &[f64]) -> Vec<f64> {
        let (n, r) = (self.n, self.r);
        let p = DMatrix::from_row_slice(n, r, &self.psi);
        let a = DMatrix::from_row_slice(n, n, a);
        let red = p.transpose() * a * &p;
        (0..r)
            .flat_map(|i| (0..r).map(move |j| (i, j)))
            .map(|(i, j)| red[(i, j)])
            .collect()
    }
}

/// Every physical direction the transient loads besides the linear structure: each mesh's line
/// of action, each nonlinear bearing, the drive and load torques, the inertia of a run-up.
fn load_directions(model: &Model, s: &Structure) -> Vec<DVector<f64>> {
    let spec = model.spec();
    let n = s.dof();
    let unit = |i: usize| DVector::from_fn(n, |j, _| if i == j { 1.0 } else { 0.0 });
    let mut out: Vec<DVector<f64>> = s.meshes.iter().map(|m| m.g.clone()).collect();
    for c in s.contacts(spec) {
        let mut w = DVector::zeros(n);
        for (i, f) in c.w {
            w[i] += f;
        }
        out.push(w);
    }
    if spec.operating.drive == Drive::Torque {
        out.extend(s.input.map(unit));
    } else {
        out.push(&s.m * DVector::from_vec(s.ratio.clone()));
    }
    out.extend(s.output.map(unit));
    out.retain(|v| v.amax() > 0.0);
    out
}

/// The Rayleigh-Ritz basis of the modes up to `cutoff_hz` and the static corrections of `dirs`:
/// eigenvalues, mass-orthonormal vectors (columns), modes and corrections kept.
fn ritz(
    s: &Structure,
    k: &DMatrix<f64>,
    cutoff_hz: f64,
    dirs: &[DVector<f64>],
) -> Result<(Vec<f64>, DMatrix<f64>, usize, usize), String> {
    let modes = Modes::lowest(s, cutoff_hz);
    let kept = modes.len();
    let n = s.dof();
    let m = &s.m;
    if kept == n {
        let lambda = modes.omega.iter().map(|w| w * w).collect();
        return Ok((lambda, modes.shapes, kept, 0));
    }
    // Static corrections (shifted when the train turns freely): (K + sM)^-1 F less the kept
    // modes' share, M-orthogonal to them by construction.
    let w_cut = 2.0 * PI * cutoff_hz;
    let shift = if modes.omega.first().is_some_and(|&w| w > 0.0) {
        0.0
    } else {
        (0.01 * w_cut).powi(2)
    };
    let chol = (k + m * shift)
        .cholesky()
        .ok_or("the linearized stiffness cannot be factorised for the static corrections")?;
    let mut columns: Vec<DVector<f64>> = (0..kept)
        .map(|j| modes.shapes.column(j).into_owned())
        .collect();
    let mut corrections = 0;
    for f in dirs {
        let mut v = chol.solve(f);
        for j in 0..kept {
            let phi = modes.shapes.column(j);
            v -= phi * (phi.dot(f) / (modes.omega[j].powi(2) + shift));
        }
        let before = (v.transpose() * m * &v)[(0, 0)].sqrt();
        // Against the kept modes (exact already, up to rounding) and the corrections before.
        for c in columns.iter() {
            let a = (c.transpose() * m * &v)[(0, 0)];
            v -= c * a;
        }
        let norm = (v.transpose() * m * &v)[(0, 0)].sqrt();
        if before > 0.0 && norm > 1e-8 * before {
            columns.push(v / norm);
            corrections += 1;
        }
    }
    let b = DMatrix::from_columns(&columns);
    let kr = b.transpose() * k * &b;
    let mr = b.transpose() * m * &b;
    let (lambda, y) = generalized_symmetric_eigen(&((&kr + kr.transpose()) * 0.5), &mr)
        .ok_or("the reduced mass matrix is not positive definite")?;
    Ok((lambda, b * y, kept, corrections))
}

/// Circular frequencies evenly over (0, cut-off / 2], less those within 0.5 % of a natural
/// frequency (`lambda`: an undamped peak is no measure of truncation).
fn check_frequencies(lambda: &[f64], cutoff_hz: f64) -> Vec<f64> {
    let w_max = PI * cutoff_hz;
    (1..=CHECK_POINTS)
        .map(|i| w_max * i as f64 / CHECK_POINTS as f64)
        .filter(|w| {
            lambda
                .iter()
                .all(|l| (l.max(0.0).sqrt() - w).abs() > 5e-3 * w)
        })
        .collect()
}

/// Drive-point receptances `f^T H f` of each direction at the circular frequencies `w`, with
/// each basis vector's modal damping (`psi^T C psi`).
fn receptances(
    c: &DMatrix<f64>,
    lambda: &[f64],
    psi: &DMatrix<f64>,
    dirs: &[DVector<f64>],
    w: &[f64],
) -> Vec<Vec<Complex64>> {
    let damping: Vec<f64> = (0..psi.ncols())
        .map(|j| {
            let p = psi.column(j);
            (p.transpose() * c * p)[(0, 0)]
        })
        .collect();
    let participation: Vec<Vec<f64>> = dirs
        .iter()
        .map(|f| (0..psi.ncols()).map(|j| psi.column(j).dot(f)).collect())
        .collect();
    participation
        .iter()
        .map(|p| {
            w.iter()
                .map(|&w| {
                    p.iter()
                        .zip(lambda.iter().zip(&damping))
                        .map(|(a, (l, cd))| a * a / Complex64::new(l - w * w, w * cd))
                        .sum()
                })
                .collect()
        })
        .collect()
}

/// Largest `|a - b|` relative to `max |b|`, per direction, over all directions.
fn change(a: &[Vec<Complex64>], b: &[Vec<Complex64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| {
            let scale = b.iter().map(|z| z.norm()).fold(0.0, f64::max);
            let diff = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).norm())
                .fold(0.0, f64::max);
            if scale > 0.0 {
                diff / scale
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}
