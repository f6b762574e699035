//! The speed-ratio chain: how far every rotational coordinate turns per radian of the input
//! when the drivetrain turns rigidly (no mesh, shaft or coupling deforms).
//!
//! The rigid rotation `r` (zero on translational coordinates, 1 on the input) is the solution
//! of the constraints the elastic elements put on it: every mesh's projection row is zero on it
//! (`sum g_i r_i = 0`, which for a pair of gears is `r_b,p * w_p = r_b,g * w_g`), every spring
//! or matrix element between coordinates is undeformed. Elements to ground are supports: when
//! they do not resist `r` either, the train turns freely (torque drive is possible and a speed
//! drive holds the input coordinate); otherwise the train is elastically grounded.

use super::error::FieldError;
use super::format::{CoordinateKind, Drive, ModelFile, GROUND};
use super::structure::MeshRow;
use nalgebra::{DMatrix, DVector};

/// Relative residual of the constraints below which the ratios are consistent.
const CONSISTENT: f64 = 1e-9;
/// Base radii must be proportional to tooth counts to this relative accuracy.
const TOOTH_RATIO: f64 = 1e-6;

#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    /// Per coordinate: rigid rotation per radian of the input (0 on translational coordinates
    /// and on rotational ones not driven by the input).
    pub ratio: Vec<f64>,
    /// The rotational input coordinate (speed or drive torque).
    pub input: Option<usize>,
    /// The rotational coordinate that carries the load torque.
    pub output: Option<usize>,
    /// No support resists the rigid rotation: it is a rigid-body mode of the structure.
    pub free: bool,
}

impl Kinematics {
    /// No rotational input: line-of-action models, whose mesh phases come from the speed.
    fn none(n: usize) -> Kinematics {
        Kinematics {
            ratio: vec![0.0; n],
            input: None,
            output: None,
            free: false,
        }
    }
}

/// Solve the ratio chain of an assembled structure (before any coordinate is held). Problems
/// (conflicting ratios, base radii that disagree with tooth counts, a locked train under torque
/// drive) are returned with their field paths.
pub fn solve(
    model: &ModelFile,
    kinds: &[CoordinateKind],
    k_total: &DMatrix<f64>,
    meshes: &[MeshRow],
) -> (Kinematics, Vec<FieldError>) {
    let n = kinds.len();
    let index = |name: &str| model.coordinates.iter().position(|c| c.name == name);
    let mut errors = Vec::new();
    let op = &model.operating;
    let input = match &op.input {
        Some(name) => index(name),
        None => meshes.first().map(|m| m.pinion),
    };
    let Some(input) = input.filter(|&i| kinds[i] == CoordinateKind::Rotational) else {
        return (Kinematics::none(n), errors);
    };
    let output = match &op.output {
        Some(name) => index(name),
        None => meshes.last().map(|m| m.gear),
    };
    let rows = constraint_rows(model, kinds, meshes);
    let ratio = match rigid_rotation(&rows, n, input) {
        Some(r) => r,
        None => {
            errors.push(FieldError::new(
                "meshes",
                "the ratio chain cannot be solved (singular constraints)",
            ));
            return (Kinematics::none(n), errors);
        }
    };
    if let Some((row, what)) = worst_violation(&rows, &ratio) {
        errors.push(FieldError::new(
            what,
            format!(
                "the gear train cannot turn: conflicting speed ratios (constraint residual {row:.2e}); check tooth counts, base radii and which coordinates the meshes and shafts connect"
            ),
        ));
    }
    errors.extend(tooth_ratio_problems(model, meshes, &ratio));
    let free = turns_freely(k_total, &ratio);
    if op.drive == Drive::Torque && !free {
        errors.push(FieldError::new(
            "operating.drive",
            "the gear train is locked: its supports (springs, bearings or matrices to ground) resist the rigid rotation, so a drive torque cannot turn it",
        ));
    }
    if let Some(o) = output {
        if kinds[o] != CoordinateKind::Rotational {
            errors.push(FieldError::new(
                "operating.output",
                format!(
                    "`{}` is not a rotational coordinate",
                    model.coordinates[o].name
                ),
            ));
        } else if ratio[o] == 0.0 && errors.is_empty() {
            errors.push(FieldError::new(
                "operating.output",
                format!(
                    "`{}` does not turn with the input (ratio 0): the load torque would do no work",
                    model.coordinates[o].name
                ),
            ));
        }
    }
    let k = Kinematics {
        ratio,
        input: Some(input),
        output,
        free,
    };
    (k, errors)
}

/// One constraint on the rigid rotation: coefficients per coordinate and the field it comes
/// from (for the error message).
struct Row {
    coef: Vec<f64>,
    path: String,
}

fn constraint_rows(model: &ModelFile, kinds: &[CoordinateKind], meshes: &[MeshRow]) -> Vec<Row> {
    let n = kinds.len();
    let rot = |i: usize| kinds[i] == CoordinateKind::Rotational;
    let index = |name: &str| model.coordinates.iter().position(|c| c.name == name);
    let mut rows = Vec::new();
    for (j, m) in meshes.iter().enumerate() {
        // The gears' spin carries the ratio chain: other rotational entries of an explicit
        // line of action (the tilt of a 3-D mesh) are deformation, zero in the rigid rotation.
        let carrier = model.meshes[j].carrier.as_deref().and_then(index);
        let spin = |i: usize| i == m.pinion || i == m.gear || Some(i) == carrier;
        let coef = (0..n)
            .map(|i| if rot(i) && spin(i) { m.g[i] } else { 0.0 })
            .collect();
        rows.push(Row {
            coef,
            path: format!("meshes[{j}]"),
        });
    }
    let links = model
        .springs
        .iter()
        .enumerate()
        .map(|(i, s)| (format!("springs[{i}]"), &s.from, &s.to))
        .chain(
            model
                .bearings
                .iter()
                .enumerate()
                .map(|(i, b)| (format!("bearings[{i}]"), &b.from, &b.to)),
        );
    for (path, from, to) in links {
        if let (Some(a), Some(b)) = (index(from), index(to)) {
            if rot(a) && rot(b) {
                let mut coef = vec![0.0; n];
                coef[a] = 1.0;
                coef[b] = -1.0;
                rows.push(Row { coef, path });
            }
        }
    }
    for (e, m) in model.matrices.iter().enumerate() {
        if m.coordinates.iter().any(|c| c == GROUND) {
            continue;
        }
        let idx: Vec<Option<usize>> = m.coordinates.iter().map(|c| index(c)).collect();
        for (a, row) in m.stiffness.iter().enumerate() {
            let mut coef = vec![0.0; n];
            for (b, &kab) in row.iter().enumerate() {
                if let Some(Some(i)) = idx.get(b) {
                    if rot(*i) {
                        coef[*i] += kab;
                    }
                }
            }
            if coef.iter().any(|&c| c != 0.0) {
                rows.push(Row {
                    coef,
                    path: format!("matrices[{e}].stiffness[{a}]"),
                });
            }
        }
    }
    for r in &mut rows {
        let scale = r.coef.iter().fold(0.0f64, |a, c| a.max(c.abs()));
        if scale > 0.0 {
            r.coef.iter_mut().for_each(|c| *c /= scale);
        }
    }
    rows.retain(|r| r.coef.iter().any(|&c| c != 0.0));
    rows
}

/// Least-squares solution of `A r = 0` with `r_input = 1` (minimum norm on coordinates the
/// constraints leave undetermined, i.e. 0 for rotations the input does not drive).
fn rigid_rotation(rows: &[Row], n: usize, input: usize) -> Option<Vec<f64>> {
    let mut r = vec![0.0; n];
    r[input] = 1.0;
    let free: Vec<usize> = (0..n)
        .filter(|&i| i != input && rows.iter().any(|row| row.coef[i] != 0.0))
        .collect();
    if free.is_empty() || rows.is_empty() {
        return Some(r);
    }
    let a = DMatrix::from_fn(rows.len(), free.len(), |i, j| rows[i].coef[free[j]]);
    let b = DVector::from_fn(rows.len(), |i, _| -rows[i].coef[input]);
    let x = a.svd(true, true).solve(&b, 1e-12).ok()?;
    for (j, &i) in free.iter().enumerate() {
        // Round-off of the least squares on coordinates the chain does not turn (the tilt of
        // a 3-D shaft) is zero, so the free-rotation test sees no residue there.
        r[i] = if x[j].abs() < 1e-12 { 0.0 } else { x[j] };
    }
    Some(r)
}

fn worst_violation(rows: &[Row], r: &[f64]) -> Option<(f64, String)> {
    rows.iter()
        .map(|row| {
            let sum: f64 = row.coef.iter().zip(r).map(|(c, x)| c * x).sum();
            let scale: f64 = row.coef.iter().zip(r).map(|(c, x)| (c * x).abs()).sum();
            (sum.abs() / scale.max(1.0), row.path.clone())
        })
        .filter(|(res, _)| *res > CONSISTENT)
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// Every rotational mesh must turn its gears in the ratio of their tooth counts: the mesh
/// phase is counted in teeth of either gear.
fn tooth_ratio_problems(model: &ModelFile, meshes: &[MeshRow], r: &[f64]) -> Vec<FieldError> {
    let index = |name: &str| model.coordinates.iter().position(|c| c.name == name);
    let mut out = Vec::new();
    for (j, (m, spec)) in meshes.iter().zip(&model.meshes).enumerate() {
        let carrier = spec
            .carrier
            .as_deref()
            .and_then(index)
            .map_or(0.0, |c| r[c]);
        let (wp, wg) = ((r[m.pinion] - carrier).abs(), (r[m.gear] - carrier).abs());
        if wp == 0.0 && wg == 0.0 {
            continue;
        }
        let by_teeth = f64::from(m.pinion_teeth) * wp;
        let other = f64::from(m.gear_teeth) * wg;
        if (by_teeth - other).abs() > TOOTH_RATIO * by_teeth.max(other) {
            out.push(FieldError::new(
                format!("meshes[{j}].gear.teeth"),
                format!(
                    "tooth counts {}/{} disagree with the kinematics: the gear turns {:.6} times the pinion (base radii or projection), the teeth ask {:.6}",
                    m.pinion_teeth,
                    m.gear_teeth,
                    if wp > 0.0 { wg / wp } else { f64::INFINITY },
                    f64::from(m.pinion_teeth) / f64::from(m.gear_teeth)
                ),
            ));
        }
    }
    out
}

/// Whether the full stiffness (supports included) leaves the rigid rotation unresisted.
fn turns_freely(k: &DMatrix<f64>, r: &[f64]) -> bool {
    let n = r.len();
    (0..n).all(|i| {
        let (mut sum, mut scale) = (0.0, 0.0);
        for (j, &rj) in r.iter().enumerate() {
            sum += k[(i, j)] * rj;
            scale += (k[(i, j)] * rj).abs();
        }
        scale == 0.0 || sum.abs() <= CONSISTENT * scale
    })
}
