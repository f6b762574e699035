//! Named scalar parameters of a model file. The names are generated from element names by the
//! rules of docs/model.md section 3; variations, the CLI and the FMU all address values through them.

use super::format::*;
use crate::transient::{Input, ValueKind};

/// Which value of the model file a parameter reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    Mass(usize),
    Inertia(usize),
    Spring(usize),
    Damper(usize),
    RayleighAlpha,
    RayleighBeta,
    Mesh(usize, MeshField),
    Bearing(usize, BearingField),
    Speed,
    MeshLoad,
    DriveTorque,
    LoadTorque,
    SolverMethod,
    SolverRtol,
    SolverAtol,
    SolverMaxStep,
    SolverModalCutoff,
    Density,
    SoundSpeed,
    RadiatorArea(usize),
    ReceiverDistance(usize),
    /// Matrix element `.0`, its scale parameter `.1`.
    MatrixScale(usize, usize),
}

/// The units a scale parameter may declare.
pub const SCALE_UNITS: [&str; 7] = ["N/m", "N.m/rad", "kg", "kg.m2", "N.s/m", "N.m.s/rad", "1"];

pub fn scale_unit(unit: &str) -> Option<&'static str> {
    SCALE_UNITS.iter().copied().find(|u| *u == unit)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshField {
    KMean,
    Damping,
    Backlash,
    ForceAmp,
    TeMean,
    TeAmp(usize),
    TePhase(usize),
    KmRel(usize),
    KmPhase(usize),
    /// 0 internal stiffness, 1 the streamed input `<mesh>_km_ext`.
    KmSource,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BearingField {
    Stiffness,
    Damping,
    Clearance,
    Exponent,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub unit: &'static str,
    pub description: String,
    pub target: Target,
    /// Real, or Integer for a choice (the solver method).
    pub kind: ValueKind,
    /// Inclusive range of legal values, where one is declared.
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The value must be > 0 (tolerances, step sizes).
    pub positive: bool,
    /// The start value of this transient input: a host with inputs (the FMU) exposes the input
    /// and not the parameter.
    pub input: Option<Input>,
}

fn p(name: String, unit: &'static str, description: String, target: Target) -> Parameter {
    Parameter {
        name,
        unit,
        description,
        target,
        kind: ValueKind::Real,
        min: None,
        max: None,
        positive: false,
        input: None,
    }
}

impl Parameter {
    fn input(mut self, input: Input) -> Parameter {
        self.input = Some(input);
        self
    }

    fn integer(mut self, min: i32, max: i32) -> Parameter {
        self.kind = ValueKind::Integer;
        self.min = Some(f64::from(min));
        self.max = Some(f64::from(max));
        self
    }

    fn positive(mut self) -> Parameter {
        self.positive = true;
        self
    }

    fn non_negative(mut self) -> Parameter {
        self.min = Some(0.0);
        self
    }
}

/// Whether the load torque acts (the input `op_load_torque`): every torque drive, and a speed
/// drive of a train with a rotational input, whose output shaft it loads.
pub fn has_load_torque(model: &ModelFile) -> bool {
    let op = &model.operating;
    let input = op
        .input
        .as_deref()
        .or_else(|| model.meshes.first().map(|m| m.pinion.coordinate.as_str()));
    let rotational = |name: &str| {
        model
            .coordinates
            .iter()
            .any(|c| c.name == name && c.kind == super::format::CoordinateKind::Rotational)
    };
    op.drive == Drive::Torque || input.is_some_and(rotational)
}

/// Every parameter of the model, in a stable order.
pub fn parameters(model: &ModelFile) -> Vec<Parameter> {
    let mut out = Vec::new();
    let speed = p(
        "op_speed".into(),
        "rpm",
        "pinion speed".into(),
        Target::Speed,
    );
    // Prescribed speed: the input op_speed; torque-driven: the initial speed, a parameter.
    out.push(match model.operating.drive {
        Drive::Speed => speed.input(Input::Speed),
        Drive::Torque => speed,
    });
    out.push(
        p(
            "op_mesh_load".into(),
            "N",
            "static mesh force F0 along the line of action".into(),
            Target::MeshLoad,
        )
        .input(Input::MeshLoad),
    );
    if model.operating.drive == Drive::Torque {
        out.push(
            p(
                "op_drive_torque".into(),
                "N.m",
                "driving torque on the input shaft".into(),
                Target::DriveTorque,
            )
            .input(Input::DriveTorque),
        );
    }
    if has_load_torque(model) {
        out.push(
            p(
                "op_load_torque".into(),
                "N.m",
                "load torque on the output shaft".into(),
                Target::LoadTorque,
            )
            .input(Input::LoadTorque),
        );
    }
    solver_parameters(&mut out);
    // A superelement's DOFs have their mass in its matrix element (its scale parameters).
    let own_mass = |c: &Coordinate| c.mass.or(c.inertia).is_some();
    for (i, c) in model.coordinates.iter().enumerate() {
        if !own_mass(c) {
            continue;
        }
        out.push(match c.kind {
            CoordinateKind::Translational | CoordinateKind::Modal => p(
                format!("{}_mass", c.name),
                "kg",
                format!("mass of coordinate {}", c.name),
                Target::Mass(i),
            ),
            CoordinateKind::Rotational => p(
                format!("{}_inertia", c.name),
                "kg.m2",
                format!("inertia of coordinate {}", c.name),
                Target::Inertia(i),
            ),
        });
    }
    for (i, e) in model.matrices.iter().enumerate() {
        for (j, sp) in e.parameters.iter().enumerate() {
            let text = if sp.description.is_empty() {
                format!("{:?} of matrix element {}", sp.block, e.name).to_lowercase()
            } else {
                sp.description.clone()
            };
            out.push(
                p(
                    sp.name.clone(),
                    scale_unit(&sp.unit).unwrap_or("1"),
                    text,
                    Target::MatrixScale(i, j),
                )
                .positive(),
            );
        }
    }
    for (i, s) in model.springs.iter().enumerate() {
        let unit = stiffness_unit(model, &s.from);
        let d = format!("stiffness between {} and {}", s.from, s.to);
        out.push(p(s.name.clone(), unit, d, Target::Spring(i)));
    }
    for (i, d) in model.dampers.iter().enumerate() {
        let text = format!("viscous damping between {} and {}", d.from, d.to);
        out.push(p(d.name.clone(), "N.s/m", text, Target::Damper(i)));
    }
    out.push(p(
        "hsg_alpha".into(),
        "1/s",
        "Rayleigh mass-proportional damping".into(),
        Target::RayleighAlpha,
    ));
    out.push(p(
        "hsg_beta".into(),
        "s",
        "Rayleigh stiffness-proportional damping".into(),
        Target::RayleighBeta,
    ));
    for (i, m) in model.meshes.iter().enumerate() {
        mesh_parameters(&mut out, i, m);
    }
    for (i, b) in model.bearings.iter().enumerate() {
        bearing_parameters(&mut out, i, b);
    }
    if let Some(a) = &model.acoustics {
        out.push(p(
            "ac_rho".into(),
            "kg/m3",
            "density of the acoustic medium".into(),
            Target::Density,
        ));
        out.push(p(
            "ac_c".into(),
            "m/s",
            "speed of sound".into(),
            Target::SoundSpeed,
        ));
        for (i, r) in a.radiators.iter().enumerate() {
            let d = format!("radiating area driven by {}", r.coordinate);
            out.push(p(
                format!("{}_area", r.name),
                "m2",
                d,
                Target::RadiatorArea(i),
            ));
        }
        for (i, r) in a.receivers.iter().enumerate() {
            let d = format!("distance of receiver {} from the radiators", r.name);
            out.push(p(
                format!("{}_distance", r.name),
                "m",
                d,
                Target::ReceiverDistance(i),
            ));
        }
    }
    out
}

fn solver_parameters(out: &mut Vec<Parameter>) {
    out.push(
        p(
            "sol_method".into(),
            "1",
            "transient method: 0 explicit DOP853, 1 implicit TR-BDF2, 2 exponential (linear models)"
                .into(),
            Target::SolverMethod,
        )
        .integer(0, 2),
    );
    out.push(
        p(
            "sol_rtol".into(),
            "1",
            "relative tolerance of the transient solver".into(),
            Target::SolverRtol,
        )
        .positive(),
    );
    out.push(
        p(
            "sol_atol".into(),
            "m",
            "absolute tolerance of the transient solver".into(),
            Target::SolverAtol,
        )
        .positive(),
    );
    out.push(
        p(
            "sol_max_step".into(),
            "s",
            "largest internal step of the transient solver".into(),
            Target::SolverMaxStep,
        )
        .positive(),
    );
    out.push(p(
        "sol_modal_cutoff".into(),
        "Hz",
        "modal coordinates: cut-off of the transient's reduced basis (the linearized model's modes below it and the static corrections of every loaded direction); 0 integrates the model's own coordinates".into(),
        Target::SolverModalCutoff,
    ).non_negative());
}

fn stiffness_unit(model: &ModelFile, coord: &str) -> &'static str {
    let rotational = model
        .coordinates
        .iter()
        .any(|c| c.name == coord && c.kind == CoordinateKind::Rotational);
    if rotational {
        "N.m/rad"
    } else {
        "N/m"
    }
}

fn mesh_parameters(out: &mut Vec<Parameter>, i: usize, m: &Mesh) {
    let n = &m.name;
    let t = |f| Target::Mesh(i, f);
    out.push(p(
        format!("{n}_k_mean"),
        "N/m",
        "mean mesh stiffness k_bar".into(),
        t(MeshField::KMean),
    ));
    out.push(
        p(
            format!("{n}_km_source"),
            "1",
            "mesh stiffness source in the transient: 0 internal, 1 the streamed input km_ext"
                .into(),
            t(MeshField::KmSource),
        )
        .integer(0, 1),
    );
    out.push(p(
        format!("{n}_c_mesh"),
        "N.s/m",
        "mesh damping c_m".into(),
        t(MeshField::Damping),
    ));
    out.push(p(
        format!("{n}_backlash"),
        "m",
        "total backlash b".into(),
        t(MeshField::Backlash),
    ));
    out.push(p(
        format!("{n}_force_amp"),
        "N",
        "equivalent harmonic mesh force (peak)".into(),
        t(MeshField::ForceAmp),
    ));
    out.push(p(
        format!("{n}_te_mean"),
        "m",
        "mean transmission error e0".into(),
        t(MeshField::TeMean),
    ));
    for h in 0..m.transmission_error.harmonics.len() {
        let k = h + 1;
        out.push(p(
            format!("{n}_te_amp[{k}]"),
            "m",
            format!("TE amplitude, mesh harmonic {k}"),
            t(MeshField::TeAmp(h)),
        ));
        out.push(p(
            format!("{n}_te_phase[{k}]"),
            "rad",
            format!("TE phase, mesh harmonic {k}"),
            t(MeshField::TePhase(h)),
        ));
    }
    for h in 0..m.stiffness_variation.harmonics.len() {
        let k = h + 1;
        out.push(p(
            format!("{n}_km_rel[{k}]"),
            "1",
            format!("relative mesh-stiffness amplitude, harmonic {k}"),
            t(MeshField::KmRel(h)),
        ));
        out.push(p(
            format!("{n}_km_phase[{k}]"),
            "rad",
            format!("mesh-stiffness phase, harmonic {k}"),
            t(MeshField::KmPhase(h)),
        ));
    }
}

fn bearing_parameters(out: &mut Vec<Parameter>, i: usize, b: &Bearing) {
    let n = &b.name;
    let t = |f| Target::Bearing(i, f);
    out.push(p(
        format!("{n}_k"),
        "N/m",
        "bearing stiffness k (F = k d^n)".into(),
        t(BearingField::Stiffness),
    ));
    out.push(p(
        format!("{n}_c"),
        "N.s/m",
        "bearing damping".into(),
        t(BearingField::Damping),
    ));
    out.push(p(
        format!("{n}_clearance"),
        "m",
        "radial clearance".into(),
        t(BearingField::Clearance),
    ));
    out.push(p(
        format!("{n}_exponent"),
        "1",
        "load exponent n".into(),
        t(BearingField::Exponent),
    ));
}

/// Check a value for a parameter before [`set`] writes it: finite, and for a choice (an Integer
/// parameter) one of its codes; the message names the parameter, the value and what is allowed.
pub fn check(p: &Parameter, v: f64) -> Result<(), String> {
    if !v.is_finite() {
        return Err(format!("{} = {v} is not a finite number", p.name));
    }
    if p.kind == ValueKind::Integer {
        let (lo, hi) = (p.min.unwrap_or(v), p.max.unwrap_or(v));
        if v.fract() != 0.0 || v < lo || v > hi {
            return Err(format!(
                "{} = {v} is not allowed: the allowed values are {} ({})",
                p.name,
                allowed_codes(lo, hi),
                p.description
            ));
        }
    }
    if p.positive && v <= 0.0 {
        return Err(format!("{} = {v} must be greater than zero", p.name));
    }
    Ok(())
}

/// `0, 1, 2`: the codes of a choice from `lo` to `hi`.
pub fn allowed_codes(lo: f64, hi: f64) -> String {
    let (lo, hi) = (lo as i64, hi as i64);
    let codes: Vec<String> = (lo..=hi).map(|c| c.to_string()).collect();
    codes.join(", ")
}

/// Find a parameter by name.
pub fn find(model: &ModelFile, name: &str) -> Option<Parameter> {
    parameters(model).into_iter().find(|p| p.name == name)
}

/// Read a parameter's value.
pub fn get(model: &ModelFile, target: Target) -> f64 {
    match target {
        Target::Mass(i) => model.coordinates[i].mass.unwrap_or(0.0),
        Target::Inertia(i) => model.coordinates[i].inertia.unwrap_or(0.0),
        Target::Spring(i) => model.springs[i].stiffness,
        Target::Damper(i) => model.dampers[i].damping,
        Target::RayleighAlpha => model.rayleigh.alpha,
        Target::RayleighBeta => model.rayleigh.beta,
        Target::Mesh(i, f) => get_mesh(&model.meshes[i], f, model.rayleigh.beta),
        Target::Bearing(i, f) => {
            let b = &model.bearings[i];
            match f {
                BearingField::Stiffness => b.stiffness,
                BearingField::Damping => b.damping,
                BearingField::Clearance => b.clearance,
                BearingField::Exponent => b.exponent,
            }
        }
        Target::Speed => model.operating.speed_rpm,
        Target::MeshLoad => model.operating.mesh_load,
        Target::DriveTorque => model.operating.drive_torque,
        Target::LoadTorque => model.operating.load_torque,
        Target::SolverMethod => f64::from(model.solver.method.code()),
        Target::SolverRtol => model.solver.rtol,
        Target::SolverAtol => model.solver.atol,
        Target::SolverMaxStep => model.solver.max_step,
        Target::SolverModalCutoff => model.solver.modal_cutoff,
        Target::Density => acoustics(model).map_or(0.0, |a| a.density),
        Target::SoundSpeed => acoustics(model).map_or(0.0, |a| a.sound_speed),
        Target::RadiatorArea(i) => acoustics(model).map_or(0.0, |a| a.radiators[i].area),
        Target::ReceiverDistance(i) => acoustics(model).map_or(0.0, |a| a.receivers[i].distance),
        Target::MatrixScale(i, j) => model.matrices[i].parameters[j].value,
    }
}

fn acoustics(model: &ModelFile) -> Option<&Acoustics> {
    model.acoustics.as_ref()
}

fn get_mesh(m: &Mesh, f: MeshField, beta: f64) -> f64 {
    match f {
        MeshField::KMean => m.k_mean,
        MeshField::Damping => m.damping.unwrap_or(beta * m.k_mean),
        MeshField::Backlash => m.backlash,
        MeshField::ForceAmp => m.excitation.force_amp,
        MeshField::TeMean => m.transmission_error.mean,
        MeshField::TeAmp(h) => m.transmission_error.harmonics[h].amp,
        MeshField::TePhase(h) => m.transmission_error.harmonics[h].phase,
        MeshField::KmRel(h) => m.stiffness_variation.harmonics[h].amp,
        MeshField::KmPhase(h) => m.stiffness_variation.harmonics[h].phase,
        MeshField::KmSource => match m.stiffness_source {
            StiffnessSource::Internal => 0.0,
            StiffnessSource::External => 1.0,
        },
    }
}

/// Write a parameter's value. A value from a user is checked first ([`check`]), and the
/// model re-validated.
pub fn set(model: &mut ModelFile, target: Target, v: f64) {
    match target {
        Target::Mass(i) => model.coordinates[i].mass = Some(v),
        Target::Inertia(i) => model.coordinates[i].inertia = Some(v),
        Target::Spring(i) => model.springs[i].stiffness = v,
        Target::Damper(i) => model.dampers[i].damping = v,
        Target::RayleighAlpha => model.rayleigh.alpha = v,
        Target::RayleighBeta => model.rayleigh.beta = v,
        Target::Mesh(i, f) => set_mesh(&mut model.meshes[i], f, v),
        Target::Bearing(i, f) => {
            let b = &mut model.bearings[i];
            match f {
                BearingField::Stiffness => b.stiffness = v,
                BearingField::Damping => b.damping = v,
                BearingField::Clearance => b.clearance = v,
                BearingField::Exponent => b.exponent = v,
            }
        }
        Target::Speed => model.operating.speed_rpm = v,
        Target::MeshLoad => model.operating.mesh_load = v,
        Target::DriveTorque => model.operating.drive_torque = v,
        Target::LoadTorque => model.operating.load_torque = v,
        // Codes were checked (`check`); only an unchecked caller gets the default method.
        Target::SolverMethod => {
            model.solver.method = [1.0, 2.0]
                .contains(&v)
                .then(|| crate::ode::Method::from_code(v as i64))
                .flatten()
                .unwrap_or_default()
        }
        Target::SolverRtol => model.solver.rtol = v,
        Target::SolverAtol => model.solver.atol = v,
        Target::SolverMaxStep => model.solver.max_step = v,
        Target::SolverModalCutoff => model.solver.modal_cutoff = v,
        Target::MatrixScale(i, j) => scale_block(&mut model.matrices[i], j, v),
        Target::Density
        | Target::SoundSpeed
        | Target::RadiatorArea(_)
        | Target::ReceiverDistance(_) => {
            if let Some(a) = model.acoustics.as_mut() {
                match target {
                    Target::Density => a.density = v,
                    Target::SoundSpeed => a.sound_speed = v,
                    Target::RadiatorArea(i) => a.radiators[i].area = v,
                    Target::ReceiverDistance(i) => a.receivers[i].distance = v,
                    _ => {}
                }
            }
        }
    }
}

/// Scale the block of parameter `j` by `v / value` and record `v`. Another parameter of the
/// same block is scaled with it (both describe the block as it now is).
fn scale_block(e: &mut MatrixElement, j: usize, v: f64) {
    let sp = &e.parameters[j];
    let (block, factor) = (sp.block, v / sp.value);
    let data = match block {
        Block::Mass => e.mass.as_mut(),
        Block::Stiffness => Some(&mut e.stiffness),
        Block::Damping => e.damping.as_mut(),
    };
    if let Some(rows) = data {
        rows.iter_mut().flatten().for_each(|x| *x *= factor);
    }
    for other in e.parameters.iter_mut().filter(|o| o.block == block) {
        other.value *= factor;
    }
    e.parameters[j].value = v;
}

fn set_mesh(m: &mut Mesh, f: MeshField, v: f64) {
    match f {
        MeshField::KMean => m.k_mean = v,
        MeshField::Damping => m.damping = Some(v),
        MeshField::Backlash => m.backlash = v,
        MeshField::ForceAmp => m.excitation.force_amp = v,
        MeshField::TeMean => m.transmission_error.mean = v,
        MeshField::TeAmp(h) => m.transmission_error.harmonics[h].amp = v,
        MeshField::TePhase(h) => m.transmission_error.harmonics[h].phase = v,
        MeshField::KmRel(h) => m.stiffness_variation.harmonics[h].amp = v,
        MeshField::KmPhase(h) => m.stiffness_variation.harmonics[h].phase = v,
        MeshField::KmSource => {
            m.stiffness_source = if v == 1.0 {
                StiffnessSource::External
            } else {
                StiffnessSource::Internal
            }
        }
    }
}
