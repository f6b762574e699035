//! The physics definition: the model file format, its validation, named parameters and the
//! assembled matrices. No FFI and no I/O beyond reading the file.

pub mod error;
pub mod format;
pub mod kinematics;
pub mod params;
pub mod statics;
pub mod structure;
pub mod validate;

pub use error::{FieldError, ModelError};
pub use format::ModelFile;
pub use structure::Structure;

use crate::linalg::generalized_symmetric_eigen;
use std::path::Path;

/// The seed benchmark, shipped as a model file and used wherever no model is named.
pub const BENCHMARK_JSON: &str = include_str!("../../../../models/benchmark.json");

/// A model file that has passed every check: names resolve, values are meaningful and the
/// linearised stiffness has no rigid-body mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    spec: ModelFile,
}

impl Model {
    /// The seed benchmark (the default model).
    pub fn benchmark() -> Model {
        Model::from_json(BENCHMARK_JSON, "<built-in benchmark>")
            .expect("the shipped benchmark model is valid (checked by tests)")
    }

    /// Read and check a model file.
    pub fn load(path: &Path) -> Result<Model, ModelError> {
        let source = path.display().to_string();
        let text = crate::files::read_text(path).map_err(|reason| ModelError::Io {
            source: source.clone(),
            reason,
        })?;
        Model::from_json_in(&text, &source, path.parent())
    }

    /// Parse and check JSON text; `source` names it in errors. A top-level `drivetrain` key
    /// makes it a drivetrain file, compiled into the generic model (`crate::drivetrain`).
    /// Superelement files are read relative to the working directory.
    pub fn from_json(text: &str, source: &str) -> Result<Model, ModelError> {
        Model::from_json_in(text, source, None)
    }

    /// [`Self::from_json`] for text from a file in `dir`: superelement files are relative to it.
    pub fn from_json_in(text: &str, source: &str, dir: Option<&Path>) -> Result<Model, ModelError> {
        if crate::drivetrain::is_drivetrain(text) {
            return crate::drivetrain::model_from_json(text, source, dir);
        }
        let spec: ModelFile = parse_json(text, source)?;
        Model::new_in(spec, source, dir)
    }

    /// Check a model file built in code (superelement files relative to the working directory).
    pub fn new(spec: ModelFile, source: &str) -> Result<Model, ModelError> {
        Model::new_in(spec, source, None)
    }

    /// Resolve the superelements (files relative to `dir`), then check.
    pub fn new_in(
        mut spec: ModelFile,
        source: &str,
        dir: Option<&Path>,
    ) -> Result<Model, ModelError> {
        let mut errors = crate::superelement::attach::resolve(&mut spec, dir);
        errors.extend(crate::analysis::atv::resolve(&mut spec, dir));
        if !errors.is_empty() {
            return Err(ModelError::Invalid {
                source: source.to_string(),
                errors,
            });
        }
        errors = validate::check(&spec);
        if errors.is_empty() {
            let (structure, problems) = Structure::assemble_checked(&spec);
            errors.extend(problems);
            if errors.is_empty() {
                errors.extend(singular_mass(&structure));
            }
            // An ill-conditioned pair of matrices makes soft modes look rigid: say so first.
            if errors.is_empty() {
                errors.extend(ill_conditioned(&structure));
            }
            if errors.is_empty() {
                errors.extend(rigid_body_modes(&structure));
            }
        }
        if errors.is_empty() {
            Ok(Model { spec })
        } else {
            Err(ModelError::Invalid {
                source: source.to_string(),
                errors,
            })
        }
    }

    pub fn spec(&self) -> &ModelFile {
        &self.spec
    }

    /// The linear model at the static operating point (what modes, sweeps and campaigns
    /// analyse); [`Structure::assemble`] is the file's structure with bearings as written.
    pub fn structure(&self) -> Structure {
        Structure::linearized(&self.spec)
    }

    /// A copy with one named parameter changed, checked again.
    pub fn with_parameter(&self, name: &str, value: f64) -> Result<Model, ModelError> {
        let param = params::find(&self.spec, name).ok_or_else(|| ModelError::Invalid {
            source: self.spec.name.clone(),
            errors: vec![FieldError::new(name, "no such parameter in this model")],
        })?;
        params::check(&param, value).map_err(|e| ModelError::Invalid {
            source: self.spec.name.clone(),
            errors: vec![FieldError::new(name, e)],
        })?;
        let mut spec = self.spec.clone();
        params::set(&mut spec, param.target, value);
        Model::new(spec, &self.spec.name)
    }

    /// A copy with a value changed without re-checking: for sampling loops whose values are
    /// known to be positive multiples of valid ones.
    pub(crate) fn with_target_unchecked(&self, target: params::Target, value: f64) -> Model {
        let mut spec = self.spec.clone();
        params::set(&mut spec, target, value);
        Model { spec }
    }

    pub fn parameter(&self, name: &str) -> Option<f64> {
        params::find(&self.spec, name).map(|p| params::get(&self.spec, p.target))
    }
}

/// Deserialize JSON text, errors with their field path (`meshes[1].k_mean`).
pub(crate) fn parse_json<T: serde::de::DeserializeOwned>(
    text: &str,
    source: &str,
) -> Result<T, ModelError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let inner = e.inner();
        let path = e.path().to_string();
        match inner.classify() {
            serde_json::error::Category::Data => ModelError::Invalid {
                source: source.to_string(),
                errors: vec![FieldError::new(
                    if path == "." {
                        "(top level)".into()
                    } else {
                        path
                    },
                    strip_position(&inner.to_string()),
                )],
            },
            _ => ModelError::Syntax {
                source: source.to_string(),
                line: inner.line(),
                column: inner.column(),
                reason: strip_position(&inner.to_string()),
            },
        }
    })
}

/// serde_json appends " at line L column C"; the path already says where.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// The mass matrix must be positive definite (every coordinate has inertia; a superelement's
/// mass block may leave none out). Names the coordinate with the smallest diagonal share of
/// the failing direction.
fn singular_mass(s: &Structure) -> Vec<FieldError> {
    if s.m.clone().cholesky().is_some() {
        return Vec::new();
    }
    let eig = nalgebra::SymmetricEigen::new(s.m.clone());
    let (k, min) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, v)| (k, *v))
        .unwrap_or((0, 0.0));
    let dominant = eig.eigenvectors.column(k).iamax();
    vec![FieldError::new(
        "coordinates",
        format!(
            "the mass matrix is not positive definite (eigenvalue {min:e}, its direction largest at coordinate {}): every coordinate needs mass, from itself or from a matrix element",
            s.names.get(dominant).map_or("?", String::as_str)
        ),
    )]
}

/// Largest spread of the diagonal stiffness-to-mass ratios (squared frequency scales) that the
/// rigid-body check below resolves: it calls an eigenvalue rigid below 1e-10 of the largest.
const RATIO_SPREAD_MAX: f64 = 1e10;

/// The matrices are ill-conditioned when the diagonal ratios `k_ii/m_ii` of the coordinates
/// that have a stiffness span more than [`RATIO_SPREAD_MAX`]: the softest and the stiffest
/// coordinate are named with their values.
fn ill_conditioned(s: &Structure) -> Vec<FieldError> {
    let k = s.k_total();
    let ratios: Vec<(usize, f64)> = (0..s.dof())
        .filter(|&j| k[(j, j)] > 0.0 && s.m[(j, j)] > 0.0)
        .map(|j| (j, k[(j, j)] / s.m[(j, j)]))
        .collect();
    let by = |a: &&(usize, f64), b: &&(usize, f64)| a.1.total_cmp(&b.1);
    let (Some(lo), Some(hi)) = (ratios.iter().min_by(by), ratios.iter().max_by(by)) else {
        return Vec::new();
    };
    if hi.1 <= RATIO_SPREAD_MAX * lo.1 {
        return Vec::new();
    }
    let describe = |&(j, r): &(usize, f64)| {
        let mass = match s.kinds[j] {
            format::CoordinateKind::Translational => "mass",
            format::CoordinateKind::Rotational => "inertia",
            format::CoordinateKind::Modal => "modal mass",
        };
        format!(
            "{} (stiffness {:e}, {mass} {:e}, ratio {r:e})",
            s.names[j],
            k[(j, j)],
            s.m[(j, j)]
        )
    };
    vec![FieldError::new(
        "coordinates",
        format!(
            "the stiffness and mass matrices are ill-conditioned: the diagonal stiffness/mass ratios span {:e} (beyond {RATIO_SPREAD_MAX:e}), from {} to {}; a value of one of them is out of proportion",
            hi.1 / lo.1,
            describe(lo),
            describe(hi)
        ),
    )]
}

/// Rigid-body modes of the linearised stiffness (meshes at their mean stiffness): each one is
/// reported with the coordinates that move in it. A torque-driven train turns freely: its one
/// rigid rotation (the ratio chain) is allowed, any other rigid-body mode is not.
fn rigid_body_modes(s: &Structure) -> Vec<FieldError> {
    let free_rotation_ok = s.free_rotation && s.held.is_none();
    let k = s.k_total();
    // Without an eigenvalue near zero there is nothing to name: a factorisation decides it
    // (a large superelement's model would otherwise need its full eigen-solution here).
    if crate::linalg::no_eigenvalue_below(&k, &s.m, 1e-10) == Some(true) {
        return Vec::new();
    }
    let Some((values, vectors)) = generalized_symmetric_eigen(&k, &s.m) else {
        return vec![FieldError::new(
            "coordinates",
            "mass matrix is not positive definite",
        )];
    };
    let scale = values
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()))
        .max(1e-300);
    let mut out = Vec::new();
    let mut seen_rotation = false;
    for (i, &lambda) in values.iter().enumerate() {
        if lambda > 1e-10 * scale {
            continue;
        }
        let col = vectors.column(i);
        let peak = col.amax();
        let moving: Vec<&str> = (0..s.dof())
            .filter(|&j| col[j].abs() > 0.05 * peak)
            .map(|j| s.names[j].as_str())
            .collect();
        let rotational_only = (0..s.dof())
            .filter(|&j| col[j].abs() > 1e-6 * peak)
            .all(|j| s.kinds[j] == format::CoordinateKind::Rotational);
        if free_rotation_ok && rotational_only && !std::mem::replace(&mut seen_rotation, true) {
            continue;
        }
        out.push(FieldError::new(
            "springs",
            format!(
                "stiffness matrix is singular: rigid-body mode of {} (unsupported: connect them to ground through a spring or bearing)",
                moving.join(", ")
            ),
        ));
    }
    out
}
