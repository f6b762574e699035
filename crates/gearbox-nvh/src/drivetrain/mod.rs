//! Drivetrain models: shafts (rigid or Timoshenko beams) along z, gears on their nodes, 3-D
//! helical and spur meshes (external and internal), bearings to housing points, and spur
//! planetary stages. A drivetrain file compiles into the generic [`ModelFile`], so modes,
//! sweeps, the transient model and the FMU work on it unchanged. The format, axes and sign
//! conventions are in docs/drivetrain.md.
//!
//! Compilation runs twice: the first pass (every shaft assumed to turn positively about z)
//! gives the speed ratios; the second counts each shaft's torsion in the sense it turns and
//! loads the flank its pinion drives with, so every shaft speed is positive and mesh forces
//! are compressive under drive.

mod beam;
mod check;
mod compile;
pub mod format;
pub mod geometry;
mod planetary;

pub use beam::{cowper_kappa, Section};
pub use compile::{Compiled, Signs, STIFFNESS_PER_WIDTH};
pub use format::DrivetrainFile;

use crate::model::{validate, FieldError, Model, ModelError, ModelFile, Structure};
use std::path::Path;

/// Whether JSON text is a drivetrain file (a top-level object with a `drivetrain` key).
pub fn is_drivetrain(text: &str) -> bool {
    serde_json::from_str::<serde_json::Value>(text)
        .ok()
        .and_then(|v| v.as_object().map(|o| o.contains_key("drivetrain")))
        .unwrap_or(false)
}

/// Parse, compile and check a drivetrain file; `source` names it in errors.
pub fn model_from_json(text: &str, source: &str, dir: Option<&Path>) -> Result<Model, ModelError> {
    let file: DrivetrainFile = crate::model::parse_json(text, source)?;
    from_file_in(&file, source, dir)
}

/// Compile and check a parsed drivetrain file (superelement files relative to the working
/// directory).
pub fn from_file(file: &DrivetrainFile, source: &str) -> Result<Model, ModelError> {
    from_file_in(file, source, None)
}

/// Compile and check a parsed drivetrain file whose superelement and transfer-vector files
/// are relative to `dir`.
pub fn from_file_in(
    file: &DrivetrainFile,
    source: &str,
    dir: Option<&Path>,
) -> Result<Model, ModelError> {
    let invalid = |errors| ModelError::Invalid {
        source: source.to_string(),
        errors,
    };
    let compiled = to_model_file_in(file, dir).map_err(invalid)?;
    Model::new_in(compiled.model, source, dir).map_err(|e| match e {
        ModelError::Invalid { errors, .. } => invalid(remap(errors, &compiled.origin)),
        other => other,
    })
}

/// The generic model of a drivetrain (both passes), or every problem with its drivetrain path.
pub fn to_model_file(file: &DrivetrainFile) -> Result<Compiled, Vec<FieldError>> {
    to_model_file_in(file, None)
}

/// [`to_model_file`] with the superelements' files relative to `dir`; the second pass keeps
/// them unresolved (the model check resolves them).
pub fn to_model_file_in(
    file: &DrivetrainFile,
    dir: Option<&Path>,
) -> Result<Compiled, Vec<FieldError>> {
    let mut first = compile::compile(file, &Signs::default())?;
    // The first pass checks the compiled elements, which may attach to superelement DOFs.
    let problems = crate::superelement::attach::resolve(&mut first.model, dir);
    if !problems.is_empty() {
        return Err(problems);
    }
    let problems = validate::check(&first.model);
    if !problems.is_empty() {
        return Err(remap(problems, &first.origin));
    }
    let (s, problems) = Structure::assemble_checked(&first.model);
    if !problems.is_empty() {
        return Err(remap(problems, &first.origin));
    }
    compile::compile(file, &signs(file, &first.model, &s))
}

/// Rotation senses from the first pass's ratios.
fn signs(file: &DrivetrainFile, model: &ModelFile, s: &Structure) -> Signs {
    let ratio = |name: &str| {
        if s.held.as_deref() == Some(name) {
            return 1.0;
        }
        s.index_of(name).map_or(0.0, |i| s.ratio[i])
    };
    let sense = |r: f64| if r < 0.0 { -1.0 } else { 1.0 };
    let dt = &file.drivetrain;
    let shaft = dt
        .shafts
        .iter()
        .map(|sh| (sh.name.clone(), sense(ratio(&sh.name))))
        .collect();
    // A mesh's pinion turns with its shaft's reference torsion (same shaft, same ratio).
    let mesh_flank = dt
        .meshes
        .iter()
        .zip(&model.meshes)
        .map(|(_, m)| sense(ratio(&m.pinion.coordinate)))
        .collect();
    let stage_flank = dt
        .planetary
        .iter()
        .map(|st| {
            let r = |member: &str| ratio(&format!("{}_{member}", st.name));
            let (sun, carrier, planet) = (r("sun"), r("carrier"), r("p1"));
            (sense(sun - carrier), sense(planet - carrier))
        })
        .collect();
    Signs {
        shaft,
        mesh_flank,
        stage_flank,
    }
}

/// Generic field paths (`matrices[4].stiffness[1][0]`) become the drivetrain field the element
/// comes from, the compiled path kept in the reason.
fn remap(errors: Vec<FieldError>, origin: &[(String, String)]) -> Vec<FieldError> {
    errors
        .into_iter()
        .map(|e| {
            let hit = origin
                .iter()
                .filter(|(generic, _)| {
                    e.path.strip_prefix(generic.as_str()).is_some_and(|rest| {
                        rest.is_empty() || rest.starts_with('.') || rest.starts_with('[')
                    })
                })
                .max_by_key(|(generic, _)| generic.len());
            match hit {
                Some((_, dt)) => FieldError::new(
                    dt.clone(),
                    format!("{} (compiled element `{}`)", e.reason, e.path),
                ),
                None => e,
            }
        })
        .collect()
}
