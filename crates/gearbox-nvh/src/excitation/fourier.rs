//! Fourier series in the mesh phase (seed eqs. 2 and 3, model-file `transmission_error` and
//! `stiffness_variation`) and the least-squares fit of a periodic function by one. This is the
//! one Fourier evaluator of the crate: the transient solver, the linear analyses and the
//! descriptor fits all evaluate through [`FourierSeries::eval`] or [`FourierMesh::eval`].

use crate::model::format::{Harmonic, Mesh};
use num_complex::Complex64;
use std::f64::consts::TAU;

/// Harmonics up to this order take cos/sin of `h phi` from a recurrence on the stack (one
/// `sin_cos` per evaluation); higher orders are computed directly.
const STACK_HARMONICS: usize = 32;

/// One non-zero harmonic `amp cos(h phi + phase)`, the phase kept as (cos, sin).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Term {
    h: usize,
    amp: f64,
    cos_p: f64,
    sin_p: f64,
}

/// `cos(h phi)`, `sin(h phi)` for `h <= h_max`, shared by the series evaluated at one phase.
struct Trig {
    phi: f64,
    direct: bool,
    c: [f64; STACK_HARMONICS + 1],
    s: [f64; STACK_HARMONICS + 1],
}

impl Trig {
    #[inline]
    fn new(phi: f64, h_max: usize) -> Trig {
        let mut t = Trig {
            phi,
            direct: h_max > STACK_HARMONICS,
            c: [0.0; STACK_HARMONICS + 1],
            s: [0.0; STACK_HARMONICS + 1],
        };
        if !t.direct && h_max > 0 {
            // Angle-addition recurrence: one sin_cos per phase.
            let (s1, c1) = phi.sin_cos();
            t.c[0] = 1.0;
            for h in 1..=h_max {
                t.c[h] = t.c[h - 1] * c1 - t.s[h - 1] * s1;
                t.s[h] = t.s[h - 1] * c1 + t.c[h - 1] * s1;
            }
        }
        t
    }

    #[inline]
    fn cos_sin(&self, h: usize) -> (f64, f64) {
        if self.direct {
            let (sh, ch) = (h as f64 * self.phi).sin_cos();
            (ch, sh)
        } else {
            (self.c[h], self.s[h])
        }
    }
}

/// `f(phi) = mean + sum_h amp_h cos(h*phi + phase_h)`, h = index + 1.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FourierSeries {
    mean: f64,
    /// Number of harmonics given (zero amplitudes included).
    len: usize,
    terms: Vec<Term>,
    /// Highest harmonic with a non-zero amplitude (0: constant).
    h_max: usize,
}

impl FourierSeries {
    pub fn new(mean: f64, harmonics: &[Harmonic]) -> FourierSeries {
        let terms: Vec<Term> = harmonics
            .iter()
            .enumerate()
            .filter(|(_, h)| h.amp != 0.0)
            .map(|(i, h)| Term {
                h: i + 1,
                amp: h.amp,
                cos_p: h.phase.cos(),
                sin_p: h.phase.sin(),
            })
            .collect();
        FourierSeries {
            mean,
            len: harmonics.len(),
            h_max: terms.iter().map(|t| t.h).max().unwrap_or(0),
            terms,
        }
    }

    /// The constant term.
    pub fn mean(&self) -> f64 {
        self.mean
    }

    /// Whether every harmonic amplitude is zero.
    pub fn is_constant(&self) -> bool {
        self.terms.is_empty()
    }

    /// `amp_h * exp(i*phase_h)` for h = 1, 2, ... (zero for harmonics of zero amplitude).
    pub fn coeffs(&self) -> Vec<Complex64> {
        let mut c = vec![Complex64::new(0.0, 0.0); self.len];
        for t in &self.terms {
            c[t.h - 1] = Complex64::new(t.amp * t.cos_p, t.amp * t.sin_p);
        }
        c
    }

    /// Value and derivative `df/dphi`.
    #[inline]
    pub fn eval(&self, phi: f64) -> (f64, f64) {
        self.eval_trig(&Trig::new(phi, self.h_max), self.mean)
    }

    /// The series with `start` in place of the mean's accumulator: terms are added in order
    /// of the harmonics (the sum's rounding is part of the solver's reproducibility).
    #[inline]
    fn eval_trig(&self, trig: &Trig, start: f64) -> (f64, f64) {
        let (mut v, mut dv) = (start, 0.0);
        for t in &self.terms {
            let (ch, sh) = trig.cos_sin(t.h);
            v += t.amp * (ch * t.cos_p - sh * t.sin_p);
            dv -= t.amp * t.h as f64 * (sh * t.cos_p + ch * t.sin_p);
        }
        (v, dv)
    }

    /// Bound on `|d^n f / dphi^n|` over the cycle: `sum_h h^n |c_h|`. With the mesh-phase rate
    /// `phi'`, a master that streams this series by input interpolation of order `p` over a
    /// communication step `dt` (value plus `p` derivatives at the step start) errs by at most
    /// `bound(p + 1) * (phi' dt)^(p + 1) / (p + 1)!` (Taylor remainder).
    pub fn derivative_bound(&self, n: u32) -> f64 {
        self.terms
            .iter()
            .map(|t| (t.h as f64).powi(n as i32) * t.amp.abs())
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
        let harmonics: Vec<Harmonic> = (1..=harmonics)
            .map(|h| {
                let s: Complex64 = vals
                    .iter()
                    .enumerate()
                    .map(|(j, v)| {
                        v * Complex64::from_polar(1.0, -TAU * (h * j) as f64 / samples as f64)
                    })
                    .sum();
                let c = s * (2.0 / samples as f64);
                Harmonic {
                    amp: c.norm(),
                    phase: c.arg(),
                }
            })
            .collect();
        FourierSeries::new(mean, &harmonics)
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

    /// Whether `k_m` is the constant `k_mean`.
    pub fn constant_stiffness(&self) -> bool {
        self.kappa.is_constant()
    }

    /// `(e, de/dphi, k_m, dk_m/dphi)`; cos/sin of the harmonics computed once for both series.
    #[inline]
    pub fn eval(&self, phi: f64) -> [f64; 4] {
        let trig = Trig::new(phi, self.te.h_max.max(self.kappa.h_max));
        let (e, de) = self.te.eval_trig(&trig, self.te.mean);
        let (k_rel, dk_rel) = self.kappa.eval_trig(&trig, 1.0 + self.kappa.mean);
        [e, de, self.k_mean * k_rel, self.k_mean * dk_rel]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recurrence_and_direct_cosines_agree_with_the_closed_form() {
        let hs = |amps: &[(f64, f64)]| -> Vec<Harmonic> {
            amps.iter()
                .map(|&(amp, phase)| Harmonic { amp, phase })
                .collect()
        };
        let te = hs(&[(1e-6, 0.3), (0.0, 0.0), (2e-7, -1.1)]);
        let f = FourierMesh {
            te: FourierSeries::new(0.0, &te),
            k_mean: 2.0,
            kappa: FourierSeries::new(0.0, &hs(&[(0.1, 0.7)])),
        };
        // 40 harmonics: beyond the stack table, evaluated directly.
        let mut long = vec![(0.0, 0.0); 39];
        long.push((1e-8, 0.2));
        let direct = FourierSeries::new(0.0, &hs(&long));
        for &phi in &[0.0, 1.3, 1234.5] {
            let [e, de, k, dk] = f.eval(phi);
            let e_ref = 1e-6 * (phi + 0.3).cos() + 2e-7 * (3.0 * phi - 1.1).cos();
            let de_ref = -1e-6 * (phi + 0.3).sin() - 6e-7 * (3.0 * phi - 1.1).sin();
            assert!((e - e_ref).abs() < 1e-18);
            assert!((de - de_ref).abs() < 1e-17);
            assert!((k - 2.0 * (1.0 + 0.1 * (phi + 0.7).cos())).abs() < 1e-13);
            assert!((dk + 0.2 * (phi + 0.7).sin()).abs() < 1e-13);
            assert_eq!(f.te.eval(phi), (e, de));
            // The reference's argument 40 phi + 0.2 is itself rounded (1e-11 rad at phi = 1234.5).
            let (v, dv) = direct.eval(phi);
            assert!((v - 1e-8 * (40.0 * phi + 0.2).cos()).abs() < 1e-18);
            assert!((dv + 4e-7 * (40.0 * phi + 0.2).sin()).abs() < 1e-17);
        }
        assert_eq!(f.te.coeffs().len(), 3);
        assert_eq!(f.te.coeffs()[1], Complex64::new(0.0, 0.0));
    }
}
