//! Matrix Market files (`.mtx`): real matrices, `coordinate` or `array`, `general` or
//! `symmetric` (one triangle stored), as FE codes and SciPy (`scipy.io.mmwrite`) write them. The
//! parsing is nalgebra-sparse's reader (the NIST format description); duplicate coordinate
//! entries are summed, as in an assembly.

use super::{ReadError, MAX_DOFS};
use nalgebra::DMatrix;
use nalgebra_sparse::io::load_coo_from_matrix_market_str;

/// The square matrix of a Matrix Market text, dense.
pub fn read(text: &str, source: &str) -> Result<DMatrix<f64>, ReadError> {
    read_shaped(text, source, true)
}

/// A real matrix of any shape (an output transformation matrix: output rows by DOF columns),
/// dense; each side within `MAX_DOFS`.
pub fn read_rectangular(text: &str, source: &str) -> Result<DMatrix<f64>, ReadError> {
    read_shaped(text, source, false)
}

fn read_shaped(text: &str, source: &str, square: bool) -> Result<DMatrix<f64>, ReadError> {
    prescan(text, source, square)?;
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

/// What is checked before the reader sees the text, with the line to blame: a real matrix, a
/// size line of integers describing a square matrix within `MAX_DOFS`, no more entries claimed
/// than there are lines, and coordinate indices within the size. (The reader would allocate what
/// a header claims, and it panics on an index too large for an integer.)
fn prescan(text: &str, source: &str, square: bool) -> Result<(), ReadError> {
    let err = |line: usize, r: String| Err(ReadError::new(source, Some(line), r));
    let banner = text.lines().next().unwrap_or("").to_ascii_lowercase();
    if banner.contains("complex") {
        return err(1, "a complex matrix; superelement matrices are real".into());
    }
    let coordinate = banner.contains("coordinate");
    let mut data = text
        .lines()
        .enumerate()
        .skip(1)
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('%'))
        .map(|(k, l)| (k + 1, l));
    let Some((line, size)) = data.next() else {
        return Ok(());
    };
    let numbers: Option<Vec<usize>> = size.split_whitespace().map(|t| t.parse().ok()).collect();
    let Some(numbers) = numbers.filter(|v| v.len() >= 2) else {
        return err(
            line,
            format!(
                "the size line `{}` is not two or three non-negative integers",
                size.trim()
            ),
        );
    };
    let (n, m) = (numbers[0], numbers[1]);
    if square && n != m {
        return err(
            line,
            format!("the matrix is {n}x{m}; a superelement matrix is square"),
        );
    }
    if n.max(m) > MAX_DOFS {
        return err(
            line,
            format!("{n}x{m}: more than the {MAX_DOFS} DOFs a superelement may have"),
        );
    }
    if !coordinate {
        return Ok(());
    }
    let lines: Vec<(usize, &str)> = data.collect();
    if numbers.get(2).is_some_and(|&nnz| nnz > lines.len()) {
        return err(
            line,
            format!(
                "{} entries claimed, the file has {} lines of data",
                numbers[2],
                lines.len()
            ),
        );
    }
    for (line, l) in lines {
        let mut t = l.split_whitespace();
        for (what, size) in [("row", n), ("column", m)] {
            let tok = t.next().unwrap_or("");
            match tok.parse::<usize>() {
                Ok(k) if (1..=size).contains(&k) => {}
                _ => {
                    return err(
                        line,
                        format!("{what} index `{tok}` is not within 1..{size}"),
                    )
                }
            }
        }
    }
    Ok(())
}
