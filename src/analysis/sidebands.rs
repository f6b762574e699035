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
//! The dynamic stiffness uses the mean mesh stiffness (the linear whine model). The force of a
//! TE `e(t)` on the line of action is `k e + c_m e'` with `k` either the model's `k_mean`
//! ([`ForceModel::MeanStiffness`], exact for a transient run with constant stiffness) or the
//! excitation's `k_m(phi)` ([`ForceModel::Parametric`], the first-order effect of stiffness
//! variation: it turns runout into amplitude-modulation sidebands).

use super::harmonic::{direct, CVector};
use crate::excitation::{Excitation, MeshArg};
use crate::model::Structure;
use num_complex::Complex64;
use std::f64::consts::TAU;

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
    /// Force line along the line of action, N.
    pub force: Complex64,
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

/// Settings of [`spectrum`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumOptions {
    /// Pinion speed, rpm.
    pub rpm: f64,
    /// Mesh load passed to load-dependent maps, N.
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
    let mut te = Vec::with_capacity(n);
    let mut force = Vec::with_capacity(n);
    for i in 0..n {
        let t = period * i as f64 / n as f64;
        let m = ex.sample(&MeshArg::kinematic(
            t,
            omega_p * t,
            omega_p,
            zp,
            zg,
            opt.load,
        ));
        let k = match opt.force {
            ForceModel::MeanStiffness => row.k_mean,
            ForceModel::Parametric => m.k,
        };
        te.push(m.e);
        force.push(k * m.e + row.c_mesh * m.e_dot);
    }
    indices
        .iter()
        .map(|&j| {
            let freq_hz = j as f64 / period;
            let f = bin(&force, j);
            let load: CVector = row.g.map(|g| Complex64::new(g, 0.0)) * f;
            Line {
                index: j,
                freq_hz,
                te: bin(&te, j),
                force: f,
                response: direct(s, TAU * freq_hz, &load),
            }
        })
        .collect()
}

/// Single-sided complex amplitude of harmonic `j` of a periodic sampled signal (one DFT bin;
/// a full FFT would compute ~1e5 bins to use a dozen).
fn bin(x: &[f64], j: u64) -> Complex64 {
    let n = x.len() as u64;
    let s: Complex64 = x
        .iter()
        .enumerate()
        .map(|(i, v)| {
            // Reduce j*i modulo n in integers so the phase stays exact over long cycles.
            let k = (j % n) * (i as u64) % n;
            v * Complex64::from_polar(1.0, -TAU * k as f64 / n as f64)
        })
        .sum();
    s * if j == 0 {
        1.0 / n as f64
    } else {
        2.0 / n as f64
    }
}
