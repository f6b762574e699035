//! Semantic checks of a parsed model file. Every check appends to one list, so the user sees
//! all problems of a file at once, each with its field path.

use super::error::FieldError;
use super::format::*;
use std::collections::{HashMap, HashSet};

/// The naming prefixes of docs/model.md section 3.
/// `sh` names shafts and their nodes, `pg` planetary stages (drivetrain models).
pub const PREFIXES: [&str; 10] = [
    "geo", "mat", "op", "gr", "brg", "hsg", "ac", "sol", "sh", "pg",
];

/// Magnitudes beyond which a value is no physical gearbox quantity (SI units): generous bounds,
/// from a watch gear to a wind-turbine rotor. Beyond them the matrices lose the precision the
/// solvers and the rigid-body check need, so such a value is refused for what it is.
pub const MASS_RANGE: (f64, f64) = (1e-9, 1e9);
pub const INERTIA_RANGE: (f64, f64) = (1e-15, 1e12);
/// Largest stiffness of a spring, bearing or mesh (N/m, N.m/rad).
pub const STIFFNESS_MAX: f64 = 1e16;

struct Checker {
    errors: Vec<FieldError>,
}

impl Checker {
    fn fail(&mut self, path: impl Into<String>, reason: impl Into<String>) {
        self.errors.push(FieldError::new(path, reason));
    }

    fn finite(&mut self, path: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(path, format!("must be a finite number, got {v}"));
            false
        }
    }

    fn positive(&mut self, path: &str, v: f64) {
        if self.finite(path, v) && v <= 0.0 {
            self.fail(path, format!("must be greater than zero, got {v}"));
        }
    }

    /// A finite value must lie in the physical range `[lo, hi]` of `unit`.
    fn physical(&mut self, path: &str, v: f64, (lo, hi): (f64, f64), unit: &str) {
        if v.is_finite() && v > 0.0 && !(lo..=hi).contains(&v) {
            self.fail(
                path,
                format!("{v:e} {unit} is outside the physical range [{lo:e}, {hi:e}] {unit} (a non-physical magnitude would leave the matrices ill-conditioned)"),
            );
        }
    }

    fn non_negative(&mut self, path: &str, v: f64) {
        if self.finite(path, v) && v < 0.0 {
            self.fail(path, format!("must not be negative, got {v}"));
        }
    }

    /// `name` must be a lower-case identifier starting with one of `allowed` prefixes, either
    /// the bare prefix or `prefix_rest`.
    fn element_name(&mut self, path: &str, name: &str, allowed: &[&str]) {
        let ident = !name.is_empty()
            && name.starts_with(|c: char| c.is_ascii_lowercase())
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        if !ident {
            self.fail(
                path,
                format!("`{name}` is not a lower-case identifier ([a-z][a-z0-9_]*)"),
            );
            return;
        }
        let ok = allowed
            .iter()
            .any(|p| name == *p || name.starts_with(&format!("{p}_")));
        if !ok {
            let list: Vec<String> = allowed.iter().map(|p| format!("{p}_")).collect();
            self.fail(
                path,
                format!("`{name}` must start with one of {}", list.join(", ")),
            );
        }
    }
}

/// Check everything that serde's structure checks cannot. Returns all problems found.
pub fn check(model: &ModelFile) -> Vec<FieldError> {
    let mut c = Checker { errors: Vec::new() };
    check_model_name(&mut c, &model.name);
    let coords = check_coordinates(&mut c, model);
    if model.coordinates.len() > MAX_COORDINATES {
        return c.errors;
    }
    check_unique_names(&mut c, model);
    for (i, s) in model.springs.iter().enumerate() {
        let p = format!("springs[{i}]");
        c.element_name(&format!("{p}.name"), &s.name, &PREFIXES);
        check_link_or_point(&mut c, &p, &s.from, &s.to, &coords, &model.points);
        c.non_negative(&format!("{p}.stiffness"), s.stiffness);
        let unit = if coords.get(&s.from) == Some(&CoordinateKind::Rotational) {
            "N.m/rad"
        } else {
            "N/m"
        };
        c.physical(
            &format!("{p}.stiffness"),
            s.stiffness,
            (0.0, STIFFNESS_MAX),
            unit,
        );
    }
    for (i, d) in model.dampers.iter().enumerate() {
        let p = format!("dampers[{i}]");
        c.element_name(&format!("{p}.name"), &d.name, &PREFIXES);
        check_link_or_point(&mut c, &p, &d.from, &d.to, &coords, &model.points);
        c.non_negative(&format!("{p}.damping"), d.damping);
    }
    c.non_negative("rayleigh.alpha", model.rayleigh.alpha);
    c.non_negative("rayleigh.beta", model.rayleigh.beta);
    for (i, m) in model.meshes.iter().enumerate() {
        check_mesh(&mut c, &format!("meshes[{i}]"), m, &coords);
    }
    for (i, b) in model.bearings.iter().enumerate() {
        check_bearing(&mut c, &format!("bearings[{i}]"), b, &coords, &model.points);
    }
    for (i, pt) in model.points.iter().enumerate() {
        check_point(&mut c, &format!("points[{i}]"), pt, &coords);
    }
    for (i, e) in model.matrices.iter().enumerate() {
        check_matrix_element(&mut c, &format!("matrices[{i}]"), e, &coords);
    }
    check_operating(&mut c, model, &coords);
    check_solver(&mut c, &model.solver);
    if let Some(a) = &model.acoustics {
        check_acoustics(&mut c, a, &coords, &model.points);
    }
    c.errors
}

fn check_model_name(c: &mut Checker, name: &str) {
    let ok = name.starts_with(|ch: char| ch.is_ascii_alphabetic() || ch == '_')
        && name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_');
    if !ok {
        c.fail(
            "name",
            format!("`{name}` must be a C identifier (it becomes the FMU modelIdentifier)"),
        );
    }
}

/// The most coordinates a model may have: its matrices are dense (n^2 values each, 80 MB at
/// the cap): room for a reduced housing of 3000 DOFs and the drivetrain around it; a larger
/// one should be reduced further.
pub const MAX_COORDINATES: usize = 3200;

fn check_coordinates(c: &mut Checker, model: &ModelFile) -> HashMap<String, CoordinateKind> {
    if model.coordinates.is_empty() {
        c.fail("coordinates", "at least one coordinate is needed");
    }
    if model.coordinates.len() > MAX_COORDINATES {
        c.fail(
            "coordinates",
            format!(
                "{} coordinates, more than the {MAX_COORDINATES} a model may have (the matrices are dense)",
                model.coordinates.len()
            ),
        );
        return HashMap::new();
    }
    let matrix_mass: HashSet<&str> = model
        .matrices
        .iter()
        .filter(|e| e.mass.is_some())
        .flat_map(|e| e.coordinates.iter().map(String::as_str))
        .collect();
    let mut kinds = HashMap::new();
    for (i, q) in model.coordinates.iter().enumerate() {
        let p = format!("coordinates[{i}]");
        c.element_name(&format!("{p}.name"), &q.name, &PREFIXES);
        if q.name == GROUND {
            c.fail(
                format!("{p}.name"),
                "`ground` is reserved for the fixed frame",
            );
        }
        let with_mass = matrix_mass.contains(q.name.as_str());
        check_own_mass(c, &p, q, with_mass);
        kinds.insert(q.name.clone(), q.kind);
    }
    kinds
}

/// A coordinate's own mass or inertia: required unless a matrix element gives it mass (a
/// superelement's DOF), never on a modal coordinate (its mass is the element's).
fn check_own_mass(c: &mut Checker, p: &str, q: &Coordinate, with_mass: bool) {
    let (needed, other, value, extra) = match q.kind {
        CoordinateKind::Translational => ("mass", "inertia", q.mass, q.inertia),
        CoordinateKind::Rotational => ("inertia", "mass", q.inertia, q.mass),
        CoordinateKind::Modal => {
            for (field, v) in [("mass", q.mass), ("inertia", q.inertia)] {
                if v.is_some() {
                    c.fail(
                        format!("{p}.{field}"),
                        "not allowed on a modal coordinate (its mass is in the matrix element)",
                    );
                }
            }
            if !with_mass {
                c.fail(
                    format!("{p}.kind"),
                    "a modal coordinate needs a matrix element with a mass block over it",
                );
            }
            return;
        }
    };
    let (range, unit) = match q.kind {
        CoordinateKind::Rotational => (INERTIA_RANGE, "kg.m2"),
        _ => (MASS_RANGE, "kg"),
    };
    match value {
        Some(v) if with_mass => {
            c.non_negative(&format!("{p}.{needed}"), v);
            c.physical(&format!("{p}.{needed}"), v, (0.0, range.1), unit);
        }
        Some(v) => {
            c.positive(&format!("{p}.{needed}"), v);
            c.physical(&format!("{p}.{needed}"), v, range, unit);
        }
        None if with_mass => {}
        None => c.fail(
            format!("{p}.{needed}"),
            format!("missing: a {:?} coordinate needs `{needed}`", q.kind).to_lowercase(),
        ),
    }
    if extra.is_some() {
        c.fail(
            format!("{p}.{other}"),
            format!("not allowed on a {:?} coordinate", q.kind).to_lowercase(),
        );
    }
}

fn check_unique_names(c: &mut Checker, model: &ModelFile) {
    let mut seen: HashMap<String, String> = HashMap::new();
    let mut add = |c: &mut Checker, name: &str, path: String| {
        if let Some(first) = seen.get(name) {
            c.fail(
                path,
                format!("duplicate name `{name}` (first used at {first})"),
            );
        } else {
            seen.insert(name.to_string(), path);
        }
    };
    for (i, x) in model.coordinates.iter().enumerate() {
        add(c, &x.name, format!("coordinates[{i}].name"));
    }
    for (i, x) in model.springs.iter().enumerate() {
        add(c, &x.name, format!("springs[{i}].name"));
    }
    for (i, x) in model.dampers.iter().enumerate() {
        add(c, &x.name, format!("dampers[{i}].name"));
    }
    for (i, x) in model.meshes.iter().enumerate() {
        add(c, &x.name, format!("meshes[{i}].name"));
    }
    for (i, x) in model.bearings.iter().enumerate() {
        add(c, &x.name, format!("bearings[{i}].name"));
    }
    for (i, x) in model.points.iter().enumerate() {
        add(c, &x.name, format!("points[{i}].name"));
    }
    for (i, x) in model.matrices.iter().enumerate() {
        add(c, &x.name, format!("matrices[{i}].name"));
        for (j, sp) in x.parameters.iter().enumerate() {
            add(c, &sp.name, format!("matrices[{i}].parameters[{j}].name"));
        }
    }
    if let Some(a) = &model.acoustics {
        for (i, x) in a.radiators.iter().enumerate() {
            add(c, &x.name, format!("acoustics.radiators[{i}].name"));
        }
        for (i, x) in a.receivers.iter().enumerate() {
            add(c, &x.name, format!("acoustics.receivers[{i}].name"));
        }
        for (i, x) in a.transfer_vectors.iter().enumerate() {
            add(c, &x.name, format!("acoustics.transfer_vectors[{i}].name"));
        }
        for (i, x) in a.patches.iter().enumerate() {
            add(c, &x.name, format!("acoustics.patches[{i}].name"));
        }
    }
}

fn check_coordinate_ref(
    c: &mut Checker,
    path: &str,
    name: &str,
    coords: &HashMap<String, CoordinateKind>,
    ground_ok: bool,
) {
    if name == GROUND {
        if !ground_ok {
            c.fail(path, "`ground` is not allowed here");
        }
    } else if !coords.contains_key(name) {
        c.fail(path, format!("unknown coordinate `{name}`"));
    } else if coords.get(name) == Some(&CoordinateKind::Modal) {
        c.fail(
            path,
            format!("`{name}` is a modal coordinate of a superelement, not an interface DOF: attach to a grid point's DOF (component 1-6) that the superelement keeps"),
        );
    }
}

/// A spring's, damper's or bearing's ends: coordinates (see [`check_link`]), or translational output
/// points (a spider: the weighted average of several DOFs, RBE3-like) to a translational
/// coordinate, another such point or ground.
fn check_link_or_point(
    c: &mut Checker,
    p: &str,
    from: &str,
    to: &str,
    coords: &HashMap<String, CoordinateKind>,
    points: &[OutputPoint],
) {
    let point = |name: &str| points.iter().find(|x| x.name == name);
    if point(from).is_none() && point(to).is_none() {
        return check_link(c, p, from, to, coords);
    }
    for (field, name) in [("from", from), ("to", to)] {
        let q = format!("{p}.{field}");
        match point(name) {
            Some(x) if x.kind != CoordinateKind::Translational => c.fail(
                q,
                format!("`{name}` is a rotational output point: springs, dampers and bearings attach to translational ones"),
            ),
            Some(_) => {}
            None => {
                check_coordinate_ref(c, &q, name, coords, true);
                if coords.get(name) == Some(&CoordinateKind::Rotational) {
                    c.fail(q, format!("`{name}` is rotational, the other end a translational output point"));
                }
            }
        }
    }
    if from == to {
        c.fail(format!("{p}.to"), format!("connects `{from}` to itself"));
    }
}

fn check_link(
    c: &mut Checker,
    p: &str,
    from: &str,
    to: &str,
    coords: &HashMap<String, CoordinateKind>,
) {
    check_coordinate_ref(c, &format!("{p}.from"), from, coords, true);
    check_coordinate_ref(c, &format!("{p}.to"), to, coords, true);
    if from == to {
        c.fail(format!("{p}.to"), format!("connects `{from}` to itself"));
    }
    if let (Some(a), Some(b)) = (coords.get(from), coords.get(to)) {
        if a != b {
            c.fail(
                format!("{p}.to"),
                format!("connects a {a:?} to a {b:?} coordinate").to_lowercase(),
            );
        }
    }
}

fn check_gear_side(
    c: &mut Checker,
    p: &str,
    side: &GearSide,
    coords: &HashMap<String, CoordinateKind>,
) {
    check_coordinate_ref(
        c,
        &format!("{p}.coordinate"),
        &side.coordinate,
        coords,
        false,
    );
    if side.teeth == 0 {
        c.fail(format!("{p}.teeth"), "must be at least 1");
    }
    if let Some(r) = side.base_radius {
        c.positive(&format!("{p}.base_radius"), r);
    } else if coords.get(&side.coordinate) == Some(&CoordinateKind::Rotational) {
        c.fail(
            format!("{p}.base_radius"),
            "missing: a rotational gear coordinate needs its base radius",
        );
    }
}

fn check_mesh(c: &mut Checker, p: &str, m: &Mesh, coords: &HashMap<String, CoordinateKind>) {
    c.element_name(&format!("{p}.name"), &m.name, &["gr"]);
    check_gear_side(c, &format!("{p}.pinion"), &m.pinion, coords);
    check_gear_side(c, &format!("{p}.gear"), &m.gear, coords);
    if m.pinion.coordinate == m.gear.coordinate {
        c.fail(
            format!("{p}.gear.coordinate"),
            "pinion and gear must be different coordinates",
        );
    }
    if let Some(terms) = &m.line_of_action {
        let mut seen = HashSet::new();
        for (j, t) in terms.iter().enumerate() {
            let tp = format!("{p}.line_of_action[{j}]");
            check_coordinate_ref(c, &format!("{tp}.coordinate"), &t.coordinate, coords, false);
            c.finite(&format!("{tp}.factor"), t.factor);
            if !seen.insert(t.coordinate.as_str()) {
                c.fail(
                    format!("{tp}.coordinate"),
                    format!("`{}` appears twice", t.coordinate),
                );
            }
        }
        if terms.iter().all(|t| t.factor == 0.0) {
            c.fail(
                format!("{p}.line_of_action"),
                "projection is empty or all zero",
            );
        }
    }
    c.positive(&format!("{p}.k_mean"), m.k_mean);
    c.physical(
        &format!("{p}.k_mean"),
        m.k_mean,
        (0.0, STIFFNESS_MAX),
        "N/m",
    );
    if let Some(d) = m.damping {
        c.non_negative(&format!("{p}.damping"), d);
    }
    c.non_negative(&format!("{p}.backlash"), m.backlash);
    c.finite(
        &format!("{p}.transmission_error.mean"),
        m.transmission_error.mean,
    );
    check_harmonics(
        c,
        &format!("{p}.transmission_error.harmonics"),
        &m.transmission_error.harmonics,
    );
    let kp = format!("{p}.stiffness_variation.harmonics");
    check_harmonics(c, &kp, &m.stiffness_variation.harmonics);
    let swing: f64 = m
        .stiffness_variation
        .harmonics
        .iter()
        .map(|h| h.amp.abs())
        .sum();
    if swing >= 1.0 {
        c.fail(
            kp,
            format!(
                "relative amplitudes sum to {swing}: the mesh stiffness would not stay positive"
            ),
        );
    }
    if let Some(carrier) = &m.carrier {
        let cp = format!("{p}.carrier");
        check_coordinate_ref(c, &cp, carrier, coords, false);
        if coords.get(carrier) == Some(&CoordinateKind::Translational) {
            c.fail(cp, "the carrier must be a rotational coordinate");
        }
    }
    c.finite(&format!("{p}.phase_offset"), m.phase_offset);
    if let Some(g) = &m.group {
        c.element_name(&format!("{p}.group"), g, &PREFIXES);
    }
    c.non_negative(&format!("{p}.excitation.force_amp"), m.excitation.force_amp);
    c.finite(&format!("{p}.excitation.phase"), m.excitation.phase);
    if m.excitation.order == 0 {
        c.fail(format!("{p}.excitation.order"), "must be at least 1");
    }
}

fn check_operating(c: &mut Checker, model: &ModelFile, coords: &HashMap<String, CoordinateKind>) {
    let op = &model.operating;
    check_operating_refs(c, op, coords);
    c.finite("operating.mesh_load", op.mesh_load);
    c.finite("operating.drive_torque", op.drive_torque);
    c.finite("operating.load_torque", op.load_torque);
    if op.drive == Drive::Speed {
        c.non_negative("operating.speed_rpm", op.speed_rpm);
        return;
    }
    c.finite("operating.speed_rpm", op.speed_rpm);
    if model.meshes.is_empty() {
        c.fail(
            "operating.drive",
            "a torque-driven model needs at least one mesh",
        );
        return;
    }
    // The drive torque acts on the input, the load torque on the output: both must turn.
    let first = &model.meshes[0].pinion.coordinate;
    let last = &model.meshes[model.meshes.len() - 1].gear.coordinate;
    let ends = [
        (
            "input",
            op.input.as_ref(),
            first,
            "meshes[0].pinion.coordinate",
        ),
        (
            "output",
            op.output.as_ref(),
            last,
            "the last mesh's gear.coordinate",
        ),
    ];
    for (field, given, default, default_path) in ends {
        let (name, path) = match given {
            Some(n) => (n, format!("operating.{field}")),
            None => (
                default,
                format!("operating.{field} (default {default_path})"),
            ),
        };
        if coords.get(name) == Some(&CoordinateKind::Translational) {
            c.fail(
                path,
                format!("a torque-driven model needs a rotational coordinate here, `{name}` is translational (it carries the {field} torque)"),
            );
        }
    }
}

fn check_operating_refs(c: &mut Checker, op: &Operating, coords: &HashMap<String, CoordinateKind>) {
    for (field, name) in [("input", &op.input), ("output", &op.output)] {
        if let Some(name) = name {
            let p = format!("operating.{field}");
            check_coordinate_ref(c, &p, name, coords, false);
            if coords.get(name) == Some(&CoordinateKind::Translational) {
                c.fail(p, format!("`{name}` must be a rotational coordinate"));
            }
        }
    }
}

/// An output point: a name of the rules, a displacement kind, known coordinates (modal ones
/// included: that is what mode shapes at output nodes are) and finite factors.
fn check_point(
    c: &mut Checker,
    p: &str,
    pt: &OutputPoint,
    coords: &HashMap<String, CoordinateKind>,
) {
    c.element_name(&format!("{p}.name"), &pt.name, &PREFIXES);
    if pt.kind == CoordinateKind::Modal {
        c.fail(
            format!("{p}.kind"),
            "an output point is `translational` or `rotational`",
        );
    }
    if pt.terms.is_empty() {
        c.fail(format!("{p}.terms"), "at least one term is needed");
    }
    for (j, t) in pt.terms.iter().enumerate() {
        let q = format!("{p}.terms[{j}]");
        if !coords.contains_key(&t.coordinate) {
            c.fail(
                format!("{q}.coordinate"),
                format!("unknown coordinate `{}`", t.coordinate),
            );
        }
        c.finite(&format!("{q}.factor"), t.factor);
    }
}

/// A matrix element: known coordinates, square finite blocks of the list's size, symmetric and
/// positive semi-definite (an element that could give energy would make the model unstable).
fn check_matrix_element(
    c: &mut Checker,
    p: &str,
    e: &MatrixElement,
    coords: &HashMap<String, CoordinateKind>,
) {
    c.element_name(&format!("{p}.name"), &e.name, &PREFIXES);
    if e.coordinates.is_empty() {
        c.fail(
            format!("{p}.coordinates"),
            "at least one coordinate is needed",
        );
    }
    let mut seen = HashSet::new();
    for (j, name) in e.coordinates.iter().enumerate() {
        // A matrix element is where modal coordinates live.
        if coords.get(name.as_str()) != Some(&CoordinateKind::Modal) {
            check_coordinate_ref(c, &format!("{p}.coordinates[{j}]"), name, coords, true);
        }
        if name != GROUND && !seen.insert(name.as_str()) {
            c.fail(
                format!("{p}.coordinates[{j}]"),
                format!("`{name}` appears twice"),
            );
        }
    }
    check_block(
        c,
        &format!("{p}.stiffness"),
        &e.stiffness,
        e.coordinates.len(),
    );
    if let Some(d) = &e.damping {
        check_block(c, &format!("{p}.damping"), d, e.coordinates.len());
    }
    if let Some(m) = &e.mass {
        check_block(c, &format!("{p}.mass"), m, e.coordinates.len());
    }
    for (j, sp) in e.parameters.iter().enumerate() {
        let q = format!("{p}.parameters[{j}]");
        c.element_name(&format!("{q}.name"), &sp.name, &PREFIXES);
        c.positive(&format!("{q}.value"), sp.value);
        if super::params::scale_unit(&sp.unit).is_none() {
            c.fail(
                format!("{q}.unit"),
                format!(
                    "`{}` is not one of {}",
                    sp.unit,
                    super::params::SCALE_UNITS.join(", ")
                ),
            );
        }
        let present = match sp.block {
            Block::Mass => e.mass.is_some(),
            Block::Stiffness => true,
            Block::Damping => e.damping.is_some(),
        };
        if !present {
            c.fail(
                format!("{q}.block"),
                format!("the element has no {:?} block", sp.block).to_lowercase(),
            );
        }
    }
}

fn check_block(c: &mut Checker, p: &str, block: &[Vec<f64>], n: usize) {
    if block.len() != n || block.iter().any(|r| r.len() != n) {
        c.fail(
            p,
            format!("must be a {n} x {n} matrix (one row and column per coordinate)"),
        );
        return;
    }
    let mut ok = true;
    for (i, row) in block.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            ok &= c.finite(&format!("{p}[{i}][{j}]"), v);
        }
    }
    if !ok {
        return;
    }
    let scale = block.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    let asymmetric = (0..n)
        .flat_map(|i| (0..i).map(move |j| (i, j)))
        .find(|&(i, j)| (block[i][j] - block[j][i]).abs() > 1e-9 * scale);
    if let Some((i, j)) = asymmetric {
        c.fail(
            format!("{p}[{i}][{j}]"),
            format!(
                "the matrix must be symmetric: [{i}][{j}] = {} but [{j}][{i}] = {}",
                block[i][j], block[j][i]
            ),
        );
        return;
    }
    let m = nalgebra::DMatrix::from_fn(n, n, |i, j| block[i][j]);
    if let Some((min, _)) = crate::linalg::negative_eigenvalue(&m, 1e-9 * scale) {
        c.fail(
            p,
            format!("the matrix must be positive semi-definite: it has the eigenvalue {min:.4e} (it would supply energy)"),
        );
    }
}

fn check_solver(c: &mut Checker, s: &Solver) {
    for (field, why) in s.problems() {
        c.fail(format!("solver.{field}"), why);
    }
}

fn check_harmonics(c: &mut Checker, p: &str, hs: &[Harmonic]) {
    for (j, h) in hs.iter().enumerate() {
        c.finite(&format!("{p}[{j}].amp"), h.amp);
        c.finite(&format!("{p}[{j}].phase"), h.phase);
    }
}

fn check_bearing(
    c: &mut Checker,
    p: &str,
    b: &Bearing,
    coords: &HashMap<String, CoordinateKind>,
    points: &[OutputPoint],
) {
    c.element_name(&format!("{p}.name"), &b.name, &["brg"]);
    if let Some(out) = &b.force_output {
        c.element_name(&format!("{p}.force_output"), out, &["brg"]);
    }
    check_link_or_point(c, p, &b.from, &b.to, coords, points);
    c.non_negative(&format!("{p}.stiffness"), b.stiffness);
    c.physical(
        &format!("{p}.stiffness"),
        b.stiffness,
        (0.0, STIFFNESS_MAX),
        "N/m^n",
    );
    c.non_negative(&format!("{p}.damping"), b.damping);
    c.non_negative(&format!("{p}.clearance"), b.clearance);
    let n = b.exponent;
    if c.finite(&format!("{p}.exponent"), n) && !(1.0..=2.0).contains(&n) {
        c.fail(
            format!("{p}.exponent"),
            format!("must lie in [1, 2] (1 linear, 1.5 ball, 10/9 roller), got {n}"),
        );
    }
}

fn check_acoustics(
    c: &mut Checker,
    a: &Acoustics,
    coords: &HashMap<String, CoordinateKind>,
    points: &[OutputPoint],
) {
    c.positive("acoustics.density", a.density);
    c.positive("acoustics.sound_speed", a.sound_speed);
    if a.radiators.is_empty() {
        c.fail("acoustics.radiators", "at least one radiator is needed");
    }
    if a.receivers.is_empty() {
        c.fail("acoustics.receivers", "at least one receiver is needed");
    }
    for (i, r) in a.radiators.iter().enumerate() {
        let p = format!("acoustics.radiators[{i}]");
        c.element_name(&format!("{p}.name"), &r.name, &["ac"]);
        match points.iter().find(|x| x.name == r.coordinate) {
            Some(x) if x.kind != CoordinateKind::Translational => c.fail(
                format!("{p}.coordinate"),
                format!("`{}` is a rotational output point: a radiator needs a translational coordinate or point", x.name),
            ),
            Some(_) => {}
            None => {
                check_coordinate_ref(c, &format!("{p}.coordinate"), &r.coordinate, coords, false);
                if coords.get(&r.coordinate) == Some(&CoordinateKind::Rotational) {
                    c.fail(
                        format!("{p}.coordinate"),
                        "a radiator needs a translational coordinate",
                    );
                }
            }
        }
        c.positive(&format!("{p}.area"), r.area);
    }
    for (i, r) in a.receivers.iter().enumerate() {
        let p = format!("acoustics.receivers[{i}]");
        c.element_name(&format!("{p}.name"), &r.name, &["ac"]);
        c.positive(&format!("{p}.distance"), r.distance);
    }
    for (i, tv) in a.transfer_vectors.iter().enumerate() {
        c.element_name(
            &format!("acoustics.transfer_vectors[{i}].name"),
            &tv.name,
            &["ac"],
        );
    }
    for (i, patch) in a.patches.iter().enumerate() {
        let p = format!("acoustics.patches[{i}]");
        c.element_name(&format!("{p}.name"), &patch.name, &["ac"]);
        c.positive(&format!("{p}.area"), patch.area);
        if patch.normal.is_empty() {
            c.fail(format!("{p}.normal"), "at least one term is needed");
        }
        for (j, t) in patch.normal.iter().enumerate() {
            let q = format!("{p}.normal[{j}]");
            c.finite(&format!("{q}.factor"), t.factor);
            let point = points.iter().find(|x| x.name == t.coordinate);
            let translational = match point {
                Some(x) => x.kind == CoordinateKind::Translational,
                None => {
                    check_coordinate_ref(
                        c,
                        &format!("{q}.coordinate"),
                        &t.coordinate,
                        coords,
                        false,
                    );
                    coords.get(&t.coordinate) != Some(&CoordinateKind::Rotational)
                }
            };
            if !translational {
                c.fail(
                    format!("{q}.coordinate"),
                    format!("`{}` is not a displacement: a patch moves with translational coordinates or output points", t.coordinate),
                );
            }
        }
    }
}
