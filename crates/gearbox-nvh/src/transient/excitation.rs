//! Periodic mesh excitation: transmission error `e(phi)` and relative mesh stiffness
//! `k_m(phi)/k_bar`, with their phase derivatives, and tooth-indexed errors. One interface
//! ([`Excitation`]): the model file's Fourier series, or a source of [`crate::excitation`]
//! (LTCA or measurement descriptor tables, or the streamed inputs).

use crate::excitation::{MeshExcitation, ToothIndexed};
use crate::model::format::{Harmonic, Mesh};

/// Values of the excitation at one mesh phase.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExcitationValue {
    /// Transmission error e, m.
    pub e: f64,
    /// de/dphi, m/rad.
    pub de: f64,
    /// k_m / k_bar.
    pub k_rel: f64,
    /// d(k_m / k_bar)/dphi, 1/rad.
    pub dk_rel: f64,
}

/// A source of the periodic mesh functions.
#[derive(Debug, Clone, PartialEq)]
pub enum Excitation {
    Fourier(Fourier),
    /// Descriptor tables (or the streamed source: then `e` from this part is zero and the
    /// stiffness is the input `km_ext`) plus tooth-indexed errors.
    Descriptor(Box<DescriptorSource>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct DescriptorSource {
    pub source: MeshExcitation,
    pub tooth: ToothIndexed,
    /// k_bar the relative stiffness refers to, N/m.
    pub k_mean: f64,
}

impl Excitation {
    pub fn from_mesh(mesh: &Mesh) -> Excitation {
        Excitation::Fourier(Fourier::from_mesh(mesh))
    }

    /// The mesh-periodic part at phase `phi` and mesh load `load` (N, for load-dependent maps).
    #[inline(always)]
    pub fn eval(&self, phi: f64, load: f64) -> ExcitationValue {
        match self {
            Excitation::Fourier(f) => f.eval(phi),
            Excitation::Descriptor(d) => match d.source.eval(phi, load) {
                Some([e, de, k, dk]) => ExcitationValue {
                    e,
                    de,
                    k_rel: k / d.k_mean,
                    dk_rel: dk / d.k_mean,
                },
                None => ExcitationValue {
                    k_rel: 1.0,
                    ..ExcitationValue::default()
                },
            },
        }
    }

    /// Whether `k_m` is the constant mean stiffness (descriptor tables are taken as varying).
    pub fn constant_stiffness(&self) -> bool {
        matches!(self, Excitation::Fourier(f) if f.km.is_empty())
    }

    #[inline]
    pub fn has_tooth(&self) -> bool {
        matches!(self, Excitation::Descriptor(d) if !d.tooth.is_empty())
    }

    /// Tooth-indexed error `(e, de/dtheta_p, de/dtheta_g)`, if any.
    #[inline]
    pub fn tooth(&self, theta_p: f64, theta_g: f64) -> Option<(f64, f64, f64)> {
        match self {
            Excitation::Descriptor(d) if !d.tooth.is_empty() => {
                Some(d.tooth.eval(theta_p, theta_g))
            }
            _ => None,
        }
    }
}

/// One harmonic `amp * cos(h*phi + phase)`, phase stored as (cos, sin).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Term {
    h: f64,
    idx: usize,
    amp: f64,
    cos_p: f64,
    sin_p: f64,
}

/// `e = e0 + sum E_h cos(h phi + psi_h)`, `k_rel = 1 + sum kappa_h cos(h phi + chi_h)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Fourier {
    e0: f64,
    te: Vec<Term>,
    km: Vec<Term>,
    /// Highest harmonic with a non-zero amplitude (0: constant).
    h_max: usize,
    /// Scratch-free evaluation needs cos/sin of h*phi for h <= h_max; kept on the stack up to
    /// this many harmonics, beyond that computed directly.
    direct: bool,
}

const STACK_HARMONICS: usize = 32;

fn terms(hs: &[Harmonic]) -> Vec<Term> {
    hs.iter()
        .enumerate()
        .filter(|(_, h)| h.amp != 0.0)
        .map(|(i, h)| Term {
            h: (i + 1) as f64,
            idx: i + 1,
            amp: h.amp,
            cos_p: h.phase.cos(),
            sin_p: h.phase.sin(),
        })
        .collect()
}

impl Fourier {
    pub fn from_mesh(mesh: &Mesh) -> Fourier {
        let te = terms(&mesh.transmission_error.harmonics);
        let km = terms(&mesh.stiffness_variation.harmonics);
        let h_max = te.iter().chain(&km).map(|t| t.idx).max().unwrap_or(0);
        Fourier {
            e0: mesh.transmission_error.mean,
            te,
            km,
            h_max,
            direct: h_max > STACK_HARMONICS,
        }
    }

    #[inline]
    pub fn eval(&self, phi: f64) -> ExcitationValue {
        let mut v = ExcitationValue {
            e: self.e0,
            de: 0.0,
            k_rel: 1.0,
            dk_rel: 0.0,
        };
        if self.h_max == 0 {
            return v;
        }
        // cos(h phi), sin(h phi) by the angle-addition recurrence: one sin_cos per call.
        let mut c = [0.0; STACK_HARMONICS + 1];
        let mut s = [0.0; STACK_HARMONICS + 1];
        if !self.direct {
            let (s1, c1) = phi.sin_cos();
            c[0] = 1.0;
            for h in 1..=self.h_max {
                c[h] = c[h - 1] * c1 - s[h - 1] * s1;
                s[h] = s[h - 1] * c1 + c[h - 1] * s1;
            }
        }
        let cs = |t: &Term| {
            if self.direct {
                let (sh, ch) = (t.h * phi).sin_cos();
                (ch, sh)
            } else {
                (c[t.idx], s[t.idx])
            }
        };
        for t in &self.te {
            let (ch, sh) = cs(t);
            v.e += t.amp * (ch * t.cos_p - sh * t.sin_p);
            v.de -= t.amp * t.h * (sh * t.cos_p + ch * t.sin_p);
        }
        for t in &self.km {
            let (ch, sh) = cs(t);
            v.k_rel += t.amp * (ch * t.cos_p - sh * t.sin_p);
            v.dk_rel -= t.amp * t.h * (sh * t.cos_p + ch * t.sin_p);
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;

    #[test]
    fn recurrence_matches_direct_cosines() {
        let mut spec = Model::benchmark().spec().clone();
        let m = &mut spec.meshes[0];
        m.transmission_error.harmonics = vec![
            Harmonic {
                amp: 1e-6,
                phase: 0.3,
            },
            Harmonic {
                amp: 0.0,
                phase: 0.0,
            },
            Harmonic {
                amp: 2e-7,
                phase: -1.1,
            },
        ];
        m.stiffness_variation.harmonics = vec![Harmonic {
            amp: 0.1,
            phase: 0.7,
        }];
        let f = Fourier::from_mesh(&spec.meshes[0]);
        for &phi in &[0.0, 1.3, 1234.5] {
            let v = f.eval(phi);
            assert_eq!(v, Excitation::Fourier(f.clone()).eval(phi, 0.0));
            let e = 1e-6 * (phi + 0.3).cos() + 2e-7 * (3.0 * phi - 1.1).cos();
            let de = -1e-6 * (phi + 0.3).sin() - 6e-7 * (3.0 * phi - 1.1).sin();
            assert!((v.e - e).abs() < 1e-18);
            assert!((v.de - de).abs() < 1e-17);
            assert!((v.k_rel - (1.0 + 0.1 * (phi + 0.7).cos())).abs() < 1e-13);
            assert!((v.dk_rel + 0.1 * (phi + 0.7).sin()).abs() < 1e-13);
        }
    }
}
