//! Fourier series in the mesh phase (seed eqs. 2 and 3, model-file `transmission_error` and
//! `stiffness_variation`) and the least-squares fit of a periodic function by one.

use crate::model::format::{Harmonic, Mesh};
use num_complex::Complex64;
use std::f64::consts::TAU;

/// `f(phi) = mean + sum_h amp_h cos(h*phi + phase_h)`, h = index + 1.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FourierSeries {
    pub mean: f64,
    /// `amp_h * exp(i*phase_h)` for h = 1, 2, ...
    pub coeffs: Vec<Complex64>,
}

impl FourierSeries {
    pub fn new(mean: f64, harmonics: &[Harmonic]) -> FourierSeries {
        FourierSeries {
            mean,
            coeffs: harmonics
                .iter()
                .map(|h| Complex64::from_polar(h.amp, h.phase))
                .collect(),
        }
    }

    /// Value and derivative; one `sin_cos`, the harmonics by complex rotation.
    #[inline]
    pub fn eval(&self, phi: f64) -> (f64, f64) {
        let (s, c) = phi.sin_cos();
        let z1 = Complex64::new(c, s);
        let mut z = z1;
        let (mut v, mut dv) = (self.mean, 0.0);
        for (k, a) in self.coeffs.iter().enumerate() {
            let w = a * z;
            v += w.re;
            dv -= (k as f64 + 1.0) * w.im;
            z *= z1;
        }
        (v, dv)
    }

    /// Bound on `|d^n f / dphi^n|` over the cycle: `sum_h h^n |c_h|`. With the mesh-phase rate
    /// `phi'`, a master that streams this series by input interpolation of order `p` over a
    /// communication step `dt` (value plus `p` derivatives at the step start) errs by at most
    /// `bound(p + 1) * (phi' dt)^(p + 1) / (p + 1)!` (Taylor remainder).
    pub fn derivative_bound(&self, n: u32) -> f64 {
        self.coeffs
            .iter()
            .enumerate()
            .map(|(k, c)| (k as f64 + 1.0).powi(n as i32) * c.norm())
            .sum::<f64>()
            + if n == 0 { self.mean.abs() } else { 0.0 }
    }

    /// Fit `harmonics` harmonics to a 2*pi-periodic function by sampling it uniformly at
    /// `samples` points (the trapezoidal rule, exact for trigonometric polynomials of degree
    /// below `samples/2`, hence the least-squares fit on that grid).
    pub fn fit(f: impl Fn(f64) -> f64, harmonics: usize, samples: usize) -> FourierSeries {
        assert!(
            samples > 2 * harmonics,
            "need more than 2 samples per harmonic"
        );
        let vals: Vec<f64> = (0..samples)
            .map(|j| f(TAU * j as f64 / samples as f64))
            .collect();
        let mean = vals.iter().sum::<f64>() / samples as f64;
        let coeffs = (1..=harmonics)
            .map(|h| {
                let s: Complex64 = vals
                    .iter()
                    .enumerate()
                    .map(|(j, v)| {
                        v * Complex64::from_polar(1.0, -TAU * (h * j) as f64 / samples as f64)
                    })
                    .sum();
                s * (2.0 / samples as f64)
            })
            .collect();
        FourierSeries { mean, coeffs }
    }
}

/// The model file's Fourier excitation of one mesh: `e(phi)` and
/// `k_m(phi) = k_mean (1 + sum kappa_h cos(h phi + chi_h))`.
#[derive(Debug, Clone, PartialEq)]
pub struct FourierMesh {
    pub te: FourierSeries,
    pub k_mean: f64,
    /// Relative stiffness variation (mean 0).
    pub kappa: FourierSeries,
}

impl FourierMesh {
    pub fn from_mesh(mesh: &Mesh) -> FourierMesh {
        FourierMesh {
            te: FourierSeries::new(
                mesh.transmission_error.mean,
                &mesh.transmission_error.harmonics,
            ),
            k_mean: mesh.k_mean,
            kappa: FourierSeries::new(0.0, &mesh.stiffness_variation.harmonics),
        }
    }

    /// `(e, de/dphi, k_m, dk_m/dphi)`.
    #[inline]
    pub fn eval(&self, phi: f64) -> [f64; 4] {
        let (e, de) = self.te.eval(phi);
        let (r, dr) = self.kappa.eval(phi);
        [e, de, self.k_mean * (1.0 + r), self.k_mean * dr]
    }
}
