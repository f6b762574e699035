//! The quasi-static mesh force implied by an excitation (seed section 5.3: verify the phase
//! convention by comparing the static mesh-force waveform with the external solver's). At very
//! low speed the transient model's mesh force must follow it.
//!
//! With the structure at rest, `K_s q = G^T (F0 - F_m)` for the mesh under study and
//! `F_m = k_m(phi) (G q - e(phi))` (drive flank in contact), so
//! `(K_s + k_m G G^T) q = G^T (F0 + k_m e)`. Other meshes of the model keep their mean
//! stiffness and no TE.

use super::{Excitation, MeshArg};
use crate::model::Structure;
use nalgebra::{DMatrix, DVector};

/// Quasi-static state of one mesh at one position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStatic {
    /// Mesh force `F_m = k_m (delta - e)`, N.
    pub force: f64,
    /// Mesh compression `delta = G q`, m.
    pub delta: f64,
    pub e: f64,
    pub k: f64,
}

/// Quasi-static mesh force of mesh `mesh` under static mesh load `f0` (N), at the excitation
/// position `a` (only the angles and the load of `a` matter). A negative force means the
/// drive flank would separate: the linear assumption does not hold there.
pub fn mesh_force(
    s: &Structure,
    mesh: usize,
    ex: &Excitation,
    f0: f64,
    a: &MeshArg,
) -> QuasiStatic {
    let row = &s.meshes[mesh];
    let sample = ex.sample(&MeshArg {
        phi_dot: 0.0,
        theta_p_dot: 0.0,
        theta_g_dot: 0.0,
        ..*a
    });
    let mut k: DMatrix<f64> = s.k_s.clone();
    for (i, other) in s.meshes.iter().enumerate() {
        let km = if i == mesh { sample.k } else { other.k_mean };
        k += &other.g * other.g.transpose() * km;
    }
    let rhs: DVector<f64> = &row.g * (f0 + sample.k * sample.e);
    let q = k
        .lu()
        .solve(&rhs)
        .expect("a valid model has a regular stiffness with positive mesh stiffness");
    let delta = row.g.dot(&q);
    QuasiStatic {
        force: sample.k * (delta - sample.e),
        delta,
        e: sample.e,
        k: sample.k,
    }
}

/// Closed form of [`mesh_force`] for one mesh on a structure of line-of-action compliance
/// `a = G K_s^-1 G^T`: `F_m = k_m (a F0 - e) / (1 + k_m a)`. As `a` grows (gears free to
/// rotate, torque-driven) `F_m -> F0` and `delta -> e + F0/k_m`, the loaded TE of an LTCA.
pub fn mesh_force_closed_form(compliance: f64, k: f64, e: f64, f0: f64) -> f64 {
    k * (compliance * f0 - e) / (1.0 + k * compliance)
}

/// The quasi-static waveform over one mesh cycle at `samples` equally spaced phases, with the
/// shaft angles following rigidly from `phi` (tooth 0 of each gear in mesh, so tooth-indexed
/// data enter at their values for that tooth pair).
pub fn waveform(
    s: &Structure,
    mesh: usize,
    ex: &Excitation,
    f0: f64,
    samples: usize,
) -> Vec<(f64, QuasiStatic)> {
    let row = &s.meshes[mesh];
    (0..samples)
        .map(|i| {
            let phi = std::f64::consts::TAU * i as f64 / samples as f64;
            let a = MeshArg {
                phi,
                theta_p: phi / f64::from(row.pinion_teeth),
                theta_g: phi / f64::from(row.gear_teeth),
                load: f0,
                ..Default::default()
            };
            (phi, mesh_force(s, mesh, ex, f0, &a))
        })
        .collect()
}

/// Phase (rad, in `(-pi, pi]`) by which the first mesh harmonic of `measured` lags that of
/// `reference`, both sampled at the same equally spaced phases of one mesh cycle. A correct
/// phase convention gives about 0; a table read with the wrong `zero_at` or direction shows up
/// as a lag (or a sign flip as about +-pi).
pub fn first_harmonic_lag(reference: &[f64], measured: &[f64]) -> f64 {
    let first = |x: &[f64]| -> num_complex::Complex64 {
        let n = x.len() as f64;
        x.iter()
            .enumerate()
            .map(|(i, v)| {
                v * num_complex::Complex64::from_polar(1.0, -std::f64::consts::TAU * i as f64 / n)
            })
            .sum()
    };
    (first(reference) * first(measured).conj()).arg()
}
