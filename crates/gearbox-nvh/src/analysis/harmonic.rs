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
        Complex64::new(k[(i, j)] - omega * omega * s.m[(i, j)], omega * c[(i, j)])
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
            2.0 * modes.damping_ratio[r] * w * omega,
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
    let mut f = CVector::zeros(s.dof());
    for (mesh, row) in spec.meshes.iter().zip(&s.meshes) {
        let mut amp = Complex64::new(0.0, 0.0);
        let ex = &mesh.excitation;
        if ex.order == order {
            amp += Complex64::from_polar(ex.force_amp, ex.phase);
        }
        if let Some(h) = mesh.transmission_error.harmonics.get(order as usize - 1) {
            let e = Complex64::from_polar(h.amp, h.phase);
            amp += e * Complex64::new(row.k_mean, omega * row.c_mesh);
        }
        for i in 0..s.dof() {
            f[i] += amp * row.g[i];
        }
    }
    f
}
