//! Checks of drivetrain values that the generic model cannot name well.

use super::compile::Builder;

/// A bearing block must be `n x n`, finite, symmetric and positive semi-definite: a block
/// that could supply energy would make the model unstable.
pub(super) fn symmetric_psd(b: &mut Builder<'_>, path: &str, block: &[Vec<f64>], n: usize) -> bool {
    if block.len() != n || block.iter().any(|r| r.len() != n) {
        b.fail(
            path,
            format!("must be a {n} x {n} matrix over (x, y, z, rx, ry)"),
        );
        return false;
    }
    if block.iter().flatten().any(|v| !v.is_finite()) {
        b.fail(path, "every entry must be a finite number");
        return false;
    }
    let scale = block.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    for (i, row) in block.iter().enumerate() {
        for (j, &v) in row.iter().enumerate().take(i) {
            if (v - block[j][i]).abs() > 1e-9 * scale {
                let reason = format!(
                    "the matrix must be symmetric: [{i}][{j}] = {v} but [{j}][{i}] = {}",
                    block[j][i]
                );
                b.fail(path, reason);
                return false;
            }
        }
    }
    let m = nalgebra::DMatrix::from_fn(n, n, |i, j| block[i][j]);
    let min = m.symmetric_eigen().eigenvalues.min();
    if min < -1e-9 * scale {
        b.fail(
            path,
            format!("the matrix must be positive semi-definite: it has the eigenvalue {min:.4e} (it would supply energy)"),
        );
        return false;
    }
    true
}
