//! The static operating point: the elastic balance `K q + f_c(q) = F` with the nonlinear
//! supports' force laws `f_c` (clearance, `F = k d^n`), by Newton iterations. A freely turning
//! train under unbalanced torques accelerates rigidly: the rigid acceleration is the Lagrange
//! multiplier of `r^T M q = 0` (no rigid offset in the deformation), so the inertia of the
//! acceleration is part of the balance.

use nalgebra::{DMatrix, DVector};

/// A support whose force law is not linear: deflection `d = w . q` (`q_a - q_b` for a support
/// between coordinates `a` and `b`; a combination of them in a reduced basis), force
/// `sign(d) k max(|d|-c, 0)^n` along `w`.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// The deflection's terms `(coordinate, factor)`.
    pub w: Vec<(usize, f64)>,
    pub k: f64,
    pub clearance: f64,
    pub exponent: f64,
}

impl Contact {
    pub fn deflection(&self, q: &[f64]) -> f64 {
        self.w.iter().map(|&(i, f)| f * q[i]).sum()
    }

    /// Force on `a` and tangent stiffness at deflection `d`.
    pub fn law(&self, d: f64) -> (f64, f64) {
        let pen = (d.abs() - self.clearance).max(0.0);
        let force = d.signum() * self.k * pen.powf(self.exponent);
        let tangent = if pen > 0.0 {
            self.exponent * self.k * pen.powf(self.exponent - 1.0)
        } else {
            0.0
        };
        (force, tangent)
    }

    /// Add `tangent * w w^T` to `k`.
    pub fn add_tangent(&self, k: &mut DMatrix<f64>, tangent: f64) {
        for &(i, si) in &self.w {
            for &(j, sj) in &self.w {
                k[(i, j)] += si * sj * tangent;
            }
        }
    }
}

/// Solve `k_lin q + f_c(q) = rhs` (with `r^T M q = 0` and the rigid acceleration as unknown
/// when `rigid = M r` is given). `None` when singular.
pub fn equilibrium(
    k_lin: &DMatrix<f64>,
    rhs: &DVector<f64>,
    rigid: Option<&DVector<f64>>,
    contacts: &[Contact],
) -> Option<DVector<f64>> {
    let n = k_lin.nrows();
    let mut q = DVector::zeros(n);
    for _ in 0..60 {
        let mut k = k_lin.clone();
        let mut res = rhs - k_lin * &q;
        for c in contacts {
            let (force, tangent) = c.law(c.deflection(q.as_slice()));
            // An open support keeps a trace of its stiffness so that K stays regular while
            // another element carries the load.
            c.add_tangent(&mut k, tangent.max(1e-9 * c.k));
            for &(i, s) in &c.w {
                res[i] -= s * force;
            }
        }
        let dq = match rigid {
            Some(mr) => augmented_solve(&k, mr, &res, &q)?,
            None => k.lu().solve(&res)?,
        };
        q += &dq;
        if contacts.is_empty() || dq.amax() <= 1e-13 * q.amax().max(1e-300) {
            break;
        }
    }
    q.iter().all(|v| v.is_finite()).then_some(q)
}

/// Largest unbalanced force of `q` relative to the largest applied load,
/// `max|rhs - K q - f_c(q) - M r a| / max|rhs|`, with the rigid acceleration `a` that balances
/// best (the seed's table 8 asks for at most 1e-3).
pub fn residual(
    k_lin: &DMatrix<f64>,
    rhs: &DVector<f64>,
    rigid: Option<&DVector<f64>>,
    contacts: &[Contact],
    q: &DVector<f64>,
) -> f64 {
    let mut res = rhs - k_lin * q;
    for c in contacts {
        let (force, _) = c.law(c.deflection(q.as_slice()));
        for &(i, s) in &c.w {
            res[i] -= s * force;
        }
    }
    if let Some(mr) = rigid {
        let a = mr.dot(&res) / mr.dot(mr).max(1e-300);
        res -= mr * a;
    }
    let load = rhs.amax();
    if load == 0.0 {
        res.amax()
    } else {
        res.amax() / load
    }
}

/// Solve `[K, Mr; (Mr)^T, 0] [dq; a] = [res; -(Mr)^T q]`: the Newton step with the rigid
/// acceleration `a` as multiplier.
fn augmented_solve(
    k: &DMatrix<f64>,
    mr: &DVector<f64>,
    res: &DVector<f64>,
    q: &DVector<f64>,
) -> Option<DVector<f64>> {
    let n = k.nrows();
    let scale = k.amax().max(1e-300) / mr.amax().max(1e-300);
    let mut a = DMatrix::zeros(n + 1, n + 1);
    a.view_mut((0, 0), (n, n)).copy_from(k);
    for i in 0..n {
        a[(i, n)] = mr[i] * scale;
        a[(n, i)] = mr[i] * scale;
    }
    let mut b = DVector::zeros(n + 1);
    b.rows_mut(0, n).copy_from(res);
    b[n] = -mr.dot(q) * scale;
    let x = a.lu().solve(&b)?;
    Some(x.rows(0, n).into_owned())
}
