//! Timoshenko beam element of a hollow circular shaft along z, and its lumped masses.
//!
//! Node coordinates in the order [`DOF`]: translations x, y, z and rotations rx, ry, rz about
//! the global axes. In the x-z plane the slope is `du_x/dz = ry`, in the y-z plane
//! `du_y/dz = -rx` (right-handed rotations), so both planes use the same textbook element
//! with the sign of rx flipped.

use std::f64::consts::PI;

/// Suffixes of a node's six coordinates.
pub const DOF: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// Section and material of one element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    pub outer: f64,
    pub inner: f64,
    pub e: f64,
    pub g: f64,
    pub density: f64,
    pub kappa: f64,
}

impl Section {
    pub fn area(&self) -> f64 {
        PI / 4.0 * (self.outer.powi(2) - self.inner.powi(2))
    }

    /// Second moment of area about a diameter, m^4 (the polar one is twice it).
    pub fn second_moment(&self) -> f64 {
        PI / 64.0 * (self.outer.powi(4) - self.inner.powi(4))
    }
}

/// Cowper's shear coefficient of a hollow circle (inner/outer diameter ratio `m`), the usual
/// default for Timoshenko shafts.
pub fn cowper_kappa(nu: f64, inner: f64, outer: f64) -> f64 {
    let m = inner / outer;
    let q = (1.0 + m * m).powi(2);
    6.0 * (1.0 + nu) * q / ((7.0 + 6.0 * nu) * q + (20.0 + 12.0 * nu) * m * m)
}

/// 12 x 12 stiffness over (node a DOF, node b DOF) for an element of length `l`.
pub fn stiffness(s: &Section, l: f64) -> Vec<Vec<f64>> {
    let mut k = vec![vec![0.0; 12]; 12];
    let ei = s.e * s.second_moment();
    let phi = 12.0 * ei / (s.kappa * s.g * s.area() * l * l);
    let c = ei / ((1.0 + phi) * l.powi(3));
    let bend = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, (4.0 + phi) * l * l, -6.0 * l, (2.0 - phi) * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, (2.0 - phi) * l * l, -6.0 * l, (4.0 + phi) * l * l],
    ];
    // (deflection, slope) coordinates of each plane and the sign of the slope coordinate.
    let planes = [([0, 4, 6, 10], 1.0), ([1, 3, 7, 9], -1.0)];
    for (idx, slope_sign) in planes {
        let sign = [1.0, slope_sign, 1.0, slope_sign];
        for i in 0..4 {
            for j in 0..4 {
                k[idx[i]][idx[j]] += c * bend[i][j] * sign[i] * sign[j];
            }
        }
    }
    let axial = s.e * s.area() / l;
    let torsion = s.g * 2.0 * s.second_moment() / l;
    for (dof, v) in [(2, axial), (5, torsion)] {
        k[dof][dof] += v;
        k[dof + 6][dof + 6] += v;
        k[dof][dof + 6] -= v;
        k[dof + 6][dof] -= v;
    }
    k
}

/// Lumped masses of one end: half the element's mass on x, y, z, half its section rotary
/// inertia `rho I l / 2` on rx, ry and half its polar inertia on rz (diagonal M).
pub fn lumped_half(s: &Section, l: f64) -> [f64; 6] {
    let m = s.density * s.area() * l / 2.0;
    let id = s.density * s.second_moment() * l / 2.0;
    [m, m, m, id, id, 2.0 * id]
}
