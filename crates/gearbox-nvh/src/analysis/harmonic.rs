//! Complex harmonic response `[K - w^2 M + i w C] q = F` (seed eq. 6), directly and by modal
//! superposition, and the harmonic load of a mesh order.

use super::modes::Modes;
use crate::model::{ModelFile, Structure};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

pub type CVector = DVector<Complex64>;

/// Direct solution of the dynamic stiffness at circular frequency `omega`.
pub fn direct(s: &Structure, omega: f64, force: &CVector) -> CVector {
    let k = s.k_total();
    let c = s.c_total();
    let n = s.dof();
    let z = DMatrix::from_fn(n, n, |i, j| {
        Complex64::new(
            k[(i, j)] - omega * omega * s.m[(i, j)],
            omega * c[(i, j)] + s.h_s[(i, j)],
        )
    });
    z.lu()
        .solve(force)
        .expect("validated models have a regular dynamic stiffness at real frequencies")
}

/// Modal superposition with the first `retained` modes and modal damping ratios.
pub fn modal(modes: &Modes, omega: f64, force: &CVector, retained: usize) -> CVector {
    let n = modes.shapes.nrows();
    let mut q = CVector::zeros(n);
    for r in 0..retained.min(modes.len()) {
        let phi = modes.shapes.column(r);
        let f_r: Complex64 = (0..n).map(|i| force[i] * phi[i]).sum();
        let w = modes.omega[r];
        let denom = Complex64::new(
            w * w - omega * omega,
            2.0 * modes.damping_ratio[r] * w * omega + modes.loss_factor[r] * w * w,
        );
        let eta = f_r / denom;
        for i in 0..n {
            q[i] += eta * phi[i];
        }
    }
    q
}

/// Complex load amplitude of mesh order `order` at circular frequency `omega`: the equivalent
/// mesh force plus the transmission-error harmonic `G^T (k_mean + i w c_m) E_h`, for every mesh.
pub fn mesh_order_load(spec: &ModelFile, s: &Structure, order: u32, omega: f64) -> CVector {
    load_of_amplitudes(s, &mesh_order_amplitudes(spec, s, order, omega))
}

/// `sum_j amp_j g_j` over the meshes' line-of-action rows.
pub fn load_of_amplitudes(s: &Structure, amps: &[Complex64]) -> CVector {
    let mut f = CVector::zeros(s.dof());
    for (amp, row) in amps.iter().zip(&s.meshes) {
        for i in 0..s.dof() {
            f[i] += amp * row.g[i];
        }
    }
    f
}

/// The complex amplitude per mesh of [`mesh_order_load`], which is `sum_j amp_j g_j`.
pub fn mesh_order_amplitudes(
    spec: &ModelFile,
    s: &Structure,
    order: u32,
    omega: f64,
) -> Vec<Complex64> {
    spec.meshes
        .iter()
        .zip(&s.meshes)
        .map(|(mesh, row)| {
            let mut amp = Complex64::new(0.0, 0.0);
            let ex = &mesh.excitation;
            if ex.order == order {
                amp += Complex64::from_polar(ex.force_amp, ex.phase);
            }
            if let Some(h) = mesh.transmission_error.harmonics.get(order as usize - 1) {
                let e = Complex64::from_polar(h.amp, h.phase);
                amp += e * Complex64::new(row.k_mean, omega * row.c_mesh);
            }
            amp
        })
        .collect()
}

/// Harmonic response by modal superposition over the modes below a cut-off, with the static
/// correction of the modes left out (mode acceleration: `(K^-1 - sum_kept phi phi^T / w^2) F`):
/// one eigen-solution for a whole sweep instead of a complex factorisation per frequency. The
/// damping is modal (exact for Rayleigh damping, the usual diagonal approximation otherwise).
#[derive(Debug, Clone)]
pub struct ModalSolver {
    modes: Modes,
    kept: usize,
    /// Cholesky factor of the stiffness for the static correction; `None` when it is singular
    /// (a freely turning train): the modes left out then only lose their share.
    stiffness: Option<nalgebra::Cholesky<f64, nalgebra::Dyn>>,
}

/// The modes a [`ModalSolver`] computes reach this multiple of its cut-off, for the
/// enrichment check.
const COMPUTED_BEYOND_CUTOFF: f64 = 4.0;

impl ModalSolver {
    /// The modes of `s` up to `cutoff_hz` (at least one); those up to four times it are
    /// computed (only those, on a large model) for the enrichment check.
    pub fn new(s: &Structure, cutoff_hz: f64) -> ModalSolver {
        Self::with_modes(
            s,
            Modes::lowest(s, COMPUTED_BEYOND_CUTOFF * cutoff_hz),
            cutoff_hz,
        )
    }

    pub fn with_modes(s: &Structure, modes: Modes, cutoff_hz: f64) -> ModalSolver {
        let kept = Self::count_below(&modes, cutoff_hz).min(modes.len());
        let regular = modes.omega.first().is_some_and(|&w| w > 0.0);
        let stiffness = if regular {
            s.k_total().cholesky()
        } else {
            None
        };
        ModalSolver {
            modes,
            kept,
            stiffness,
        }
    }

    fn count_below(modes: &Modes, cutoff_hz: f64) -> usize {
        let w = 2.0 * std::f64::consts::PI * cutoff_hz;
        modes.omega.iter().filter(|&&o| o <= w).count().max(1)
    }

    /// The enriched basis of the truncation check: the modes below `cutoff_hz`, and at least
    /// half as many again as kept (two more at least), so that the check always adds modes
    /// while the model has any left.
    pub fn enriched(&self, cutoff_hz: f64) -> ModalSolver {
        let more = self.kept + (self.kept / 2).max(2);
        ModalSolver {
            kept: Self::count_below(&self.modes, cutoff_hz)
                .max(more)
                .min(self.modes.len()),
            ..self.clone()
        }
    }

    /// Modes in the basis, and computed (up to four times the cut-off).
    pub fn kept(&self) -> (usize, usize) {
        (self.kept, self.modes.len())
    }

    pub fn modes(&self) -> &Modes {
        &self.modes
    }

    pub fn solve(&self, omega: f64, force: &CVector) -> CVector {
        let mut q = modal(&self.modes, omega, force, self.kept);
        let re = self.residual(&force.map(|z| z.re));
        let im = self.residual(&force.map(|z| z.im));
        for i in 0..q.len() {
            q[i] += Complex64::new(re[i], im[i]);
        }
        q
    }

    /// The kept modes' dynamic response to `force` (without the static correction).
    pub fn modal_part(&self, omega: f64, force: &CVector) -> CVector {
        modal(&self.modes, omega, force, self.kept)
    }

    /// The static response of the modes left out to a real force `v`:
    /// `K^-1 v - sum_kept phi (phi . v) / w^2` (zero without a regular stiffness). Linear in
    /// `v`: a sweep computes it once per load direction.
    pub fn residual(&self, v: &DVector<f64>) -> DVector<f64> {
        let Some(k) = &self.stiffness else {
            return DVector::zeros(v.len());
        };
        let mut r = k.solve(v);
        for j in 0..self.kept {
            let w = self.modes.omega[j];
            let phi = self.modes.shapes.column(j);
            r -= phi * (phi.dot(v) / (w * w));
        }
        r
    }
}
