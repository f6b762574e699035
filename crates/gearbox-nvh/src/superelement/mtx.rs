//! Matrix Market files (`.mtx`): real matrices, `coordinate` or `array`, `general` or
//! `symmetric` (one triangle stored), as FE codes and SciPy (`scipy.io.mmwrite`) write them. The
//! parsing is nalgebra-sparse's reader (the NIST format description); duplicate coordinate
//! entries are summed, as in an assembly.

use super::{ReadError, MAX_DOFS};
use nalgebra::DMatrix;
use nalgebra_sparse::io::load_coo_from_matrix_market_str;

/// The square matrix of a Matrix Market text, dense.
pub fn read(text: &str, source: &str) -> Result<DMatrix<f64>, ReadError> {
    // The size line is checked before the reader allocates: a header claiming millions of rows
    // in a small file is refused by name.
    if let Some((line, n, m)) = size_line(text) {
        if n != m {
            return Err(ReadError::new(
                source,
                Some(line),
                format!("the matrix is {n}x{m}; a superelement matrix is square"),
            ));
        }
        if n > MAX_DOFS {
            return Err(ReadError::new(
                source,
                Some(line),
                format!("{n} rows, more than the {MAX_DOFS} DOFs a superelement may have"),
            ));
        }
    }
    if text
        .lines()
        .next()
        .is_some_and(|l| l.to_ascii_lowercase().contains("complex"))
    {
        return Err(ReadError::new(
            source,
            Some(1),
            "a complex matrix; superelement matrices are real",
        ));
    }
    let coo = load_coo_from_matrix_market_str::<f64>(text).map_err(|e| {
        ReadError::new(
            source,
            None,
            format!("not a readable real Matrix Market matrix: {e}"),
        )
    })?;
    let mut dense = DMatrix::zeros(coo.nrows(), coo.ncols());
    for (i, j, v) in coo.triplet_iter() {
        dense[(i, j)] += *v;
    }
    Ok(dense)
}

/// The first line after the banner and comments: its number and the first two integers.
fn size_line(text: &str) -> Option<(usize, usize, usize)> {
    let (k, line) = text
        .lines()
        .enumerate()
        .skip(1)
        .find(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('%'))?;
    let mut it = line.split_whitespace().map(|t| t.parse::<usize>().ok());
    let (n, m) = (it.next()??, it.next()??);
    Some((k + 1, n, m))
}
