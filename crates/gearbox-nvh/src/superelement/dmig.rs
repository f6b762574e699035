//! Nastran DMIG cards (direct matrix input at grid points), as the punch file of a superelement
//! reduction writes them (e.g. `KAAX`, `MAAX`, `BAAX` from `PARAM,EXTOUT,DMIGPCH`) or as bulk
//! data: small field (8-character fields), large field (`DMIG*`, 16-character fields, `*`
//! continuations) and free field (commas). A header card (`DMIG NAME 0 IFO TIN ...`) declares
//! each matrix; its column cards give `GJ CJ` and then `Gi Ci Ai` for every entry of that
//! column. Real matrices only (TIN 1 or 2), square (IFO 1) or symmetric (IFO 6, one triangle
//! given). Numbers may use Fortran `D` exponents and Nastran's `1.5-3` short form. No crate
//! reads DMIG; this reader is ours.

use super::{Dof, ReadError, MAX_DOFS};
use nalgebra::DMatrix;
use std::collections::HashMap;

/// One matrix of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Dmig {
    pub name: String,
    /// IFO: 1 square, 6 symmetric.
    pub form: u32,
    /// The line of the header card.
    pub line: usize,
    pub entries: Vec<Entry>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    pub column: Dof,
    pub row: Dof,
    pub value: f64,
    pub line: usize,
}

/// A field's text and the line it is on.
type Field<'a> = (&'a str, usize);

/// Every DMIG matrix of `text`; other cards are skipped.
pub fn read(text: &str, source: &str) -> Result<Vec<Dmig>, ReadError> {
    let mut matrices: Vec<Dmig> = Vec::new();
    for card in cards(text, source)? {
        let name_field = card[0].0.trim_end_matches('*').trim();
        if !name_field.eq_ignore_ascii_case("DMIG") {
            continue;
        }
        parse_card(&card[1..], card[0].1, source, &mut matrices)?;
    }
    Ok(matrices)
}

/// The lines of `text` gathered into cards (a card and its continuations), as fields.
fn cards<'a>(text: &'a str, source: &str) -> Result<Vec<Vec<Field<'a>>>, ReadError> {
    let mut cards: Vec<Vec<Field<'a>>> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let l = raw.trim_end_matches('\r');
        if l.trim().is_empty() || l.starts_with('$') {
            continue;
        }
        let free = l.contains(',');
        if !free && l.contains('\t') {
            return Err(ReadError::new(source, Some(line), "a tab in a fixed-field card: its columns cannot be told apart (use spaces or commas)"));
        }
        let continuation = l.starts_with(['+', '*', ','])
            || (!free && l.get(..8).is_some_and(|h| h.trim().is_empty()));
        let mut fields = if free {
            free_fields(l, line)
        } else {
            fixed_fields(l, line, source)?
        };
        if continuation {
            match cards.last_mut() {
                Some(card) => {
                    fields.remove(0);
                    card.extend(fields);
                }
                None => {
                    return Err(ReadError::new(
                        source,
                        Some(line),
                        "a continuation line before any card",
                    ))
                }
            }
        } else {
            cards.push(fields);
        }
    }
    Ok(cards)
}

/// Fields of a free-field line: the first one is the card name or continuation mark.
fn free_fields(l: &str, line: usize) -> Vec<Field<'_>> {
    l.split(',').map(|f| (f.trim(), line)).collect()
}

/// Fields of a small- or large-field line (large when the name or mark ends in `*`); the
/// first one is the card name or continuation mark.
fn fixed_fields<'a>(l: &'a str, line: usize, source: &str) -> Result<Vec<Field<'a>>, ReadError> {
    if !l.is_ascii() {
        return Err(ReadError::new(
            source,
            Some(line),
            "a fixed-field card with non-ASCII characters",
        ));
    }
    let head = &l[..l.len().min(8)];
    let width = if head.trim_end().ends_with('*') {
        16
    } else {
        8
    };
    let mut fields = vec![(head.trim(), line)];
    let mut at = 8;
    while at < l.len().min(72) {
        let end = (at + width).min(l.len()).min(72);
        fields.push((l[at..end].trim(), line));
        at += width;
    }
    // Blank fields at the end of a short line are there all the same.
    while fields.len() < 1 + 64 / width {
        fields.push(("", line));
    }
    Ok(fields)
}

fn parse_card(
    f: &[Field<'_>],
    line: usize,
    source: &str,
    out: &mut Vec<Dmig>,
) -> Result<(), ReadError> {
    let err = |l: usize, r: String| ReadError::new(source, Some(l), r);
    let get = |i: usize| f.get(i).copied().unwrap_or(("", line));
    let (name, _) = get(0);
    if name.is_empty() {
        return Err(err(line, "a DMIG card without a matrix name".into()));
    }
    if get(1).0 == "0" {
        return header(name, f, line, source, out);
    }
    let Some(m) = out.iter_mut().rev().find(|m| m.name == name) else {
        return Err(err(
            line,
            format!(
                "a column of matrix `{name}` before its header card (`DMIG {name} 0 IFO TIN ...`)"
            ),
        ));
    };
    let column = dof(get(1), get(2), source)?;
    // Fields from the fifth on: `Gi Ci Ai`, blank imaginary parts and padding skipped.
    let mut rest = f.iter().skip(4).copied().filter(|(t, _)| !t.is_empty());
    while let Some(g) = rest.next() {
        let c = rest.next().ok_or_else(|| {
            err(
                g.1,
                format!("grid {} of matrix `{name}` has no component and value", g.0),
            )
        })?;
        let a = rest.next().ok_or_else(|| {
            err(
                c.1,
                format!("the entry at grid {} of matrix `{name}` has no value", g.0),
            )
        })?;
        let row = dof(g, c, source)?;
        let value = real(a.0).ok_or_else(|| {
            err(
                a.1,
                format!("`{}` is not a number (matrix `{name}`, row {row})", a.0),
            )
        })?;
        if !value.is_finite() {
            return Err(err(
                a.1,
                format!("`{}` is not finite (matrix `{name}`, row {row})", a.0),
            ));
        }
        m.entries.push(Entry {
            column,
            row,
            value,
            line: a.1,
        });
    }
    Ok(())
}

fn header(
    name: &str,
    f: &[Field<'_>],
    line: usize,
    source: &str,
    out: &mut Vec<Dmig>,
) -> Result<(), ReadError> {
    let err = |r: String| ReadError::new(source, Some(line), r);
    let int = |i: usize| f.get(i).and_then(|(t, _)| t.parse::<u32>().ok());
    let form =
        int(2).ok_or_else(|| err(format!("matrix `{name}`: the form (IFO) is not an integer")))?;
    let tin =
        int(3).ok_or_else(|| err(format!("matrix `{name}`: the type (TIN) is not an integer")))?;
    match tin {
        1 | 2 => {}
        3 | 4 => {
            return Err(err(format!(
                "matrix `{name}` is complex (TIN {tin}); superelement matrices are real"
            )))
        }
        _ => {
            return Err(err(format!(
                "matrix `{name}`: TIN {tin} is not a matrix type (1-4)"
            )))
        }
    }
    if ![1, 2, 6, 9].contains(&form) {
        return Err(err(format!(
            "matrix `{name}`: IFO {form} is not a matrix form (1, 2, 6, 9)"
        )));
    }
    if out.iter().any(|m| m.name == name) {
        return Err(err(format!("matrix `{name}` is declared twice")));
    }
    out.push(Dmig {
        name: name.into(),
        form,
        line,
        entries: Vec::new(),
    });
    Ok(())
}

/// A grid or scalar point and its component (blank = 0, a scalar point).
fn dof(g: Field<'_>, c: Field<'_>, source: &str) -> Result<Dof, ReadError> {
    let node = g.0.parse::<u64>().map_err(|_| {
        ReadError::new(
            source,
            Some(g.1),
            format!("`{}` is not a grid or scalar point id", g.0),
        )
    })?;
    let component = if c.0.is_empty() {
        Ok(0)
    } else {
        c.0.parse::<u8>()
    };
    match component {
        Ok(component) if component <= 6 => Ok(Dof { node, component }),
        _ => Err(ReadError::new(
            source,
            Some(c.1),
            format!("component `{}` of point {node} is not 0-6", c.0),
        )),
    }
}

/// A Nastran real: `1.5E+3`, `1.5D+3`, `1.5+3`, `-.5-2`, `7.`, `3`.
fn real(t: &str) -> Option<f64> {
    if t.is_empty() || !t.is_ascii() {
        return None;
    }
    let s = t.to_ascii_uppercase().replace('D', "E");
    if let Ok(v) = s.parse::<f64>() {
        return Some(v);
    }
    // The short form: an exponent sign after the mantissa without the `E`.
    let at = s[1..].rfind(['+', '-'])? + 1;
    if s[..at].ends_with('E') {
        return None;
    }
    format!("{}E{}", &s[..at], &s[at..]).parse().ok()
}

impl Dmig {
    /// The matrix over `dofs` (the DOF map's order). Entries at DOFs the map does not list,
    /// repeated entries, and both triangles of a symmetric matrix with different values are
    /// refused with their lines.
    pub fn to_dense(&self, dofs: &[Dof], source: &str) -> Result<DMatrix<f64>, ReadError> {
        if self.form == 2 || self.form == 9 {
            return Err(ReadError::new(source, Some(self.line), format!(
                "matrix `{}` is rectangular (IFO {}); mass, stiffness and damping are square (IFO 1) or symmetric (IFO 6)",
                self.name, self.form
            )));
        }
        let n = dofs.len();
        if n > MAX_DOFS {
            return Err(ReadError::new(
                source,
                None,
                format!("{n} DOFs, more than the {MAX_DOFS} a superelement may have"),
            ));
        }
        let index: HashMap<Dof, usize> = dofs.iter().enumerate().map(|(i, &d)| (d, i)).collect();
        let mut m = DMatrix::zeros(n, n);
        let mut set: HashMap<(usize, usize), (f64, usize)> = HashMap::new();
        for e in &self.entries {
            let at = |d: Dof| {
                index.get(&d).copied().ok_or_else(|| {
                    ReadError::new(
                        source,
                        Some(e.line),
                        format!(
                            "matrix `{}` has an entry at {d}, which the DOF map does not list",
                            self.name
                        ),
                    )
                })
            };
            let (i, j) = (at(e.row)?, at(e.column)?);
            if let Some(&(v, l)) = set.get(&(i, j)) {
                let same = self.form == 6 && v == e.value && i != j;
                if !same {
                    return Err(ReadError::new(source, Some(e.line), format!(
                        "matrix `{}`: the entry at ({}, {}) is given again (first on line {l}{})",
                        self.name, e.row, e.column,
                        if self.form == 6 { ", or as its symmetric counterpart with another value" } else { "" }
                    )));
                }
            }
            set.insert((i, j), (e.value, e.line));
            m[(i, j)] = e.value;
            if self.form == 6 {
                set.insert((j, i), (e.value, e.line));
                m[(j, i)] = e.value;
            }
        }
        Ok(m)
    }

    /// A rectangular matrix (IFO 9 or 2, e.g. an output transformation matrix) with its rows at
    /// `rows` and its columns at `columns`: entries elsewhere and repeated ones are refused with
    /// their lines.
    pub fn to_rectangular(
        &self,
        rows: &[Dof],
        columns: &[Dof],
        source: &str,
    ) -> Result<DMatrix<f64>, ReadError> {
        if self.form != 2 && self.form != 9 {
            return Err(ReadError::new(source, Some(self.line), format!(
                "matrix `{}` is IFO {}; an output transformation matrix is rectangular (IFO 9 or 2)",
                self.name, self.form
            )));
        }
        let ri: HashMap<Dof, usize> = rows.iter().enumerate().map(|(i, &d)| (d, i)).collect();
        let ci: HashMap<Dof, usize> = columns.iter().enumerate().map(|(i, &d)| (d, i)).collect();
        let mut m = DMatrix::zeros(rows.len(), columns.len());
        let mut set: HashMap<(usize, usize), usize> = HashMap::new();
        for e in &self.entries {
            let fail = |what: &str, d: Dof| {
                ReadError::new(
                    source,
                    Some(e.line),
                    format!(
                        "matrix `{}` has an entry at {what} {d}, which its DOF map does not list",
                        self.name
                    ),
                )
            };
            let i = *ri.get(&e.row).ok_or_else(|| fail("output row", e.row))?;
            let j = *ci.get(&e.column).ok_or_else(|| fail("column", e.column))?;
            if let Some(l) = set.insert((i, j), e.line) {
                return Err(ReadError::new(
                    source,
                    Some(e.line),
                    format!(
                        "matrix `{}`: the entry at ({}, {}) is given again (first on line {l})",
                        self.name, e.row, e.column
                    ),
                ));
            }
            m[(i, j)] = e.value;
        }
        Ok(m)
    }
}
