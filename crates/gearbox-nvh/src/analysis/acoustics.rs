//! The compact baffled-radiator surrogate of docs/model.md section 1:
//! `p = rho*S*a(t - r/c) / (2*pi*r)` per radiator, summed at the receiver.

use super::harmonic::CVector;
use crate::model::{ModelFile, Structure};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Reference pressure for sound pressure levels, Pa.
pub const P_REF: f64 = 20e-6;

/// Complex peak pressure at receiver `receiver` for a harmonic response `q` at `omega`
/// (without the propagation delay, which does not change the level). `None` without acoustics.
pub fn receiver_pressure(
    spec: &ModelFile,
    s: &Structure,
    q: &CVector,
    omega: f64,
    receiver: usize,
) -> Option<Complex64> {
    let a = spec.acoustics.as_ref()?;
    let r = a.receivers.get(receiver)?.distance;
    let mut p = Complex64::new(0.0, 0.0);
    for rad in &a.radiators {
        // A coordinate, or an output point's combination of them.
        let terms = s.link_terms(spec, &rad.coordinate, crate::model::format::GROUND);
        if terms.is_empty() {
            return None;
        }
        let u: Complex64 = terms.iter().map(|&(i, f)| q[i] * f).sum();
        p += -omega * omega * u * (a.density * rad.area / (2.0 * PI * r));
    }
    Some(p)
}

/// Sound pressure level in dB re 20 uPa of a harmonic with peak amplitude `peak` (Pa).
pub fn spl_of_peak(peak: f64) -> f64 {
    20.0 * (peak / (2f64.sqrt() * P_REF)).log10()
}

/// Reference sound power for power levels, W.
pub const W_REF: f64 = 1e-12;

/// Complex normal velocity amplitude of each ERP patch for a harmonic response `q` at
/// `omega` (`v = i omega q`); empty without patches.
pub fn patch_velocities(
    spec: &ModelFile,
    s: &Structure,
    q: &CVector,
    omega: f64,
) -> Vec<Complex64> {
    let Some(a) = spec.acoustics.as_ref() else {
        return Vec::new();
    };
    a.patches
        .iter()
        .map(|patch| {
            let u: Complex64 = spec
                .expand_terms(&patch.normal)
                .iter()
                .filter_map(|(c, f)| s.index_of(c).map(|i| q[i] * *f))
                .sum();
            Complex64::new(0.0, omega) * u
        })
        .collect()
}

/// Equivalent radiated power of a harmonic response, W (time average):
/// `1/2 rho c sum A_p |v_p|^2` over the patches, `v_p` the peak normal velocity. `None` without
/// patches.
pub fn equivalent_radiated_power(
    spec: &ModelFile,
    s: &Structure,
    q: &CVector,
    omega: f64,
) -> Option<f64> {
    let a = spec.acoustics.as_ref().filter(|a| !a.patches.is_empty())?;
    let v = patch_velocities(spec, s, q, omega);
    let sum: f64 = a
        .patches
        .iter()
        .zip(&v)
        .map(|(p, v)| p.area * v.norm_sqr())
        .sum();
    Some(0.5 * a.density * a.sound_speed * sum)
}

/// Sound power level in dB re 1 pW.
pub fn power_level(w: f64) -> f64 {
    10.0 * (w / W_REF).log10()
}
