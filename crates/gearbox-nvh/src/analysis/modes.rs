//! Undamped modes and modal damping ratios.

use crate::linalg::{generalized_symmetric_eigen, lowest_generalized_eigen};

/// From this many DOFs on, [`Modes::lowest`] iterates for the modes it needs instead of
/// solving the full eigenproblem.
pub const LOWEST_FROM_DOFS: usize = 200;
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
    /// `eta_i = phi_i^T H phi_i / omega_i^2`: each mode's share of the structural damping
    /// (exact when it is proportional to the stiffness).
    pub loss_factor: Vec<f64>,
}

impl Modes {
    /// The rigid rotation of a freely turning train is a mode of zero frequency; its damping
    /// ratio is 0 when no damper acts on it (Rayleigh damping does not) and infinite when a
    /// drag damper does (an overdamped pole at zero frequency).
    pub fn compute(s: &Structure) -> Modes {
        let (lambda, shapes) = generalized_symmetric_eigen(&s.k_total(), &s.m)
            .expect("validated models have a positive-definite mass matrix");
        let scale = lambda.iter().fold(0.0f64, |a, l| a.max(l.abs()));
        Self::from_pairs(s, &lambda, shapes, scale)
    }

    /// The modes up to `f_max_hz` only (all of them, repeated ones included), without the
    /// full eigen-solution: for large models (subspace iteration, see
    /// [`crate::linalg::lowest_generalized_eigen`]). Small models get [`Self::compute`]'s modes
    /// up to `f_max_hz`.
    pub fn lowest(s: &Structure, f_max_hz: f64) -> Modes {
        let lambda_max = (2.0 * PI * f_max_hz).powi(2);
        let k = s.k_total();
        if s.dof() > LOWEST_FROM_DOFS {
            if let Some((lambda, shapes)) = lowest_generalized_eigen(&k, &s.m, lambda_max) {
                // The rigid-mode threshold relative to the stiffest diagonal ratio.
                let scale = (0..s.dof())
                    .map(|i| k[(i, i)] / s.m[(i, i)])
                    .fold(0.0f64, f64::max);
                return Self::from_pairs(s, &lambda, shapes, scale);
            }
        }
        let all = Self::compute(s);
        let keep = all.omega.iter().filter(|&&w| w * w <= lambda_max).count();
        Modes {
            omega: all.omega[..keep].to_vec(),
            shapes: all.shapes.columns(0, keep).into_owned(),
            damping_ratio: all.damping_ratio[..keep].to_vec(),
            loss_factor: all.loss_factor[..keep].to_vec(),
        }
    }

    /// Frequencies and damping ratios of eigenpairs (`scale`: the largest eigenvalue's size, for
    /// the rigid-mode threshold).
    fn from_pairs(s: &Structure, lambda: &[f64], shapes: DMatrix<f64>, scale: f64) -> Modes {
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
        let loss_factor = (0..omega.len())
            .map(|i| {
                let phi = shapes.column(i);
                let h = (phi.transpose() * &s.h_s * phi)[(0, 0)];
                if omega[i] > 0.0 {
                    h / (omega[i] * omega[i])
                } else {
                    0.0
                }
            })
            .collect();
        Modes {
            omega,
            shapes,
            damping_ratio,
            loss_factor,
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
