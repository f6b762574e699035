//! CSV form of the excitation descriptor (documented in `docs/excitation.md`):
//!
//! ```text
//! # format = gearbox-nvh-excitation
//! # version = 1
//! # pinion_teeth = 23
//! # gear_teeth = 67
//! # angle.quantity = mesh_phase
//! # angle.zero_at = 0
//! load[kN],angle[deg],te[um],stiffness[N/um]
//! 5,0,1.23,1210
//! ...
//! ```
//!
//! Leading `# key = value` lines set the JSON fields of the same dotted path (values in JSON
//! syntax where they parse as JSON, else as text); other `#` lines are comments. The header
//! names the columns `angle`, `te`, `stiffness` and optionally `load`, each with its unit in
//! brackets (the JSON `angle.unit` and `units.*`). Consecutive rows of equal load form one
//! load level. Every error names the CSV line.

use super::descriptor::{check, Descriptor, DescriptorFile, ExcitationError, Places};
use crate::model::FieldError;
use serde_json::{Map, Value};

const COLUMNS: [&str; 4] = ["load", "angle", "te", "stiffness"];

/// Parse and check CSV text; `source` names it in errors.
pub fn from_csv(text: &str, source: &str) -> Result<Descriptor, ExcitationError> {
    let syntax = |line: usize, reason: String| ExcitationError::Syntax {
        source: source.into(),
        line,
        reason,
    };
    // Spreadsheet exports often start with a byte-order mark; `lines` also drops CR of CRLF.
    let lines: Vec<&str> = text.trim_start_matches('\u{feff}').lines().collect();
    let header_at = lines
        .iter()
        .position(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .ok_or_else(|| {
            syntax(
                lines.len(),
                "no header line (expected e.g. `angle[deg],te[um],stiffness[N/um]`)".into(),
            )
        })?;
    let mut places = CsvPlaces::default();
    let mut root = Map::new();
    for (i, l) in lines[..header_at].iter().enumerate() {
        meta_line(&mut root, &mut places, l, i + 1).map_err(|r| syntax(i + 1, r))?;
    }
    let header_line = header_at + 1;
    places.header = header_line;
    let body = lines[header_at..].join("\n");
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .delimiter(delimiter(lines[header_at]))
        .from_reader(body.as_bytes());
    let header = rdr
        .headers()
        .map_err(|e| syntax(header_line, e.to_string()))?
        .clone();
    let cols = columns(&header).map_err(|r| syntax(header_line, r))?;
    for (name, unit) in &cols.units {
        let path = if *name == "angle" {
            "angle.unit".to_string()
        } else {
            format!("units.{name}")
        };
        set_path(&mut root, &path, Value::String(unit.clone()))
            .map_err(|r| syntax(header_line, r))?;
    }
    let levels = rows(&mut rdr, &cols, header_at, &mut places, source)?;
    root.insert("levels".into(), Value::Array(levels));
    let file: DescriptorFile =
        serde_path_to_error::deserialize(Value::Object(root)).map_err(|e| {
            let path = e.path().to_string();
            ExcitationError::invalid(
                source,
                vec![FieldError::new(places.field(&path), e.inner().to_string())],
            )
        })?;
    check(&file, &places).map_err(|errors| ExcitationError::invalid(source, errors))
}

/// Comma, or the semicolon or tab of a header that has no comma (European spreadsheet exports;
/// their numbers must still use a decimal point, or the row is refused as not a number).
fn delimiter(header: &str) -> u8 {
    if header.contains(',') {
        b','
    } else if header.contains(';') {
        b';'
    } else if header.contains('\t') {
        b'\t'
    } else {
        b','
    }
}

/// Column index of each known name and the declared units.
struct Columns {
    index: [Option<usize>; 4],
    units: Vec<(&'static str, String)>,
}

fn columns(header: &csv::StringRecord) -> Result<Columns, String> {
    let mut index = [None; 4];
    let mut units = Vec::new();
    for (i, h) in header.iter().enumerate() {
        let (name, unit) = match (h.find('['), h.strip_suffix(']')) {
            (Some(b), Some(rest)) => (h[..b].trim(), rest[b + 1..].trim().to_string()),
            _ => {
                return Err(format!(
                    "column `{h}` has no unit: write it as name[unit], e.g. te[um]"
                ))
            }
        };
        let Some(c) = COLUMNS.iter().position(|n| *n == name) else {
            return Err(format!(
                "unknown column `{name}` (expected {})",
                COLUMNS.join(", ")
            ));
        };
        if index[c].replace(i).is_some() {
            return Err(format!("column `{name}` appears twice"));
        }
        units.push((COLUMNS[c], unit));
    }
    for c in 1..4 {
        if index[c].is_none() {
            return Err(format!("missing column `{}[unit]`", COLUMNS[c]));
        }
    }
    Ok(Columns { index, units })
}

fn rows(
    rdr: &mut csv::Reader<&[u8]>,
    cols: &Columns,
    offset: usize,
    places: &mut CsvPlaces,
    source: &str,
) -> Result<Vec<Value>, ExcitationError> {
    let mut levels: Vec<(f64, [Vec<f64>; 3])> = Vec::new();
    let mut errors = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line() as usize + offset);
            ExcitationError::Syntax {
                source: source.into(),
                line,
                reason: e.to_string(),
            }
        })?;
        let line = rec.position().map_or(0, |p| p.line() as usize + offset);
        let mut v = [0.0; 4];
        for (c, name) in COLUMNS.iter().enumerate() {
            let Some(i) = cols.index[c] else { continue };
            match rec.get(i).unwrap_or("").parse::<f64>() {
                Ok(x) if x.is_finite() => v[c] = x,
                Ok(x) => errors.push(FieldError::new(
                    format!("line {line}, column {name}"),
                    format!("{x} is not a finite number"),
                )),
                Err(_) => errors.push(FieldError::new(
                    format!("line {line}, column {name}"),
                    format!("`{}` is not a number", rec.get(i).unwrap_or("")),
                )),
            }
        }
        let same = levels
            .last()
            .is_some_and(|(l, _)| l.to_bits() == v[0].to_bits());
        if !same {
            levels.push((v[0], [Vec::new(), Vec::new(), Vec::new()]));
            places.rows.push(Vec::new());
        }
        let level = levels.last_mut().expect("pushed above");
        for c in 0..3 {
            level.1[c].push(v[c + 1]);
        }
        places.rows.last_mut().expect("pushed above").push(line);
    }
    if !errors.is_empty() {
        return Err(ExcitationError::invalid(source, errors));
    }
    Ok(levels
        .into_iter()
        .map(|(load, [a, t, k])| serde_json::json!({"load": load, "angle": a, "te": t, "stiffness": k}))
        .collect())
}

fn meta_line(
    root: &mut Map<String, Value>,
    places: &mut CsvPlaces,
    line: &str,
    number: usize,
) -> Result<(), String> {
    let body = line.trim_start().trim_start_matches('#').trim();
    let Some((key, value)) = body.split_once('=') else {
        return Ok(());
    };
    let (key, value) = (key.trim(), value.trim());
    if key.is_empty() || key.contains(char::is_whitespace) {
        return Ok(());
    }
    let v =
        serde_json::from_str::<Value>(value).unwrap_or_else(|_| Value::String(value.to_string()));
    set_path(root, key, v)?;
    places.meta.push((key.to_string(), number));
    Ok(())
}

fn set_path(root: &mut Map<String, Value>, path: &str, v: Value) -> Result<(), String> {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts.pop().unwrap_or(path);
    let mut node = root;
    for p in parts {
        let entry = node
            .entry(p.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
        node = entry
            .as_object_mut()
            .ok_or_else(|| format!("`{p}` is set both as a value and as a group"))?;
    }
    if node.insert(last.to_string(), v).is_some() {
        return Err(format!("`{path}` is set twice"));
    }
    Ok(())
}

#[derive(Default)]
struct CsvPlaces {
    header: usize,
    /// (dotted key, line) of every metadata line.
    meta: Vec<(String, usize)>,
    /// CSV line of every sample, per level.
    rows: Vec<Vec<usize>>,
}

impl Places for CsvPlaces {
    fn field(&self, path: &str) -> String {
        if path.starts_with("units.") || path == "angle.unit" {
            return format!("line {} (header, {path})", self.header);
        }
        if let Some(rest) = path.strip_prefix("levels[") {
            let level: usize = rest
                .split(']')
                .next()
                .and_then(|s| s.parse().ok())
                .unwrap_or(0);
            let line = self
                .rows
                .get(level)
                .and_then(|r| r.first())
                .copied()
                .unwrap_or(self.header);
            return format!("line {line} (load level {level})");
        }
        let hit = self
            .meta
            .iter()
            .filter(|(k, _)| {
                path == k
                    || path.starts_with(&format!("{k}."))
                    || path.starts_with(&format!("{k}["))
            })
            .max_by_key(|(k, _)| k.len());
        match hit {
            Some((_, line)) => format!("line {line} (`# {path}`)"),
            None => format!("metadata `# {path} = ...` (before line {})", self.header),
        }
    }

    fn row(&self, level: usize, row: usize, column: &str) -> String {
        let line = self
            .rows
            .get(level)
            .and_then(|r| r.get(row))
            .copied()
            .unwrap_or(self.header);
        format!("line {line}, column {column}")
    }
}
