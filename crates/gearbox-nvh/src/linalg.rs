//! Dense linear algebra shared by the model checks and the analyses.

use nalgebra::DMatrix;

/// Generalised symmetric eigenproblem `K phi = lambda M phi` for symmetric `K` and symmetric
/// positive-definite `M`, through the Cholesky factor `M = L L^T` and the symmetric eigensolver
/// of `L^-1 K L^-T`. Returns the eigenvalues ascending and the M-normalised eigenvectors
/// (`phi^T M phi = 1`) as columns in the same order. `None` when `M` is not positive definite.
pub fn generalized_symmetric_eigen(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let chol = m.clone().cholesky()?;
    let l = chol.l();
    let l_inv = l.clone().try_inverse()?;
    let a = &l_inv * k * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let values = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let n = k.nrows();
    let mut vectors = DMatrix::zeros(n, n);
    let back = l_inv.transpose();
    for (col, &i) in order.iter().enumerate() {
        let mut phi = &back * eig.eigenvectors.column(i);
        // Sign convention: largest component positive, so shapes are reproducible.
        let imax = phi.iamax();
        if phi[imax] < 0.0 {
            phi = -phi;
        }
        vectors.set_column(col, &phi);
    }
    Some((values, vectors))
}
