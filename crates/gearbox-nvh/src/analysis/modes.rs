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
    pub fn compute(s: &Structure) -> Modes {
        let (lambda, shapes) = generalized_symmetric_eigen(&s.k_total(), &s.m)
            .expect("validated models have a positive-definite mass matrix");
        let omega: Vec<f64> = lambda.iter().map(|l| l.max(0.0).sqrt()).collect();
        let c = s.c_total();
        let damping_ratio = (0..omega.len())
            .map(|i| {
                let phi = shapes.column(i);
                (phi.transpose() * &c * phi)[(0, 0)] / (2.0 * omega[i])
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
