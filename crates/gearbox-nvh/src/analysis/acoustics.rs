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
        let i = s.index_of(&rad.coordinate)?;
        let accel = -omega * omega * q[i];
        p += accel * (a.density * rad.area / (2.0 * PI * r));
    }
    Some(p)
}

/// Sound pressure level in dB re 20 uPa of a harmonic with peak amplitude `peak` (Pa).
pub fn spl_of_peak(peak: f64) -> f64 {
    20.0 * (peak / (2f64.sqrt() * P_REF)).log10()
}
