//! Dense linear algebra shared by the model checks and the analyses.

use nalgebra::{DMatrix, DVector};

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

/// Whether the pencil `(K, M)` (M positive definite) has no eigenvalue at or below `fraction`
/// of its largest one, decided without an eigen-solution: `K - 2 fraction l M` positive definite,
/// `l` the largest eigenvalue estimated by 40 power iterations (from below, hence the 2).
/// `None` when M is not positive definite.
pub fn no_eigenvalue_below(k: &DMatrix<f64>, m: &DMatrix<f64>, fraction: f64) -> Option<bool> {
    let mc = m.clone().cholesky()?;
    let n = k.nrows();
    let mut x = DVector::from_fn(n, |i, _| 1.0 + ((i * 7919) % 97) as f64 / 97.0);
    let mut lambda = 0.0;
    for _ in 0..40 {
        let y = mc.solve(&(k * &x));
        let norm = y.norm();
        if norm == 0.0 {
            return Some(false);
        }
        let mx = m * &x;
        lambda = (x.dot(&(k * &x)) / x.dot(&mx)).max(lambda);
        x = y / norm;
    }
    Some((k - m * (2.0 * fraction * lambda)).cholesky().is_some())
}

/// Every eigenpair of `K phi = lambda M phi` with `lambda <= lambda_max` (M positive definite,
/// K positive semi-definite), by subspace iteration on `(K + s M)^-1 M` with Rayleigh-Ritz: the
/// lowest modes of a large model without its full eigen-solution. The block grows until its
/// largest Ritz value is well above `lambda_max`, so repeated eigenvalues are all found. Values
/// ascending, vectors mass-normalised with their largest component positive; `None` when a
/// factorisation fails.
pub fn lowest_generalized_eigen(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    lambda_max: f64,
) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let n = k.nrows();
    // A shift that makes K + s M positive definite with rigid-body modes present, small
    // against every elastic eigenvalue of interest.
    let scale = (0..n)
        .map(|i| k[(i, i)] / m[(i, i)].max(f64::MIN_POSITIVE))
        .fold(0.0f64, f64::max);
    let shift = 1e-9 * scale.max(1.0);
    let op = (k + m * shift).cholesky()?;
    let mut p = 16.min(n);
    let start =
        |i: usize, j: usize| (((i + 1) * (j + 3) * 2654435761usize) % 1000) as f64 / 1000.0 - 0.5;
    let mut x = DMatrix::from_fn(n, p, start);
    // Ritz values are upper bounds that fall to the lowest eigenvalues: those up to `watch`
    // must settle (from the third iteration on), and the block must reach past `4 lambda_max`
    // so that they converge at least by half per iteration.
    let watch = 2.0 * lambda_max.max(0.0) + shift;
    loop {
        let mut values = vec![f64::INFINITY; p];
        let mut done = false;
        for iteration in 0..300 {
            let y = op.solve(&(m * &x));
            let kr = y.transpose() * k * &y;
            let mr = y.transpose() * m * &y;
            let (ritz, z) = generalized_symmetric_eigen(&kr, &mr)?;
            x = &y * z;
            let change = ritz
                .iter()
                .zip(&values)
                .filter(|(r, _)| **r <= watch)
                .map(|(r, v)| ((r - v) / r.abs().max(scale * 1e-12)).abs())
                .fold(0.0f64, f64::max);
            values = ritz;
            // The top Ritz value only falls: a block whose top is already below the margin
            // must grow, and need not converge first.
            if iteration > 1 && p < n && values[p - 1] <= 2.0 * watch {
                break;
            }
            if iteration > 1 && change < 1e-13 {
                done = true;
                break;
            }
        }
        // Complete when the block reaches well past lambda_max (its lower part has converged
        // at rate lambda_i / lambda_p) or holds every mode.
        let top = values[p - 1];
        if p == n || (done && top > 2.0 * watch) {
            let keep = values.iter().filter(|&&v| v <= lambda_max).count();
            let mut vectors = DMatrix::zeros(n, keep);
            for j in 0..keep {
                let mut phi = x.column(j).into_owned();
                let norm = phi.dot(&(m * &phi)).sqrt();
                phi /= norm;
                if phi[phi.iamax()] < 0.0 {
                    phi = -phi;
                }
                vectors.set_column(j, &phi);
            }
            return Some((values[..keep].to_vec(), vectors));
        }
        // Grow the block from the vectors found, with new start columns.
        let grown = (2 * p).min(n);
        let old = x.clone();
        x = DMatrix::from_fn(
            n,
            grown,
            |i, j| if j < p { old[(i, j)] } else { start(i, j) },
        );
        p = grown;
    }
}

/// The smallest eigenvalue of the symmetric `m` and its vector when it is below `-allowance`
/// (the matrix is then not positive semi-definite to the allowance), else `None`. A Cholesky
/// factorisation of `m + allowance I` decides the usual case without an eigen-solution.
pub fn negative_eigenvalue(m: &DMatrix<f64>, allowance: f64) -> Option<(f64, DVector<f64>)> {
    let n = m.nrows();
    if (m + DMatrix::identity(n, n) * allowance)
        .cholesky()
        .is_some()
    {
        return None;
    }
    let eig = nalgebra::SymmetricEigen::new(m.clone());
    let (k, &min) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    (min < -allowance).then(|| (min, eig.eigenvectors.column(k).into_owned()))
}
