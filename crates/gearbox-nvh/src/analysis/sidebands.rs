//! Line spectrum of the mesh excitation over the hunting-tooth cycle and its frequency-domain
//! response: the superposition that the transient model's sidebands at `f_m +- k f_shaft` are
//! compared with.
//!
//! The excitation (mesh-periodic TE, per-tooth errors, runout) repeats exactly after
//! `L = lcm(z_p, z_g)` mesh cycles at constant speed, so it is a sum of lines at multiples of
//! `f_h = f_m / L`; the shaft orders are `f_p = (L/z_p) f_h` and `f_g = (L/z_g) f_h`. Each line
//! is one DFT bin of the force signal sampled over that cycle, and the response to it is the
//! direct complex solve `analysis::harmonic::direct` at its frequency.
//!
//! Two models of the mesh stiffness:
//! - [`ForceModel::MeanStiffness`]: the linear whine model, constant `k_mean`; the TE acts as
//!   the force `k_mean e + c_m e'` and each line is one direct solve. Exact for a transient run
//!   with constant stiffness.
//! - [`ForceModel::Parametric`]: the periodic stiffness `k_m(phi)` in full, i.e. the exact
//!   periodic steady state of the linear time-periodic model (backlash closed) by harmonic
//!   balance (Hill's method): lines `r + h L` of one residue class `r` couple through the mesh
//!   harmonics of `k_m`, and are solved together, truncated at `samples_per_mesh / 2 - 1` mesh
//!   harmonics on each side. Runout is then amplitude-modulated into sidebands, and the static
//!   load `F0` excites the mesh harmonics through the stiffness variation.
//!
//! Every line reports the TE line, the mesh-force line `F_m = k_m (delta - e) + c_m (delta - e)'`
//! and the response of every coordinate: what a transient run's steady state must show.

use super::harmonic::{direct, CVector};
use crate::excitation::{Excitation, MeshArg, MeshSample};
use crate::model::Structure;
use nalgebra::DMatrix;
use num_complex::Complex64;
use std::f64::consts::TAU;
use std::ops::AddAssign;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceModel {
    MeanStiffness,
    Parametric,
}

/// One spectral line of the excitation and the response to it. Complex amplitudes `X` mean
/// `x(t) = Re(X exp(i w t))` (t = 0 where `theta_p = 0`).
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Harmonic number of the hunting-tooth fundamental `f_h`.
    pub index: u64,
    pub freq_hz: f64,
    /// Transmission error line, m.
    pub te: Complex64,
    /// Mesh force line, N.
    pub mesh_force: Complex64,
    /// Response of every coordinate, m.
    pub response: CVector,
}
/// Mesh cycles in one hunting-tooth cycle, `lcm(z_p, z_g)`.
pub fn hunting_cycle(z_p: u32, z_g: u32) -> u64 {
    let (mut a, mut b) = (u64::from(z_p), u64::from(z_g));
    while b != 0 {
        (a, b) = (b, a % b);
    }
    u64::from(z_p) * u64::from(z_g) / a
}

/// Line index of `h f_m + kp f_p + kg f_g` (must be non-negative).
pub fn line_index(z_p: u32, z_g: u32, h: i64, kp: i64, kg: i64) -> u64 {
    let l = hunting_cycle(z_p, z_g) as i64;
    let j = h * l + kp * (l / i64::from(z_p)) + kg * (l / i64::from(z_g));
    u64::try_from(j).expect("a line at a non-negative frequency")
}

/// Sorted, distinct line indices of `h f_m + kp f_p + kg f_g` for `h` in `0..=harmonics` and
/// `kp`, `kg` in `-shaft_orders..=shaft_orders`, positive frequencies only: the mesh harmonics
/// with their sidebands and the low shaft orders.
pub fn lines_around(z_p: u32, z_g: u32, harmonics: i64, shaft_orders: i64) -> Vec<u64> {
    let l = hunting_cycle(z_p, z_g) as i64;
    let (sp, sg) = (l / i64::from(z_p), l / i64::from(z_g));
    let mut v: Vec<u64> = (0..=harmonics)
        .flat_map(|h| (-shaft_orders..=shaft_orders).map(move |kp| (h, kp)))
        .flat_map(|(h, kp)| (-shaft_orders..=shaft_orders).map(move |kg| h * l + kp * sp + kg * sg))
        .filter_map(|j| u64::try_from(j).ok().filter(|j| *j > 0))
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Settings of [`spectrum`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumOptions {
    /// Pinion speed, rpm.
    pub rpm: f64,
    /// Static mesh load F0 along the line of action, N: the load of load-dependent maps and,
    /// for the parametric force, the static deflection.
    pub load: f64,
    /// Samples per mesh cycle; must exceed twice the highest mesh harmonic present.
    pub samples_per_mesh: usize,
    pub force: ForceModel,
}

/// Lines `indices` of the excitation of mesh `mesh` and the structure's response to each.
pub fn spectrum(
    s: &Structure,
    mesh: usize,
    ex: &Excitation,
    opt: &SpectrumOptions,
    indices: &[u64],
) -> Vec<Line> {
    let row = &s.meshes[mesh];
    let (zp, zg) = (row.pinion_teeth, row.gear_teeth);
    let l = hunting_cycle(zp, zg);
    let n = l as usize * opt.samples_per_mesh;
    let omega_p = opt.rpm / 60.0 * TAU;
    let period = l as f64 / (f64::from(zp) * opt.rpm / 60.0);
    let samples: Vec<MeshSample> = (0..n)
        .map(|i| {
            let t = period * i as f64 / n as f64;
            ex.sample(&MeshArg::kinematic(
                t,
                omega_p * t,
                omega_p,
                zp,
                zg,
                opt.load,
            ))
        })
        .collect();
    let sig = Signals {
        dft: Dft::new(n),
        e: samples.iter().map(|m| m.e).collect(),
        k: samples.iter().map(|m| m.k).collect(),
        linear: samples
            .iter()
            .map(|m| row.k_mean * m.e + row.c_mesh * m.e_dot)
            .collect(),
        parametric: samples
            .iter()
            .map(|m| m.k * m.e + row.c_mesh * m.e_dot)
            .collect(),
        omega_h: TAU / period,
    };
    match opt.force {
        ForceModel::MeanStiffness => indices
            .iter()
            .map(|&j| mean_line(s, mesh, &sig, j))
            .collect(),
        ForceModel::Parametric => {
            let h_max = (opt.samples_per_mesh as i64 - 1) / 2;
            let hb = Hill::new(s, mesh, &sig, l as i64, h_max, opt.load);
            indices.iter().map(|&j| hb.line(j)).collect()
        }
    }
}

/// The sampled signals over one hunting-tooth cycle.
struct Signals {
    dft: Dft,
    e: Vec<f64>,
    k: Vec<f64>,
    /// `k_mean e + c_m e'`
    linear: Vec<f64>,
    /// `k_m e + c_m e'`
    parametric: Vec<f64>,
    /// Fundamental of the hunting-tooth cycle, rad/s.
    omega_h: f64,
}

fn single_sided(c: Complex64, j: u64) -> Complex64 {
    if j == 0 {
        c
    } else {
        2.0 * c
    }
}

fn complex_row(s: &Structure, mesh: usize) -> CVector {
    s.meshes[mesh].g.map(|g| Complex64::new(g, 0.0))
}

fn mean_line(s: &Structure, mesh: usize, sig: &Signals, j: u64) -> Line {
    let row = &s.meshes[mesh];
    let w = sig.omega_h * j as f64;
    let f = single_sided(sig.dft.coef(&sig.linear, j as i64), j);
    let g = complex_row(s, mesh);
    let q = direct(s, w, &(&g * f));
    let delta = g.dot(&q);
    Line {
        index: j,
        freq_hz: w / TAU,
        te: single_sided(sig.dft.coef(&sig.e, j as i64), j),
        mesh_force: Complex64::new(row.k_mean, w * row.c_mesh) * delta - f,
        response: q,
    }
}

/// Harmonic balance of one residue class of lines `r + h L`.
struct Hill<'a> {
    s: &'a Structure,
    mesh: usize,
    sig: &'a Signals,
    l: i64,
    /// Mesh harmonics of `k_m` kept, and the window half-width around the requested line.
    h_max: i64,
    f0: f64,
    /// Two-sided lines of `k_m` at `h L`, h = -h_max..=h_max.
    k_lines: Vec<Complex64>,
}

impl<'a> Hill<'a> {
    fn new(s: &'a Structure, mesh: usize, sig: &'a Signals, l: i64, h_max: i64, f0: f64) -> Self {
        let k_lines = (-h_max..=h_max)
            .map(|h| sig.dft.coef(&sig.k, h * l))
            .collect();
        Hill {
            s,
            mesh,
            sig,
            l,
            h_max,
            f0,
            k_lines,
        }
    }

    fn line(&self, j: u64) -> Line {
        let j = j as i64;
        let h0 = j.div_euclid(self.l);
        let hs: Vec<i64> = (h0 - self.h_max..=h0 + self.h_max).collect();
        let q = self.solve_class(j.rem_euclid(self.l), &hs);
        let n = self.s.dof();
        let row = &self.s.meshes[self.mesh];
        let g = complex_row(self.s, self.mesh);
        let delta: Vec<Complex64> = (0..hs.len()).map(|i| g.dot(&q.rows(i * n, n))).collect();
        let ic = self.h_max as usize;
        let w = self.sig.omega_h * j as f64;
        // F_m = (k_m * delta) + i w c_m delta - (k_m e + c_m e'), two-sided lines.
        let conv: Complex64 = hs
            .iter()
            .zip(&delta)
            .map(|(hb, d)| self.k_line(h0 - hb) * d)
            .sum();
        let fm = conv + Complex64::new(0.0, w * row.c_mesh) * delta[ic]
            - self.sig.dft.coef(&self.sig.parametric, j);
        let ju = j as u64;
        Line {
            index: ju,
            freq_hz: w / TAU,
            te: single_sided(self.sig.dft.coef(&self.sig.e, j), ju),
            mesh_force: single_sided(fm, ju),
            response: q.rows(ic * n, n).map(|v| single_sided(v, ju)),
        }
    }

    /// Two-sided line `h L` of `k_m` (zero beyond the harmonics kept).
    fn k_line(&self, h: i64) -> Complex64 {
        if h.abs() > self.h_max {
            Complex64::default()
        } else {
            self.k_lines[(h + self.h_max) as usize]
        }
    }

    /// Two-sided response lines `r + h L`, h in `hs`, stacked: block row `a` is
    /// `Z_a q_a + G G^T sum_b k_(a-b) q_b = G ((k_m e + c_m e')_a + F0 [j_a = 0])`.
    fn solve_class(&self, r: i64, hs: &[i64]) -> CVector {
        let n = self.s.dof();
        let row = &self.s.meshes[self.mesh];
        let g = complex_row(self.s, self.mesh);
        let ggt = &g * g.transpose();
        let size = hs.len() * n;
        let mut a = DMatrix::<Complex64>::zeros(size, size);
        let mut b = CVector::zeros(size);
        for (ia, &ha) in hs.iter().enumerate() {
            let ja = r + ha * self.l;
            let w = self.sig.omega_h * ja as f64;
            let z = self.structure_without_mesh(w) + &ggt * Complex64::new(0.0, w * row.c_mesh);
            a.view_mut((ia * n, ia * n), (n, n)).add_assign(&z);
            for (ib, &hb) in hs.iter().enumerate() {
                let c = self.k_line(ha - hb);
                if c != Complex64::default() {
                    a.view_mut((ia * n, ib * n), (n, n)).add_assign(&(&ggt * c));
                }
            }
            let mut f = self.sig.dft.coef(&self.sig.parametric, ja);
            if ja == 0 {
                f += self.f0;
            }
            b.rows_mut(ia * n, n).add_assign(&(&g * f));
        }
        a.lu()
            .solve(&b)
            .expect("the harmonic-balance matrix is regular for a damped model")
    }

    /// `K_s - w^2 M + i w C_s` plus the other meshes at their mean stiffness and damping.
    fn structure_without_mesh(&self, w: f64) -> DMatrix<Complex64> {
        let s = self.s;
        let mut z = DMatrix::from_fn(s.dof(), s.dof(), |i, j| {
            Complex64::new(s.k_s[(i, j)] - w * w * s.m[(i, j)], w * s.c_s[(i, j)])
        });
        for (i, other) in s.meshes.iter().enumerate() {
            if i != self.mesh {
                let g = complex_row(s, i);
                z += &g * g.transpose() * Complex64::new(other.k_mean, w * other.c_mesh);
            }
        }
        z
    }
}

/// Two-sided DFT coefficients `c_j = (1/N) sum x_n exp(-2 pi i j n / N)` of single bins (a full
/// FFT would compute ~1e5 bins to use a few hundred), with a precomputed twiddle table and the
/// index reduced modulo N in integers so the phase stays exact over long cycles.
struct Dft {
    twiddle: Vec<Complex64>,
}

impl Dft {
    fn new(n: usize) -> Dft {
        Dft {
            twiddle: (0..n)
                .map(|k| Complex64::from_polar(1.0, -TAU * k as f64 / n as f64))
                .collect(),
        }
    }

    fn coef(&self, x: &[f64], j: i64) -> Complex64 {
        let n = self.twiddle.len() as u64;
        let j = j.rem_euclid(n as i64) as u64;
        let s: Complex64 = x
            .iter()
            .enumerate()
            .map(|(i, v)| v * self.twiddle[(j * i as u64 % n) as usize])
            .sum();
        s / n as f64
    }
}
