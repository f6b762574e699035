//! Undamped modes and modal damping ratios.

use crate::linalg::generalized_symmetric_eigen;
use crate::model::Structure;
use nalgebra::DMatrix;
use std::f64::consts::PI;

#[derive(Debug, Clone)]
pub struct Modes {
    /// Circular natural frequencies, rad/s, ascending.
    pub omega: Vec<f64>,
    /// Mass-normalised shapes as columns (`Phi^T M Phi = I`).
    pub shapes: DMatrix<f64>,
    /// `zeta_i = phi_i^T C phi_i / (2 omega_i)`: exact for proportional damping, the usual
    /// diagonal approximation otherwise.
    pub damping_ratio: Vec<f64>,
}

impl Modes {
    /// The rigid rotation of a freely turning train is a mode of zero frequency; its damping
    /// ratio is 0 when no damper acts on it (Rayleigh damping does not) and infinite when a
    /// drag damper does (an overdamped pole at zero frequency).
    pub fn compute(s: &Structure) -> Modes {
        let (lambda, shapes) = generalized_symmetric_eigen(&s.k_total(), &s.m)
            .expect("validated models have a positive-definite mass matrix");
        let scale = lambda.iter().fold(0.0f64, |a, l| a.max(l.abs()));
        let omega: Vec<f64> = lambda
            .iter()
            .map(|&l| if l <= 1e-10 * scale { 0.0 } else { l.sqrt() })
            .collect();
        let c = s.c_total();
        let c_scale = (0..s.dof()).fold(0.0f64, |a, i| a.max(c[(i, i)] / s.m[(i, i)]));
        let damping_ratio = (0..omega.len())
            .map(|i| {
                let phi = shapes.column(i);
                let modal = (phi.transpose() * &c * phi)[(0, 0)];
                if omega[i] > 0.0 {
                    modal / (2.0 * omega[i])
                } else if modal.abs() <= 1e-9 * c_scale {
                    0.0
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        Modes {
            omega,
            shapes,
            damping_ratio,
        }
    }

    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega.iter().map(|w| w / (2.0 * PI)).collect()
    }

    pub fn len(&self) -> usize {
        self.omega.len()
    }

    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }
}
