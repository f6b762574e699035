//! A model file's `superelements` section turned into the generic model: each DOF of the DOF map
//! becomes a coordinate (components 1-3 translational, 4-6 rotational, a scalar point modal)
//! and the matrices one matrix element with a mass block, converted to SI from the declared
//! units. Bearings, mounts, meshes and radiators then attach to the interface coordinates by
//! name, like to any other coordinate; validation refuses them on a modal coordinate.

use super::{dmig, dofmap, mtx, Dof, Matrices, ReadError};
use crate::model::format::{
    Coordinate, CoordinateKind, MatrixElement, ModalDamping, ModelFile, OutputPoint, Projection,
    Spider, Superelement, SuperelementOutputs, Units,
};
use crate::model::validate::PREFIXES;
use crate::model::FieldError;
use nalgebra::DMatrix;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Resolve every superelement of `spec` (paths relative to `dir`, or to the working directory
/// when the model text has no file): on success the section is empty and its coordinates and
/// matrix elements are in the model. Every problem found, at its field path.
pub fn resolve(spec: &mut ModelFile, dir: Option<&Path>) -> Vec<FieldError> {
    let mut errors = Vec::new();
    for (i, se) in std::mem::take(&mut spec.superelements).iter().enumerate() {
        let path = format!("superelements[{i}]");
        match expand(se, dir, &path) {
            Ok((coordinates, element, points)) => {
                spec.coordinates.extend(coordinates);
                spec.matrices.push(element);
                spec.points.extend(points);
            }
            Err(e) => errors.extend(e),
        }
    }
    errors
}

/// The files a superelement reads, relative to the model file (for packaging).
pub fn files(se: &Superelement) -> Vec<&str> {
    let mut out = vec![se.dof_map.as_str()];
    if let Some(m) = &se.matrix_market {
        out.extend([m.mass.as_str(), m.stiffness.as_str()]);
        out.extend(m.damping.as_deref());
    }
    if let Some(d) = &se.dmig {
        out.push(d.file.as_str());
    }
    if let Some(o) = &se.outputs {
        out.push(o.dof_map.as_str());
        out.extend(o.matrix.as_deref());
    }
    out
}

/// `(element name, file)` for every file the superelements and the acoustic transfer vectors
/// of a model text (generic or drivetrain) read, paths as written, relative to the model file;
/// empty for text that is neither.
pub fn referenced_files(model_text: &str) -> Vec<(String, String)> {
    let (superelements, acoustics) = match serde_json::from_str::<ModelFile>(model_text) {
        Ok(spec) => (spec.superelements, spec.acoustics),
        Err(_) => {
            match serde_json::from_str::<crate::drivetrain::format::DrivetrainFile>(model_text) {
                Ok(d) => (d.superelements, d.acoustics),
                Err(_) => return Vec::new(),
            }
        }
    };
    // Acoustic transfer vectors are read beside the model as well.
    let atv = acoustics
        .into_iter()
        .flat_map(|a| a.transfer_vectors)
        .map(|t| (t.name, t.file));
    superelements
        .iter()
        .flat_map(|se| {
            files(se)
                .into_iter()
                .map(|f| (se.name.clone(), f.to_string()))
        })
        .chain(atv)
        .collect()
}

type Expanded = (Vec<Coordinate>, MatrixElement, Vec<OutputPoint>);

fn expand(se: &Superelement, dir: Option<&Path>, path: &str) -> Result<Expanded, Vec<FieldError>> {
    check_name(&se.name).map_err(|r| vec![FieldError::new(format!("{path}.name"), r)])?;
    let scale = units(&se.units).map_err(|r| vec![FieldError::new(format!("{path}.units"), r)])?;
    let at = |field: &str, e: ReadError| FieldError::new(format!("{path}.{field}"), e.to_string());
    let dofs_text = read(dir, &se.dof_map).map_err(|e| vec![at("dof_map", e)])?;
    let dofs = dofmap::read(&dofs_text, &se.dof_map).map_err(|e| vec![at("dof_map", e)])?;
    let matrices = read_matrices(se, dir, dofs, path)?;
    matrices.check().map_err(|problems| {
        problems
            .into_iter()
            .map(|p| FieldError::new(path, format!("{} ({})", p, matrix_files(se))))
            .collect::<Vec<_>>()
    })?;
    let names = coordinate_names(se, &matrices.dofs, path)?;
    let (coordinates, mut element) = to_model(se, &matrices, names, scale);
    if let Some(md) = &se.modal_damping {
        add_modal_damping(
            &mut element,
            &matrices.dofs,
            md,
            &format!("{path}.modal_damping"),
        )?;
    }
    let mut points = match &se.outputs {
        Some(o) => {
            let p = format!("{path}.outputs");
            output_points(
                se,
                o,
                dir,
                &matrices.dofs,
                &element.coordinates,
                scale[0],
                &p,
            )?
        }
        None => Vec::new(),
    };
    for (j, sp) in se.spiders.iter().enumerate() {
        let p = format!("{path}.spiders[{j}]");
        points.push(spider_point(sp, &matrices.dofs, &element.coordinates, &p)?);
    }
    Ok((coordinates, element, points))
}

/// The name prefixes every coordinate: a lower-case identifier starting with a prefix of the
/// naming rules (said here, not at the generated coordinates' paths).
fn check_name(name: &str) -> Result<(), String> {
    let ident = name.starts_with(|c: char| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    let prefixed = PREFIXES
        .iter()
        .any(|p| name == *p || name.starts_with(&format!("{p}_")));
    if ident && prefixed {
        return Ok(());
    }
    Err(format!(
        "`{name}` must be a lower-case identifier starting with one of {}_ (it prefixes the superelement's coordinates)",
        PREFIXES.join("_, ")
    ))
}

fn read(dir: Option<&Path>, file: &str) -> Result<String, ReadError> {
    let full: PathBuf = match dir {
        Some(d) => d.join(file),
        None => PathBuf::from(file),
    };
    crate::files::read_matrix_text(&full).map_err(|reason| ReadError::new(file, None, reason))
}

fn matrix_files(se: &Superelement) -> String {
    files(se)[1..].join(", ")
}

fn read_matrices(
    se: &Superelement,
    dir: Option<&Path>,
    dofs: Vec<Dof>,
    path: &str,
) -> Result<Matrices, Vec<FieldError>> {
    let one = |field: String, r: Result<DMatrix<f64>, ReadError>| {
        r.map_err(|e| vec![FieldError::new(format!("{path}.{field}"), e.to_string())])
    };
    match (&se.matrix_market, &se.dmig) {
        (Some(m), None) => {
            let load = |file: &str| read(dir, file).and_then(|t| mtx::read(&t, file));
            let damping = match &m.damping {
                Some(f) => Some(one("matrix_market.damping".into(), load(f))?),
                None => None,
            };
            Ok(Matrices {
                mass: one("matrix_market.mass".into(), load(&m.mass))?,
                stiffness: one("matrix_market.stiffness".into(), load(&m.stiffness))?,
                damping,
                dofs,
            })
        }
        (None, Some(d)) => {
            let file_error =
                |e: ReadError| vec![FieldError::new(format!("{path}.dmig.file"), e.to_string())];
            let text = read(dir, &d.file).map_err(file_error)?;
            let all = dmig::read(&text, &d.file).map_err(file_error)?;
            let pick = |which: &str, name: &str| -> Result<DMatrix<f64>, Vec<FieldError>> {
                let found = all.iter().find(|m| m.name.eq_ignore_ascii_case(name));
                let Some(m) = found else {
                    let have: Vec<&str> = all.iter().map(|m| m.name.as_str()).collect();
                    return Err(vec![FieldError::new(
                        format!("{path}.dmig.{which}"),
                        format!(
                            "{} has no DMIG matrix `{name}` (it has: {})",
                            d.file,
                            if have.is_empty() {
                                "none".to_string()
                            } else {
                                have.join(", ")
                            }
                        ),
                    )]);
                };
                one(format!("dmig.{which}"), m.to_dense(&dofs, &d.file))
            };
            let damping = match &d.damping {
                Some(name) => Some(pick("damping", name)?),
                None => None,
            };
            Ok(Matrices {
                mass: pick("mass", &d.mass)?,
                stiffness: pick("stiffness", &d.stiffness)?,
                damping,
                dofs,
            })
        }
        (m, _) => Err(vec![FieldError::new(
            path,
            if m.is_some() {
                "give the matrices either as `matrix_market` files or as one `dmig` file, not both"
            } else {
                "the matrices are missing: give `matrix_market` (mass, stiffness, damping files) or `dmig` (file and matrix names)"
            },
        )]),
    }
}

/// Factors from the file's units to SI: (length, mass, time, force).
fn units(u: &Units) -> Result<[f64; 4], String> {
    let pick = |what: &str, v: &str, table: &[(&str, f64)]| {
        table
            .iter()
            .find(|(n, _)| *n == v)
            .map(|(_, f)| *f)
            .ok_or_else(|| {
                let names: Vec<&str> = table.iter().map(|(n, _)| *n).collect();
                format!("{what} unit `{v}` is not one of {}", names.join(", "))
            })
    };
    let l = pick("length", &u.length, &[("m", 1.0), ("mm", 1e-3)])?;
    let m = pick("mass", &u.mass, &[("kg", 1.0), ("t", 1e3), ("g", 1e-3)])?;
    let t = pick("time", &u.time, &[("s", 1.0)])?;
    let f = pick("force", &u.force, &[("N", 1.0), ("mN", 1e-3), ("kN", 1e3)])?;
    let made = m * l / (t * t);
    if (made / f - 1.0).abs() > 1e-12 {
        return Err(format!(
            "mixed units: {} {}/{}^2 is {made:e} N, but the force unit {} is {f:e} N (consistent systems: kg m s N, t mm s N, g mm s mN)",
            u.mass, u.length, u.time, u.force
        ));
    }
    Ok([l, m, t, f])
}

const COMPONENTS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// The coordinate name of DOF `d` of superelement `se`: its `interface` name or the default.
pub fn dof_name(se: &Superelement, d: Dof) -> String {
    se.interface
        .iter()
        .find(|f| f.node == d.node && f.component == d.component)
        .map_or_else(|| default_name(&se.name, d), |f| f.name.clone())
}

fn default_name(se: &str, d: Dof) -> String {
    match d.component {
        0 => format!("{se}_q{}", d.node),
        c => format!("{se}_{}_{}", d.node, COMPONENTS[usize::from(c) - 1]),
    }
}

/// The coordinate name of every DOF: its `interface` name or the default.
fn coordinate_names(
    se: &Superelement,
    dofs: &[Dof],
    path: &str,
) -> Result<Vec<String>, Vec<FieldError>> {
    let mut named: HashMap<Dof, &str> = HashMap::new();
    let mut errors = Vec::new();
    for (j, f) in se.interface.iter().enumerate() {
        let d = Dof {
            node: f.node,
            component: f.component,
        };
        let p = format!("{path}.interface[{j}]");
        if !dofs.contains(&d) {
            errors.push(FieldError::new(
                p,
                format!(
                    "{d} is not a DOF of the superelement ({} lists {} DOFs)",
                    se.dof_map,
                    dofs.len()
                ),
            ));
        } else if named.insert(d, &f.name).is_some() {
            errors.push(FieldError::new(p, format!("{d} is named twice")));
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    Ok(dofs
        .iter()
        .map(|&d| {
            named
                .get(&d)
                .map_or_else(|| default_name(&se.name, d), |n| n.to_string())
        })
        .collect())
}

/// `c_ii += 2 zeta_i sqrt(k_ii m_ii)` on every modal coordinate. The modal block must be
/// diagonal in mass and stiffness (the fixed-interface modes of a Craig-Bampton reduction):
/// otherwise a ratio per coordinate is not a ratio per mode.
fn add_modal_damping(
    e: &mut MatrixElement,
    dofs: &[Dof],
    md: &ModalDamping,
    path: &str,
) -> Result<(), Vec<FieldError>> {
    let fail = |p: String, r: String| Err(vec![FieldError::new(p, r)]);
    let modal: Vec<usize> = (0..dofs.len())
        .filter(|&i| dofs[i].component == 0)
        .collect();
    if let Some(eta) = md.loss_factor {
        return add_loss_factor(e, &modal, md, eta, path);
    }
    if md.transient_band_hz.is_some() {
        return fail(
            format!("{path}.transient_band_hz"),
            "applies to a `loss_factor` only".into(),
        );
    }
    let ratios: Vec<f64> = match (md.ratio, &md.ratios) {
        (Some(z), None) => vec![z; modal.len()],
        (None, Some(list)) if list.len() == modal.len() => list.clone(),
        (None, Some(list)) => {
            return fail(
                format!("{path}.ratios"),
                format!(
                    "{} ratios for {} modal coordinates (scalar points of the DOF map)",
                    list.len(),
                    modal.len()
                ),
            )
        }
        _ => {
            return fail(
                path.into(),
                "give either `ratio` (all modes) or `ratios` (one per modal coordinate)".into(),
            )
        }
    };
    if modal.is_empty() {
        return fail(
            path.into(),
            "the DOF map has no modal coordinate (scalar point, component 0) to damp".into(),
        );
    }
    for (j, z) in ratios.iter().enumerate() {
        if !z.is_finite() || *z < 0.0 || *z >= 1.0 {
            let p = if md.ratio.is_some() {
                format!("{path}.ratio")
            } else {
                format!("{path}.ratios[{j}]")
            };
            return fail(p, format!("a damping ratio is in [0, 1), got {z}"));
        }
    }
    let mass = e.mass.as_ref().expect("a superelement has a mass block");
    let k = &e.stiffness;
    for &a in &modal {
        for &b in &modal {
            let (m_ab, k_ab) = (mass[a][b].abs(), k[a][b].abs());
            let coupled = a != b
                && (m_ab > 1e-9 * (mass[a][a] * mass[b][b]).sqrt()
                    || k_ab > 1e-9 * (k[a][a] * k[b][b]).sqrt());
            if coupled {
                return fail(path.into(), format!("the modal block is not diagonal ({} and {} are coupled): modal damping needs the fixed-interface modes of a Craig-Bampton reduction", dofs[a], dofs[b]));
            }
        }
    }
    let n = dofs.len();
    let c = e.damping.get_or_insert_with(|| vec![vec![0.0; n]; n]);
    for (&i, z) in modal.iter().zip(&ratios) {
        c[i][i] += 2.0 * z * (k[i][i] * mass[i][i]).sqrt();
    }
    Ok(())
}

/// A loss factor on the whole superelement's stiffness, with the band of its transient
/// equivalent (given, or from the lowest to the highest fixed-interface mode).
fn add_loss_factor(
    e: &mut MatrixElement,
    modal: &[usize],
    md: &ModalDamping,
    eta: f64,
    path: &str,
) -> Result<(), Vec<FieldError>> {
    let fail = |p: String, r: String| Err(vec![FieldError::new(p, r)]);
    if md.ratio.is_some() || md.ratios.is_some() {
        return fail(
            path.into(),
            "give either a damping ratio (`ratio`, `ratios`) or a `loss_factor`, not both".into(),
        );
    }
    if !eta.is_finite() || !(0.0..1.0).contains(&eta) {
        return fail(
            format!("{path}.loss_factor"),
            format!("a loss factor is in [0, 1), got {eta}"),
        );
    }
    let band = match md.transient_band_hz {
        Some(b) => {
            if !(b[0].is_finite() && b[1].is_finite() && b[0] > 0.0 && b[1] > b[0]) {
                return fail(
                    format!("{path}.transient_band_hz"),
                    format!("needs two frequencies 0 < f1 < f2 in Hz, got {b:?}"),
                );
            }
            b
        }
        None => {
            let mass = e.mass.as_ref().expect("a superelement has a mass block");
            let f: Vec<f64> = modal
                .iter()
                .map(|&i| (e.stiffness[i][i] / mass[i][i]).sqrt() / (2.0 * std::f64::consts::PI))
                .filter(|f| f.is_finite() && *f > 0.0)
                .collect();
            let lo = f.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = f.iter().copied().fold(0.0, f64::max);
            if f.len() < 2 || hi <= lo {
                return fail(
                    format!("{path}.transient_band_hz"),
                    "is needed: the superelement has fewer than two fixed-interface modes to take the band of the transient's Rayleigh equivalent from".into(),
                );
            }
            [lo, hi]
        }
    };
    e.loss = Some(crate::model::format::LossFactor { eta, band_hz: band });
    Ok(())
}

/// The rows of the output transformation matrix as output points over the superelement's
/// coordinates, in SI: `u_out = L_out T (S^-1 q)` (the matrix maps file-unit DOFs to file-unit
/// outputs).
fn output_points(
    se: &Superelement,
    o: &SuperelementOutputs,
    dir: Option<&Path>,
    dofs: &[Dof],
    coordinates: &[String],
    length: f64,
    path: &str,
) -> Result<Vec<OutputPoint>, Vec<FieldError>> {
    let at = |field: &str, r: String| vec![FieldError::new(format!("{path}.{field}"), r)];
    let rows_text = read(dir, &o.dof_map).map_err(|e| at("dof_map", e.to_string()))?;
    let rows = dofmap::read(&rows_text, &o.dof_map).map_err(|e| at("dof_map", e.to_string()))?;
    if let Some(d) = rows.iter().find(|d| d.component == 0) {
        return Err(at(
            "dof_map",
            format!(
                "{}: {d} is not a displacement an output can be (components 1-6)",
                o.dof_map
            ),
        ));
    }
    let (t, file) = match (&o.matrix, &o.dmig, &se.dmig) {
        (Some(m), None, _) => {
            let text = read(dir, m).map_err(|e| at("matrix", e.to_string()))?;
            let t = mtx::read_rectangular(&text, m).map_err(|e| at("matrix", e.to_string()))?;
            if t.nrows() != rows.len() || t.ncols() != dofs.len() {
                return Err(at("matrix", format!(
                    "{m} is {}x{}; it must be {}x{} (one row per output DOF of {}, one column per DOF of {})",
                    t.nrows(), t.ncols(), rows.len(), dofs.len(), o.dof_map, se.dof_map
                )));
            }
            (t, m.as_str())
        }
        (None, Some(name), Some(d)) => {
            let e = |e: ReadError| at("dmig", e.to_string());
            let text = read(dir, &d.file).map_err(e)?;
            let all = dmig::read(&text, &d.file).map_err(e)?;
            let Some(m) = all.iter().find(|m| m.name.eq_ignore_ascii_case(name)) else {
                return Err(at(
                    "dmig",
                    format!("{} has no DMIG matrix `{name}`", d.file),
                ));
            };
            (
                m.to_rectangular(&rows, dofs, &d.file).map_err(e)?,
                d.file.as_str(),
            )
        }
        (None, Some(_), None) => {
            return Err(at(
                "dmig",
                "names a DMIG matrix, but the superelement has no `dmig` file".into(),
            ))
        }
        _ => {
            return Err(at(
                "matrix",
                "give either `matrix` (Matrix Market) or `dmig` (a matrix of the DMIG file)".into(),
            ))
        }
    };
    if let Some(k) = t.iter().position(|v| !v.is_finite()) {
        let (i, j) = (k % t.nrows(), k / t.nrows());
        return Err(at(
            "matrix",
            format!(
                "{file}: the entry at ({}, {}) is not finite",
                rows[i], dofs[j]
            ),
        ));
    }
    let mut named: HashMap<Dof, &str> = HashMap::new();
    for (j, f) in o.names.iter().enumerate() {
        let d = Dof {
            node: f.node,
            component: f.component,
        };
        if !rows.contains(&d) {
            return Err(at(
                &format!("names[{j}]"),
                format!("{d} is not an output DOF of {}", o.dof_map),
            ));
        }
        named.insert(d, &f.name);
    }
    let translational = |d: &Dof| (1..=3).contains(&d.component);
    let scale = |d: &Dof| if translational(d) { length } else { 1.0 };
    Ok(rows
        .iter()
        .enumerate()
        .map(|(i, d)| OutputPoint {
            name: named.get(d).map_or_else(
                || {
                    format!(
                        "{}_out{}_{}",
                        se.name,
                        d.node,
                        COMPONENTS[usize::from(d.component) - 1]
                    )
                },
                |n| n.to_string(),
            ),
            kind: if translational(d) {
                CoordinateKind::Translational
            } else {
                CoordinateKind::Rotational
            },
            terms: (0..dofs.len())
                .filter(|&j| t[(i, j)] != 0.0)
                .map(|j| Projection {
                    coordinate: coordinates[j].clone(),
                    factor: t[(i, j)] * scale(d) / scale(&dofs[j]),
                })
                .collect(),
        })
        .collect())
}

/// A spider as an output point over the superelement's coordinates.
fn spider_point(
    sp: &Spider,
    dofs: &[Dof],
    coordinates: &[String],
    path: &str,
) -> Result<OutputPoint, Vec<FieldError>> {
    let fail = |field: &str, r: String| Err(vec![FieldError::new(format!("{path}{field}"), r)]);
    if !(1..=3).contains(&sp.component) {
        return fail(
            ".component",
            format!("{} is not a translation (1-3)", sp.component),
        );
    }
    if sp.nodes.is_empty() {
        return fail(".nodes", "at least one node is needed".into());
    }
    let weights = sp
        .weights
        .clone()
        .unwrap_or_else(|| vec![1.0; sp.nodes.len()]);
    if weights.len() != sp.nodes.len() {
        return fail(
            ".weights",
            format!("{} weights for {} nodes", weights.len(), sp.nodes.len()),
        );
    }
    if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
        return fail(
            ".weights",
            format!("a weight is positive and finite, got {w}"),
        );
    }
    let total: f64 = weights.iter().sum();
    let mut terms = Vec::new();
    for (k, (&node, w)) in sp.nodes.iter().zip(&weights).enumerate() {
        let d = Dof {
            node,
            component: sp.component,
        };
        let Some(i) = dofs.iter().position(|x| *x == d) else {
            return fail(
                &format!(".nodes[{k}]"),
                format!("{d} is not a DOF of the superelement"),
            );
        };
        terms.push(Projection {
            coordinate: coordinates[i].clone(),
            factor: w / total,
        });
    }
    Ok(OutputPoint {
        name: sp.name.clone(),
        kind: CoordinateKind::Translational,
        terms,
    })
}

fn to_model(
    se: &Superelement,
    m: &Matrices,
    names: Vec<String>,
    [l, _, t, f]: [f64; 4],
) -> (Vec<Coordinate>, MatrixElement) {
    // A DOF's displacement and generalised force scales: translation in length, force in
    // force; rotation and modal amplitude in 1, moment (energy per unit) in force x length.
    let (s, g): (Vec<f64>, Vec<f64>) = m
        .dofs
        .iter()
        .map(|d| {
            if (1..=3).contains(&d.component) {
                (l, f)
            } else {
                (1.0, f * l)
            }
        })
        .unzip();
    let convert = |a: &DMatrix<f64>, time_power: i32| -> Vec<Vec<f64>> {
        let tp = t.powi(time_power);
        (0..a.nrows())
            .map(|i| {
                (0..a.ncols())
                    .map(|j| a[(i, j)] * g[i] * tp / s[j])
                    .collect()
            })
            .collect()
    };
    let coordinates = m
        .dofs
        .iter()
        .zip(&names)
        .map(|(d, name)| Coordinate {
            name: name.clone(),
            kind: match d.component {
                0 => CoordinateKind::Modal,
                1..=3 => CoordinateKind::Translational,
                _ => CoordinateKind::Rotational,
            },
            mass: None,
            inertia: None,
            speed_output: Some(false),
        })
        .collect();
    let element = MatrixElement {
        name: se.name.clone(),
        coordinates: names,
        stiffness: convert(&m.stiffness, 0),
        damping: m.damping.as_ref().map(|c| convert(c, 1)),
        mass: Some(convert(&m.mass, 2)),
        parameters: se.parameters.clone(),
        loss: None,
    };
    (coordinates, element)
}
