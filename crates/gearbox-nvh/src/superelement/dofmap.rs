//! The DOF map of a superelement: which grid point and component (or scalar point) each row and
//! column of its matrices belongs to, in order. CSV with the header `node,component` and one
//! line per DOF; component 1-6 at a grid point, 0 at a scalar point (a modal coordinate).

use super::{Dof, ReadError, MAX_DOFS};
use std::collections::HashSet;

pub fn read(text: &str, source: &str) -> Result<Vec<Dof>, ReadError> {
    let mut rows = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let header = rows
        .headers()
        .map_err(|e| ReadError::new(source, Some(1), e.to_string()))?
        .clone();
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(ni), Some(ci)) = (col("node"), col("component")) else {
        return Err(ReadError::new(
            source,
            Some(1),
            format!(
                "the header must name the columns `node` and `component`, it is `{}`",
                header.iter().collect::<Vec<_>>().join(",")
            ),
        ));
    };
    let mut dofs = Vec::new();
    let mut seen = HashSet::new();
    for rec in rows.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            ReadError::new(source, line, e.to_string())
        })?;
        let line = rec.position().map(|p| p.line() as usize);
        let field = |i: usize, what: &str| {
            rec.get(i)
                .ok_or_else(|| ReadError::new(source, line, format!("no {what}")))
        };
        let node: u64 = field(ni, "node")?.parse().map_err(|_| {
            ReadError::new(
                source,
                line,
                format!("node `{}` is not a non-negative integer id", &rec[ni]),
            )
        })?;
        let component: u8 = match field(ci, "component")?.parse() {
            Ok(c) if c <= 6 => c,
            _ => {
                return Err(ReadError::new(
                    source,
                    line,
                    format!("component `{}` is not 0 (scalar point) or 1-6", &rec[ci]),
                ))
            }
        };
        let dof = Dof { node, component };
        if !seen.insert(dof) {
            return Err(ReadError::new(
                source,
                line,
                format!("{dof} is listed twice"),
            ));
        }
        if dofs.len() == MAX_DOFS {
            return Err(ReadError::new(
                source,
                line,
                format!("more than the {MAX_DOFS} DOFs a superelement may have"),
            ));
        }
        dofs.push(dof);
    }
    if dofs.is_empty() {
        return Err(ReadError::new(source, None, "lists no DOF"));
    }
    Ok(dofs)
}
