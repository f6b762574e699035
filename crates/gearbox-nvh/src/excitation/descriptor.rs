//! The excitation descriptor: what an LTCA tool or measurement processing hands to the system
//! model. JSON form here, CSV form in [`super::csv`]; both deserialize into [`DescriptorFile`]
//! and pass the same checks, which convert everything to SI and radians ([`Descriptor`]).
//!
//! The format is documented in `docs/excitation.md`. Checks, each naming the field (JSON) or
//! the line (CSV): known format and version, known units, finite numbers, at least 4 samples
//! per level, strictly increasing angles, one complete period (see [`END_TOLERANCE`] for the
//! end-point rule), positive stiffness, strictly increasing load levels, tooth-error counts
//! equal to the tooth counts, contact ratio >= 1, non-negative damping and runout.

use super::spline::gt;
use super::table::{MeshLevel, MeshTable};
use super::tooth::ToothIndexed;
use crate::model::FieldError;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::fmt;

pub const FORMAT: &str = "gearbox-nvh-excitation";
pub const VERSION: u32 = 1;

/// End-point rule of a closed table (last angle = first angle + one period): if the values at
/// the two ends differ by at most this fraction of the column's peak-to-peak, both are replaced
/// by their mean (continuity enforced, a warning recorded); above it the table is refused.
pub const END_TOLERANCE: f64 = 0.02;

/// Angles spanning one period to within this fraction of it make a closed table.
const CLOSED_TOLERANCE: f64 = 1e-6;

/// An open table (no repeated closing point) may leave a wrap gap of at most this many times
/// its largest sample spacing; a larger gap is an incomplete period.
const WRAP_GAP_FACTOR: f64 = 1.5;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DescriptorFile {
    /// Always `gearbox-nvh-excitation`.
    pub format: String,
    /// Always 1.
    pub version: u32,
    #[serde(default)]
    pub label: String,
    /// True for data that no tool or test rig produced (the shipped sample).
    #[serde(default)]
    pub synthetic: bool,
    /// Which tool, rig or script produced the data.
    #[serde(default)]
    pub source: String,
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    pub angle: AngleSpec,
    pub units: Units,
    /// `unloaded` (geometric TE, the model's `e`) or `loaded` (LTCA loaded TE at each level's
    /// load, converted by `e = te - load / k_m`).
    #[serde(default = "unloaded")]
    pub te_kind: String,
    /// One mesh cycle per load level, levels in increasing load.
    pub levels: Vec<LevelFile>,
    pub mesh_damping: Option<Quantity>,
    pub contact_ratio: Option<f64>,
    pub tooth: Option<ToothFile>,
}

fn unloaded() -> String {
    "unloaded".into()
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AngleSpec {
    /// `mesh_phase` (one cycle = 2*pi rad) or `pinion_rotation` (one cycle = 2*pi/z_p rad).
    pub quantity: String,
    /// `rad`, `deg` or `cycle` (fraction of the mesh cycle).
    pub unit: String,
    /// Value of the angle at which the model's mesh phase `phi = z_p * theta_p` is zero.
    #[serde(default)]
    pub zero_at: f64,
    /// In words: what happens at `zero_at` (e.g. "tooth pair 0 at the pitch point").
    #[serde(default)]
    pub phase_reference: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Units {
    /// Length of TE, tooth errors and runout: `m`, `mm`, `um`, `nm`.
    pub te: String,
    /// `N/m`, `N/mm`, `N/um`.
    pub stiffness: String,
    /// `N` or `kN`.
    #[serde(default = "newton")]
    pub load: String,
}

fn newton() -> String {
    "N".into()
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelFile {
    /// Mesh load along the line of action at which the level was computed.
    #[serde(default)]
    pub load: f64,
    pub angle: Vec<f64>,
    pub te: Vec<f64>,
    pub stiffness: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quantity {
    pub value: f64,
    /// Mesh damping: `N s/m`, `N s/mm`.
    pub unit: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToothFile {
    /// One error per pinion tooth (length unit `units.te`), or empty.
    #[serde(default)]
    pub pinion_errors: Vec<f64>,
    #[serde(default)]
    pub gear_errors: Vec<f64>,
    pub pinion_runout: Option<Runout>,
    pub gear_runout: Option<Runout>,
    /// Unit of the runout phases: `rad` or `deg`.
    #[serde(default = "rad")]
    pub phase_unit: String,
}

fn rad() -> String {
    "rad".into()
}

impl Default for ToothFile {
    fn default() -> Self {
        ToothFile {
            pinion_errors: Vec::new(),
            gear_errors: Vec::new(),
            pinion_runout: None,
            gear_runout: None,
            phase_unit: rad(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Runout {
    /// Line-of-action amplitude (eccentricity), length unit `units.te`.
    pub amplitude: f64,
    pub phase: f64,
}

/// A checked descriptor in SI units, angles as the model's mesh phase in rad.
#[derive(Debug, Clone, PartialEq)]
pub struct Descriptor {
    pub label: String,
    pub synthetic: bool,
    pub source: String,
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    pub phase_reference: String,
    pub levels: Vec<Level>,
    /// N s/m
    pub mesh_damping: Option<f64>,
    pub contact_ratio: Option<f64>,
    /// m, one per tooth or empty.
    pub pinion_errors: Vec<f64>,
    pub gear_errors: Vec<f64>,
    /// (amplitude m, phase rad)
    pub pinion_runout: (f64, f64),
    pub gear_runout: (f64, f64),
    /// What the loader changed (end-point averaging), with the place.
    pub warnings: Vec<String>,
}

/// One load level: knots in the mesh phase (rad, no repeated closing point).
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// N
    pub load: f64,
    pub phi: Vec<f64>,
    /// Unloaded TE `e`, m (already converted when the file held loaded TE).
    pub te: Vec<f64>,
    /// N/m
    pub stiffness: Vec<f64>,
}

impl Descriptor {
    /// The load-dependent spline map for the solver.
    pub fn table(&self) -> MeshTable {
        let levels = self
            .levels
            .iter()
            .map(|l| MeshLevel::new(l.load, &l.phi, &l.te, &l.stiffness))
            .collect::<Result<Vec<_>, _>>()
            .expect("checked levels have increasing knots within one period");
        MeshTable::new(levels).expect("checked levels are sorted")
    }

    pub fn tooth_indexed(&self) -> ToothIndexed {
        ToothIndexed::new(
            &self.pinion_errors,
            &self.gear_errors,
            self.pinion_runout,
            self.gear_runout,
        )
        .expect("checked tooth errors have one value per tooth")
    }

    /// Parse and check JSON text; `source` names it in errors.
    pub fn from_json(text: &str, source: &str) -> Result<Descriptor, ExcitationError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let file: DescriptorFile = serde_path_to_error::deserialize(de).map_err(|e| {
            let inner = e.inner();
            if inner.classify() == serde_json::error::Category::Data {
                ExcitationError::invalid(
                    source,
                    vec![FieldError::new(
                        e.path().to_string(),
                        strip_position(&inner.to_string()),
                    )],
                )
            } else {
                ExcitationError::Syntax {
                    source: source.into(),
                    line: inner.line(),
                    reason: strip_position(&inner.to_string()),
                }
            }
        })?;
        check(&file, &JsonPlaces).map_err(|errors| ExcitationError::invalid(source, errors))
    }

    /// Read a `.json` or `.csv` descriptor.
    pub fn load(path: &std::path::Path) -> Result<Descriptor, ExcitationError> {
        let source = path.display().to_string();
        let text = crate::files::read_text(path).map_err(|reason| ExcitationError::Io {
            source: source.clone(),
            reason,
        })?;
        match path.extension().and_then(|e| e.to_str()) {
            Some(ext) if ext.eq_ignore_ascii_case("csv") => super::csv::from_csv(&text, &source),
            _ => Descriptor::from_json(&text, &source),
        }
    }
}

fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum ExcitationError {
    Io {
        source: String,
        reason: String,
    },
    /// Not JSON, or a CSV whose structure is broken (wrong column count, bad header).
    Syntax {
        source: String,
        line: usize,
        reason: String,
    },
    /// Every problem found, each at its field path or CSV line.
    Invalid {
        source: String,
        errors: Vec<FieldError>,
    },
}

impl ExcitationError {
    pub(crate) fn invalid(source: &str, errors: Vec<FieldError>) -> ExcitationError {
        ExcitationError::Invalid {
            source: source.into(),
            errors,
        }
    }
}

impl fmt::Display for ExcitationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExcitationError::Io { source, reason } => write!(
                f,
                "excitation descriptor `{source}`: cannot be read: {reason}"
            ),
            ExcitationError::Syntax {
                source,
                line,
                reason,
            } => {
                write!(f, "excitation descriptor `{source}`: line {line}: {reason}")
            }
            ExcitationError::Invalid { source, errors } => {
                write!(
                    f,
                    "excitation descriptor `{source}`: {} problem(s)",
                    errors.len()
                )?;
                for e in errors {
                    write!(f, "\n  {e}")?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for ExcitationError {}

/// How a place in the file is named: a JSON field path or a CSV line.
pub(crate) trait Places {
    fn field(&self, path: &str) -> String;
    /// Sample `row` of `levels[level]`, column `column` (`angle`, `te`, `stiffness`, `load`).
    fn row(&self, level: usize, row: usize, column: &str) -> String;
}

struct JsonPlaces;

impl Places for JsonPlaces {
    fn field(&self, path: &str) -> String {
        path.into()
    }
    fn row(&self, level: usize, row: usize, column: &str) -> String {
        if column == "load" {
            format!("levels[{level}].load")
        } else {
            format!("levels[{level}].{column}[{row}]")
        }
    }
}

/// Every check; on success the SI descriptor with its warnings.
pub(crate) fn check(f: &DescriptorFile, at: &dyn Places) -> Result<Descriptor, Vec<FieldError>> {
    let mut err = Vec::new();
    check_header(&mut err, at, f);
    let scales = scales(&mut err, at, f);
    let mut warnings = Vec::new();
    let mut levels = Vec::new();
    if let Some(sc) = &scales {
        if f.levels.is_empty() {
            err.push(FieldError::new(
                at.field("levels"),
                "no load level: at least one mesh cycle is needed",
            ));
        }
        for (l, lf) in f.levels.iter().enumerate() {
            levels.extend(check_level(&mut err, &mut warnings, at, l, lf, sc));
        }
        check_load_order(&mut err, at, &f.levels);
    }
    let mesh_damping = f
        .mesh_damping
        .as_ref()
        .and_then(|d| damping(&mut err, at, d));
    let tooth = f.tooth.clone().unwrap_or_default();
    let length = scales.as_ref().map_or(1.0, |s| s.length);
    let teeth = check_tooth(&mut err, at, &tooth, f, length);
    if !err.is_empty() {
        return Err(err);
    }
    Ok(Descriptor {
        label: f.label.clone(),
        synthetic: f.synthetic,
        source: f.source.clone(),
        pinion_teeth: f.pinion_teeth,
        gear_teeth: f.gear_teeth,
        phase_reference: f.angle.phase_reference.clone(),
        levels,
        mesh_damping,
        contact_ratio: f.contact_ratio,
        pinion_errors: teeth.0,
        gear_errors: teeth.1,
        pinion_runout: teeth.2,
        gear_runout: teeth.3,
        warnings,
    })
}

/// Format, version, tooth counts, contact ratio.
fn check_header(err: &mut Vec<FieldError>, at: &dyn Places, f: &DescriptorFile) {
    if f.format != FORMAT {
        err.push(FieldError::new(
            at.field("format"),
            format!("expected `{FORMAT}`, found `{}`", f.format),
        ));
    }
    if f.version != VERSION {
        let why = format!(
            "unsupported version {} (this reader knows {VERSION})",
            f.version
        );
        err.push(FieldError::new(at.field("version"), why));
    }
    for (name, z) in [
        ("pinion_teeth", f.pinion_teeth),
        ("gear_teeth", f.gear_teeth),
    ] {
        if z < 3 {
            err.push(FieldError::new(
                at.field(name),
                format!("{z} teeth: a gear needs at least 3"),
            ));
        }
    }
    if let Some(cr) = f.contact_ratio {
        if !(cr.is_finite() && cr >= 1.0) {
            let why = format!("{cr}: a contact ratio must be finite and at least 1");
            err.push(FieldError::new(at.field("contact_ratio"), why));
        }
    }
}

/// Units, angle quantity and TE kind; `None` when any is unknown (the levels cannot be read).
fn scales(err: &mut Vec<FieldError>, at: &dyn Places, f: &DescriptorFile) -> Option<Scales> {
    let length = unit(err, at.field("units.te"), &f.units.te, LENGTH);
    let stiffness = unit(
        err,
        at.field("units.stiffness"),
        &f.units.stiffness,
        STIFFNESS,
    );
    let load = unit(err, at.field("units.load"), &f.units.load, LOAD);
    let angle = unit(err, at.field("angle.unit"), &f.angle.unit, ANGLE);
    let per_mesh_cycle = match f.angle.quantity.as_str() {
        "mesh_phase" => Some(1.0),
        "pinion_rotation" => Some(f64::from(f.pinion_teeth.max(1))),
        other => {
            let why = format!(
                "unknown angle quantity `{other}` (expected mesh_phase or pinion_rotation)"
            );
            err.push(FieldError::new(at.field("angle.quantity"), why));
            None
        }
    };
    let loaded = match f.te_kind.as_str() {
        "unloaded" => Some(false),
        "loaded" => Some(true),
        other => {
            let why = format!("unknown TE kind `{other}` (expected unloaded or loaded)");
            err.push(FieldError::new(at.field("te_kind"), why));
            None
        }
    };
    let zero_ok = finite(err, at.field("angle.zero_at"), f.angle.zero_at);
    let (a, q) = (angle?, per_mesh_cycle?);
    // One mesh cycle in the declared angle unit; `cycle` is always a fraction of it.
    let period = if f.angle.unit == "cycle" {
        1.0
    } else {
        TAU / a / q
    };
    zero_ok.then_some(Scales {
        length: length?,
        stiffness: stiffness?,
        load: load?,
        period,
        zero_at: f.angle.zero_at,
        loaded: loaded?,
    })
}

const LENGTH: &[(&str, f64)] = &[
    ("m", 1.0),
    ("mm", 1e-3),
    ("um", 1e-6),
    ("µm", 1e-6),
    ("nm", 1e-9),
];
const STIFFNESS: &[(&str, f64)] = &[("N/m", 1.0), ("N/mm", 1e3), ("N/um", 1e6), ("N/µm", 1e6)];
const LOAD: &[(&str, f64)] = &[("N", 1.0), ("kN", 1e3)];
/// Radians per unit (`cycle` is handled apart: it is a fraction of the mesh cycle).
const ANGLE: &[(&str, f64)] = &[
    ("rad", 1.0),
    ("deg", std::f64::consts::PI / 180.0),
    ("cycle", TAU),
];
const PHASE: &[(&str, f64)] = &[("rad", 1.0), ("deg", std::f64::consts::PI / 180.0)];
const DAMPING: &[(&str, f64)] = &[("N s/m", 1.0), ("N s/mm", 1e3)];

fn unit(
    err: &mut Vec<FieldError>,
    place: String,
    name: &str,
    table: &[(&str, f64)],
) -> Option<f64> {
    let found = table.iter().find(|(n, _)| *n == name).map(|(_, s)| *s);
    if found.is_none() {
        let known: Vec<&str> = table.iter().map(|(n, _)| *n).collect();
        err.push(FieldError::new(
            place,
            format!(
                "unknown unit `{name}` (expected one of {})",
                known.join(", ")
            ),
        ));
    }
    found
}

fn finite(err: &mut Vec<FieldError>, place: String, v: f64) -> bool {
    if !v.is_finite() {
        err.push(FieldError::new(
            place,
            format!("{v} is not a finite number"),
        ));
    }
    v.is_finite()
}

struct Scales {
    length: f64,
    stiffness: f64,
    load: f64,
    /// One mesh cycle in the declared angle unit.
    period: f64,
    zero_at: f64,
    /// The TE columns are loaded TE (converted with `e = te - load / k`).
    loaded: bool,
}

fn check_level(
    err: &mut Vec<FieldError>,
    warnings: &mut Vec<String>,
    at: &dyn Places,
    l: usize,
    lf: &LevelFile,
    s: &Scales,
) -> Option<Level> {
    let before = err.len();
    if finite(err, at.row(l, 0, "load"), lf.load) && lf.load < 0.0 {
        err.push(FieldError::new(
            at.row(l, 0, "load"),
            format!("negative load {}", lf.load),
        ));
    }
    if !check_shape(err, at, l, lf) || !check_samples(err, at, l, lf) {
        return None;
    }
    let closed = period_form(err, at, l, &lf.angle, s.period)?;
    let (mut angle, mut te, mut k) = (lf.angle.clone(), lf.te.clone(), lf.stiffness.clone());
    if closed {
        for (col, v) in [("te", &mut te), ("stiffness", &mut k)] {
            close_ends(err, warnings, at, l, col, v);
        }
        angle.pop();
        te.pop();
        k.pop();
    }
    (err.len() == before).then(|| to_si(lf.load, &angle, &te, &k, s))
}

/// At least 4 samples and equal column lengths; false when the columns cannot be read.
fn check_shape(err: &mut Vec<FieldError>, at: &dyn Places, l: usize, lf: &LevelFile) -> bool {
    let n = lf.angle.len();
    if n < 4 {
        let why = format!("{n} samples: at least 4 per mesh cycle are needed");
        err.push(FieldError::new(
            at.field(&format!("levels[{l}].angle")),
            why,
        ));
        return false;
    }
    let mut ok = true;
    for (col, v) in [("te", &lf.te), ("stiffness", &lf.stiffness)] {
        if v.len() != n {
            let why = format!("{} values for {n} angles", v.len());
            err.push(FieldError::new(
                at.field(&format!("levels[{l}].{col}")),
                why,
            ));
            ok = false;
        }
    }
    ok
}

/// Finite values, strictly increasing angles, positive stiffness.
fn check_samples(err: &mut Vec<FieldError>, at: &dyn Places, l: usize, lf: &LevelFile) -> bool {
    let before = err.len();
    for (col, v) in [
        ("angle", &lf.angle),
        ("te", &lf.te),
        ("stiffness", &lf.stiffness),
    ] {
        for (r, x) in v.iter().enumerate() {
            finite(err, at.row(l, r, col), *x);
        }
    }
    if err.len() > before {
        return false;
    }
    for r in 1..lf.angle.len() {
        if !gt(lf.angle[r], lf.angle[r - 1]) {
            let why = format!(
                "angle {} does not increase (previous sample {}): angles must be strictly increasing",
                lf.angle[r],
                lf.angle[r - 1]
            );
            err.push(FieldError::new(at.row(l, r, "angle"), why));
        }
    }
    for (r, k) in lf.stiffness.iter().enumerate() {
        if *k <= 0.0 {
            err.push(FieldError::new(
                at.row(l, r, "stiffness"),
                format!("stiffness {k} is not positive"),
            ));
        }
    }
    err.len() == before
}

/// SI values and the model's mesh phase; loaded TE becomes the unloaded `e = te - F/k`.
fn to_si(load: f64, angle: &[f64], te: &[f64], k: &[f64], s: &Scales) -> Level {
    let load = load * s.load;
    let phi = angle
        .iter()
        .map(|a| TAU * (a - s.zero_at) / s.period)
        .collect();
    let stiffness: Vec<f64> = k.iter().map(|v| v * s.stiffness).collect();
    let te = te
        .iter()
        .zip(&stiffness)
        .map(|(e, k)| e * s.length - if s.loaded { load / k } else { 0.0 })
        .collect();
    Level {
        load,
        phi,
        te,
        stiffness,
    }
}

/// Some(true) for a closed table (end point repeated), Some(false) for an open one.
fn period_form(
    err: &mut Vec<FieldError>,
    at: &dyn Places,
    l: usize,
    angle: &[f64],
    period: f64,
) -> Option<bool> {
    let n = angle.len();
    let span = angle[n - 1] - angle[0];
    let tol = CLOSED_TOLERANCE * period;
    if span > period + tol {
        err.push(FieldError::new(
            at.row(l, n - 1, "angle"),
            format!(
                "the table spans {span}, more than one mesh cycle ({period} in the declared unit)"
            ),
        ));
        return None;
    }
    if (span - period).abs() <= tol {
        return Some(true);
    }
    let spacing = angle.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    let gap = period - span;
    if gap > WRAP_GAP_FACTOR * spacing + tol {
        err.push(FieldError::new(
            at.row(l, n - 1, "angle"),
            format!(
                "incomplete period: the table spans {span} of a mesh cycle of {period}; the missing {gap} is more than {WRAP_GAP_FACTOR} times the largest sample spacing {spacing}"
            ),
        ));
        return None;
    }
    Some(false)
}

/// The end-point rule of [`END_TOLERANCE`].
fn close_ends(
    err: &mut Vec<FieldError>,
    warnings: &mut Vec<String>,
    at: &dyn Places,
    l: usize,
    col: &str,
    v: &mut [f64],
) {
    let n = v.len();
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    let ptp = hi - lo;
    let scale = if ptp > 0.0 {
        ptp
    } else {
        hi.abs().max(lo.abs())
    };
    let mismatch = (v[n - 1] - v[0]).abs();
    if mismatch <= 1e-12 * scale || scale == 0.0 {
        return;
    }
    let rel = mismatch / scale;
    let place = at.row(l, n - 1, col);
    if rel > END_TOLERANCE {
        err.push(FieldError::new(
            place,
            format!(
                "end-point mismatch of the periodic table: last {} vs first {} differ by {:.3} % of the peak-to-peak (limit {} %)",
                v[n - 1],
                v[0],
                100.0 * rel,
                100.0 * END_TOLERANCE
            ),
        ));
        return;
    }
    let mean = 0.5 * (v[0] + v[n - 1]);
    warnings.push(format!(
        "{place}: end points differ by {:.3} % of the peak-to-peak; both set to their mean {mean} to make the table continuous",
        100.0 * rel
    ));
    v[0] = mean;
    v[n - 1] = mean;
}

fn check_load_order(err: &mut Vec<FieldError>, at: &dyn Places, levels: &[LevelFile]) {
    for l in 1..levels.len() {
        if !gt(levels[l].load, levels[l - 1].load) {
            err.push(FieldError::new(
                at.row(l, 0, "load"),
                format!(
                    "load levels are not sorted: {} after {} (levels must have strictly increasing loads)",
                    levels[l].load,
                    levels[l - 1].load
                ),
            ));
        }
    }
}

fn damping(err: &mut Vec<FieldError>, at: &dyn Places, d: &Quantity) -> Option<f64> {
    let scale = unit(err, at.field("mesh_damping.unit"), &d.unit, DAMPING)?;
    if !finite(err, at.field("mesh_damping.value"), d.value) {
        return None;
    }
    if d.value < 0.0 {
        err.push(FieldError::new(
            at.field("mesh_damping.value"),
            format!("negative damping {}", d.value),
        ));
        return None;
    }
    Some(d.value * scale)
}

type Teeth = (Vec<f64>, Vec<f64>, (f64, f64), (f64, f64));

fn check_tooth(
    err: &mut Vec<FieldError>,
    at: &dyn Places,
    t: &ToothFile,
    f: &DescriptorFile,
    length: f64,
) -> Teeth {
    let phase = unit(err, at.field("tooth.phase_unit"), &t.phase_unit, PHASE).unwrap_or(1.0);
    let mut errors = |name: &str, v: &[f64], z: u32| -> Vec<f64> {
        if !v.is_empty() && v.len() != z as usize {
            err.push(FieldError::new(
                at.field(&format!("tooth.{name}")),
                format!("{} values for {z} teeth (one per tooth, or none)", v.len()),
            ));
        }
        for (i, x) in v.iter().enumerate() {
            finite(err, at.field(&format!("tooth.{name}[{i}]")), *x);
        }
        v.iter().map(|x| x * length).collect()
    };
    let pe = errors("pinion_errors", &t.pinion_errors, f.pinion_teeth);
    let ge = errors("gear_errors", &t.gear_errors, f.gear_teeth);
    let mut runout = |name: &str, r: Option<Runout>| -> (f64, f64) {
        let Some(r) = r else { return (0.0, 0.0) };
        let ok_a = finite(
            err,
            at.field(&format!("tooth.{name}.amplitude")),
            r.amplitude,
        );
        finite(err, at.field(&format!("tooth.{name}.phase")), r.phase);
        if ok_a && r.amplitude < 0.0 {
            err.push(FieldError::new(
                at.field(&format!("tooth.{name}.amplitude")),
                "negative runout amplitude (put the sign in the phase)",
            ));
        }
        (r.amplitude * length, r.phase * phase)
    };
    let pr = runout("pinion_runout", t.pinion_runout);
    let gr = runout("gear_runout", t.gear_runout);
    (pe, ge, pr, gr)
}
