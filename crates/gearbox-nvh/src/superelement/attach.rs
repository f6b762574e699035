//! A model file's `superelements` section turned into the generic model: each DOF of the DOF map
//! becomes a coordinate (components 1-3 translational, 4-6 rotational, a scalar point modal)
//! and the matrices one matrix element with a mass block, converted to SI from the declared
//! units. Bearings, mounts, meshes and radiators then attach to the interface coordinates by
//! name, like to any other coordinate; validation refuses them on a modal coordinate.

use super::{dmig, dofmap, mtx, Dof, Matrices, ReadError};
use crate::model::format::{
    Coordinate, CoordinateKind, MatrixElement, ModelFile, Superelement, Units,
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
            Ok((coordinates, element)) => {
                spec.coordinates.extend(coordinates);
                spec.matrices.push(element);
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
    out
}

type Expanded = (Vec<Coordinate>, MatrixElement);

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
    Ok(to_model(se, &matrices, names, scale))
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
    crate::files::read_text(&full).map_err(|reason| ReadError::new(file, None, reason))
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

fn to_model(
    se: &Superelement,
    m: &Matrices,
    names: Vec<String>,
    [l, _, t, f]: [f64; 4],
) -> Expanded {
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
    };
    (coordinates, element)
}
