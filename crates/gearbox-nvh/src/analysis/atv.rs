//! Acoustic transfer vectors (ATV) from an external BEM/FEM acoustic solver: per receiver, the
//! complex pressure per unit normal velocity of each radiating patch at the solver's
//! frequencies. The receiver pressure of a harmonic response is `p = sum_j ATV_j(f) v_j` over
//! the patches' normal velocities, with the vectors interpolated in frequency: magnitude and
//! unwrapped phase linearly (a propagation delay, a phase linear in frequency, and a radiation
//! magnitude growing with frequency are then interpolated exactly). Frequencies outside the
//! table are refused, never extrapolated.

use super::acoustics::patch_velocities;
use super::harmonic::CVector;
use crate::model::format::{Acoustics, TransferVectors};
use crate::model::{FieldError, ModelFile, Structure};
use crate::superelement::ReadError;
use num_complex::Complex64;
use std::f64::consts::PI;
use std::path::Path;

/// A table of transfer vectors: ascending frequencies and, per frequency, one value per patch
/// (in the order of `acoustics.patches`).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub frequencies_hz: Vec<f64>,
    pub values: Vec<Vec<Complex64>>,
}

/// At most this many frequencies x patches values.
const MAX_VALUES: usize = 10_000_000;

impl Table {
    /// The covered range, Hz.
    pub fn range(&self) -> (f64, f64) {
        (
            self.frequencies_hz[0],
            self.frequencies_hz[self.frequencies_hz.len() - 1],
        )
    }

    /// The vector of patch `j` at `f_hz`; `None` outside the table's range.
    pub fn at(&self, j: usize, f_hz: f64) -> Option<Complex64> {
        let f = &self.frequencies_hz;
        let (lo, hi) = self.range();
        if !(lo..=hi).contains(&f_hz) {
            return None;
        }
        let k = f.partition_point(|&x| x <= f_hz).clamp(1, f.len() - 1) - 1;
        if f.len() == 1 {
            return Some(self.values[0][j]);
        }
        let (a, b) = (self.values[k][j], self.values[k + 1][j]);
        let s = (f_hz - f[k]) / (f[k + 1] - f[k]);
        let mag = a.norm() + s * (b.norm() - a.norm());
        // The phase step taken the short way round.
        let mut step = b.arg() - a.arg();
        step -= 2.0 * PI * (step / (2.0 * PI)).round();
        Some(Complex64::from_polar(mag, a.arg() + s * step))
    }
}

/// Read every `acoustics.transfer_vectors[]` file (relative to `dir`) into its table.
pub fn resolve(spec: &mut ModelFile, dir: Option<&Path>) -> Vec<FieldError> {
    let Some(a) = spec.acoustics.as_mut() else {
        return Vec::new();
    };
    let patches: Vec<String> = a.patches.iter().map(|p| p.name.clone()).collect();
    let mut errors = Vec::new();
    for (i, tv) in a.transfer_vectors.iter_mut().enumerate() {
        if tv.table.is_some() {
            continue;
        }
        let path = format!("acoustics.transfer_vectors[{i}]");
        match load(tv, &patches, dir) {
            Ok(t) => tv.table = Some(t),
            Err((field, reason)) => errors.push(FieldError::new(format!("{path}.{field}"), reason)),
        }
    }
    errors
}

fn load(
    tv: &TransferVectors,
    patches: &[String],
    dir: Option<&Path>,
) -> Result<Table, (&'static str, String)> {
    if patches.is_empty() {
        return Err((
            "file",
            "transfer vectors need the radiating patches (`acoustics.patches`) they act on".into(),
        ));
    }
    let path = match dir {
        Some(d) => d.join(&tv.file),
        None => Path::new(&tv.file).to_path_buf(),
    };
    let text =
        crate::files::read_matrix_text(&path).map_err(|e| ("file", format!("{}: {e}", tv.file)))?;
    let is_mtx = text.trim_start().starts_with("%%MatrixMarket");
    let table = if is_mtx {
        let f = tv.frequencies_hz.as_ref().ok_or((
            "frequencies_hz",
            format!(
                "{} is a Matrix Market file: its rows' frequencies are needed",
                tv.file
            ),
        ))?;
        read_mtx(&text, &tv.file, f, patches.len()).map_err(|e| ("file", e.to_string()))?
    } else {
        if tv.frequencies_hz.is_some() {
            return Err((
                "frequencies_hz",
                format!("{} is a CSV: its frequencies are in its rows", tv.file),
            ));
        }
        read_csv(&text, &tv.file, patches).map_err(|e| ("file", e.to_string()))?
    };
    check_frequencies(&table.frequencies_hz).map_err(|r| {
        let field = if is_mtx { "frequencies_hz" } else { "file" };
        (field, format!("{}: {r}", tv.file))
    })?;
    Ok(table)
}

fn check_frequencies(f: &[f64]) -> Result<(), String> {
    if f.is_empty() {
        return Err("no frequencies".into());
    }
    if let Some(x) = f.iter().find(|x| !x.is_finite() || **x < 0.0) {
        return Err(format!("frequency {x} Hz is not a frequency"));
    }
    for w in f.windows(2) {
        if w[1] <= w[0] {
            return Err(format!(
                "the frequencies must ascend strictly ({} Hz after {} Hz)",
                w[1], w[0]
            ));
        }
    }
    Ok(())
}

/// `frequency_hz,patch,re,im`, a header line first; every frequency lists every patch once.
fn read_csv(text: &str, source: &str, patches: &[String]) -> Result<Table, ReadError> {
    let err = |line: usize, r: String| ReadError::new(source, Some(line), r);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let header: Vec<String> = match lines.next() {
        Some((_, l)) => l
            .split(',')
            .map(|c| c.trim().to_ascii_lowercase())
            .collect(),
        None => return Err(ReadError::new(source, None, "the file is empty")),
    };
    if header != ["frequency_hz", "patch", "re", "im"] {
        return Err(err(
            1,
            format!(
                "the header must be `frequency_hz,patch,re,im`, got `{}`",
                header.join(",")
            ),
        ));
    }
    let mut frequencies: Vec<f64> = Vec::new();
    let mut values: Vec<Vec<Option<Complex64>>> = Vec::new();
    for (k, l) in lines {
        let line = k + 1;
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() != 4 {
            return Err(err(line, format!("{} fields, 4 expected", cells.len())));
        }
        let num = |s: &str, what: &str| -> Result<f64, ReadError> {
            let v: f64 = s
                .parse()
                .map_err(|_| err(line, format!("{what} `{s}` is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(line, format!("{what} `{s}` is not finite")))
            }
        };
        let f = num(cells[0], "frequency")?;
        let j = patches.iter().position(|p| p == cells[1]).ok_or_else(|| {
            err(
                line,
                format!(
                    "`{}` is not a patch of `acoustics.patches` ({})",
                    cells[1],
                    patches.join(", ")
                ),
            )
        })?;
        let z = Complex64::new(num(cells[2], "re")?, num(cells[3], "im")?);
        if frequencies.last() != Some(&f) {
            if frequencies.len() * patches.len() >= MAX_VALUES {
                return Err(err(line, format!("more than {MAX_VALUES} values")));
            }
            frequencies.push(f);
            values.push(vec![None; patches.len()]);
        }
        let row = values.last_mut().expect("pushed above");
        if row[j].is_some() {
            return Err(err(
                line,
                format!("patch `{}` is given twice at {f} Hz", cells[1]),
            ));
        }
        row[j] = Some(z);
    }
    let mut out = Vec::with_capacity(values.len());
    for (f, row) in frequencies.iter().zip(values) {
        let missing: Vec<&str> = row
            .iter()
            .zip(patches)
            .filter(|(v, _)| v.is_none())
            .map(|(_, p)| p.as_str())
            .collect();
        if !missing.is_empty() {
            return Err(ReadError::new(
                source,
                None,
                format!("at {f} Hz patch(es) {} are missing (each frequency's rows must follow each other and list every patch)", missing.join(", ")),
            ));
        }
        out.push(row.into_iter().map(|v| v.expect("checked")).collect());
    }
    Ok(Table {
        frequencies_hz: frequencies,
        values: out,
    })
}

/// `%%MatrixMarket matrix array complex general`: rows x columns, then column-major `re im`.
fn read_mtx(text: &str, source: &str, f: &[f64], patches: usize) -> Result<Table, ReadError> {
    let err = |line: usize, r: String| ReadError::new(source, Some(line), r);
    let mut lines = text.lines().enumerate();
    let (_, banner) = lines
        .next()
        .ok_or_else(|| ReadError::new(source, None, "empty"))?;
    let words: Vec<String> = banner
        .split_whitespace()
        .map(str::to_ascii_lowercase)
        .collect();
    if words.get(1..5)
        != Some(
            &[
                "matrix".into(),
                "array".into(),
                "complex".into(),
                "general".into(),
            ][..],
        )
    {
        return Err(err(
            1,
            format!("transfer vectors are a `matrix array complex general`, got `{banner}`"),
        ));
    }
    let mut data = lines.filter(|(_, l)| !l.trim_start().starts_with('%') && !l.trim().is_empty());
    let (k, size) = data
        .next()
        .ok_or_else(|| ReadError::new(source, None, "no size line"))?;
    let dims: Vec<usize> = size
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    if dims.len() != 2 {
        return Err(err(
            k + 1,
            format!("the size line must be `rows columns`, got `{size}`"),
        ));
    }
    let (rows, cols) = (dims[0], dims[1]);
    if rows != f.len() || cols != patches {
        return Err(err(k + 1, format!("{rows} x {cols}; it must be {} x {patches} (one row per frequency of `frequencies_hz`, one column per patch)", f.len())));
    }
    if rows.saturating_mul(cols) > MAX_VALUES {
        return Err(err(k + 1, format!("more than {MAX_VALUES} values")));
    }
    let mut values = vec![vec![Complex64::new(0.0, 0.0); cols]; rows];
    let mut count = 0;
    for (k, l) in data {
        let parts: Vec<&str> = l.split_whitespace().collect();
        let parsed: Vec<f64> = parts.iter().filter_map(|x| x.parse().ok()).collect();
        if parts.len() != 2 || parsed.len() != 2 || parsed.iter().any(|x| !x.is_finite()) {
            return Err(err(k + 1, format!("`{l}` is not a finite `re im` pair")));
        }
        if count == rows * cols {
            return Err(err(k + 1, "more values than the size line declares".into()));
        }
        values[count % rows][count / rows] = Complex64::new(parsed[0], parsed[1]);
        count += 1;
    }
    if count != rows * cols {
        return Err(ReadError::new(
            source,
            None,
            format!("{count} values, {} declared", rows * cols),
        ));
    }
    Ok(Table {
        frequencies_hz: f.to_vec(),
        values,
    })
}

/// Complex peak pressure at each transfer-vector receiver for the harmonic response `q` at
/// `omega`; an error naming the file and its range when `omega` lies outside a table.
pub fn receiver_pressures(
    spec: &ModelFile,
    s: &Structure,
    q: &CVector,
    omega: f64,
) -> Result<Vec<Complex64>, String> {
    let Some(a) = spec.acoustics.as_ref() else {
        return Ok(Vec::new());
    };
    let v = patch_velocities(spec, s, q, omega);
    let f_hz = omega / (2.0 * PI);
    a.transfer_vectors
        .iter()
        .map(|tv| {
            let t = table(tv)?;
            (0..v.len())
                .map(|j| {
                    t.at(j, f_hz)
                        .map(|h| h * v[j])
                        .ok_or_else(|| outside(tv, t, f_hz, f_hz))
                })
                .sum()
        })
        .collect()
}

/// Whether every table covers `[f_lo, f_hi]` Hz; the first that does not, as an error.
pub fn check_range(a: &Acoustics, f_lo: f64, f_hi: f64) -> Result<(), String> {
    for tv in &a.transfer_vectors {
        let t = table(tv)?;
        let (lo, hi) = t.range();
        if f_lo < lo || f_hi > hi {
            return Err(outside(tv, t, f_lo, f_hi));
        }
    }
    Ok(())
}

fn table(tv: &TransferVectors) -> Result<&Table, String> {
    tv.table.as_ref().ok_or_else(|| {
        format!(
            "the transfer vectors {} of `{}` are not loaded",
            tv.file, tv.name
        )
    })
}

fn outside(tv: &TransferVectors, t: &Table, f_lo: f64, f_hi: f64) -> String {
    let (lo, hi) = t.range();
    format!(
        "the transfer vectors of `{}` ({}) cover {lo} to {hi} Hz; {} needs {f_lo:.1} to {f_hi:.1} Hz (they are not extrapolated)",
        tv.name, tv.file, if f_lo == f_hi { "the response" } else { "the request" }
    )
}
