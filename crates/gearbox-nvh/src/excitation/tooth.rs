//! Tooth-indexed excitation: per-tooth errors of pinion and gear and the runout of each shaft.
//! These are periodic in the shaft rotations, not in the mesh phase, and repeat only over the
//! hunting-tooth cycle (`lcm(z_p, z_g)` mesh cycles); they produce the sidebands at shaft orders.
//!
//! Conventions (all contributions add to the transmission error `e` along the line of action):
//! - per-tooth error `eps_i` of tooth `i = 0..z-1` belongs to the shaft angle `theta = 2*pi*i/z`
//!   (tooth 0 is in mesh at `theta = 0`, where `phi = z_p * theta_p = 0`); between teeth the
//!   sequence is interpolated by a periodic cubic spline in the shaft angle;
//! - each shaft angle is measured in that gear's own sense of rotation, so both advance by one
//!   tooth per mesh cycle (`theta_g = (z_p / z_g) theta_p` for rigid kinematics);
//! - runout of a shaft with line-of-action amplitude `A` (the eccentricity, half the radial
//!   runout TIR) and phase `psi` adds `A cos(theta + psi)`.

use super::spline::PeriodicSpline;
use num_complex::Complex64;
use std::f64::consts::TAU;

#[derive(Debug, Clone, PartialEq, Default)]
pub struct ToothIndexed {
    pinion: Option<PeriodicSpline>,
    gear: Option<PeriodicSpline>,
    /// `A exp(i psi)` of the pinion shaft.
    pub pinion_runout: Complex64,
    pub gear_runout: Complex64,
}

impl ToothIndexed {
    /// Errors in m, one per tooth (empty slice: none); runout amplitude in m, phase in rad.
    pub fn new(
        pinion_errors: &[f64],
        gear_errors: &[f64],
        pinion_runout: (f64, f64),
        gear_runout: (f64, f64),
    ) -> Result<ToothIndexed, String> {
        Ok(ToothIndexed {
            pinion: per_tooth(pinion_errors).map_err(|e| format!("pinion errors: {e}"))?,
            gear: per_tooth(gear_errors).map_err(|e| format!("gear errors: {e}"))?,
            pinion_runout: Complex64::from_polar(pinion_runout.0, pinion_runout.1),
            gear_runout: Complex64::from_polar(gear_runout.0, gear_runout.1),
        })
    }

    /// True when nothing is present (the solver may skip the evaluation).
    pub fn is_empty(&self) -> bool {
        self.pinion.is_none()
            && self.gear.is_none()
            && self.pinion_runout == Complex64::default()
            && self.gear_runout == Complex64::default()
    }

    /// `(e, de/dtheta_p, de/dtheta_g)` at the shaft angles (rad).
    #[inline]
    pub fn eval(&self, theta_p: f64, theta_g: f64) -> (f64, f64, f64) {
        let (ep, dp) = side(&self.pinion, self.pinion_runout, theta_p);
        let (eg, dg) = side(&self.gear, self.gear_runout, theta_g);
        (ep + eg, dp, dg)
    }
}

fn per_tooth(errors: &[f64]) -> Result<Option<PeriodicSpline>, String> {
    if errors.is_empty() {
        return Ok(None);
    }
    let z = errors.len();
    let theta: Vec<f64> = (0..z).map(|i| TAU * i as f64 / z as f64).collect();
    PeriodicSpline::new(&theta, errors, TAU).map(Some)
}

#[inline]
fn side(errors: &Option<PeriodicSpline>, runout: Complex64, theta: f64) -> (f64, f64) {
    let (s, c) = theta.sin_cos();
    let r = runout * Complex64::new(c, s);
    let (mut e, mut de) = (r.re, -r.im);
    if let Some(sp) = errors {
        let (v, dv) = sp.eval(theta);
        e += v;
        de += dv;
    }
    (e, de)
}
