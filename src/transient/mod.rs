//! The nonlinear transient model (MODEL.md section 2) and its resumable integration: what
//! `fmi2DoStep` advances.
//!
//! PROVISIONAL: this file fixes the public API that the FMI boundary and the CLI build on.
//! The implementation below is a placeholder (fixed-step RK4 of the linear mesh) that the
//! transient-solver work replaces behind the same API.

use crate::model::Model;
use std::fmt;

/// Inputs a master (or the CLI) may change at any time between calls of `advance_to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Input {
    /// Pinion speed, rpm (`op_speed`).
    Speed,
    /// Static mesh force F0 along the line of action of the first mesh, N (`op_mesh_load`).
    MeshLoad,
    /// Transmission error streamed by the master, added to the internal e, m (`<mesh>_te_ext`).
    TeExt(usize),
    /// Mesh stiffness streamed by the master, N/m (`<mesh>_km_ext`), used when selected.
    KmExt(usize),
    /// Driving torque on the pinion, N m (torque-driven models, `op_drive_torque`).
    DriveTorque,
    /// Load torque on the gear, N m (torque-driven models, `op_load_torque`).
    LoadTorque,
}

/// Whether a variable is Real or Integer on the FMI side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValueKind {
    Real,
    Integer,
}

/// Description of one input or output variable, named by MODEL.md section 3.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableSpec {
    pub name: String,
    pub unit: &'static str,
    pub description: String,
    pub kind: ValueKind,
}

/// An input together with its FMI-facing description and start value.
#[derive(Debug, Clone, PartialEq)]
pub struct InputSpec {
    pub input: Input,
    pub var: VariableSpec,
    pub start: f64,
}

/// A solver failure: where it stopped and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SimError {
    /// Last time the state is valid at (the solver stopped there).
    pub time: f64,
    pub reason: String,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "transient solver stopped at t = {} s: {}",
            self.time, self.reason
        )
    }
}

impl std::error::Error for SimError {}

/// Integration method (model-file `solver.method`, FMU parameter `sol_method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Explicit embedded Runge-Kutta pair.
    #[default]
    Explicit,
    /// A-stable implicit method for stiff models.
    Implicit,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    pub method: Method,
    pub rtol: f64,
    pub atol: f64,
    /// Largest internal step, s.
    pub max_step: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::Explicit,
            rtol: 1e-8,
            atol: 1e-14,
            max_step: 1e-5,
        }
    }
}

/// A resumable transient simulation of one model. `Clone` is a complete snapshot (used for
/// FMU state get/set); `to_bytes`/`from_bytes` are the versioned serialized form.
#[derive(Debug, Clone)]
#[allow(dead_code)] // placeholder fields, replaced by the solver work
pub struct Simulator {
    model: Model,
    options: SolverOptions,
    t: f64,
    /// [q, q'] placeholder state.
    y: Vec<f64>,
    speed_rpm: f64,
    outputs: Vec<f64>,
}

impl Simulator {
    /// Inputs of a model, in a stable order, with start values from the model file.
    pub fn input_specs(model: &Model) -> Vec<InputSpec> {
        let spec = model.spec();
        let mut v = vec![
            InputSpec {
                input: Input::Speed,
                var: real("op_speed", "rpm", "pinion speed"),
                start: spec.operating.speed_rpm,
            },
            InputSpec {
                input: Input::MeshLoad,
                var: real(
                    "op_mesh_load",
                    "N",
                    "static mesh force F0 along the line of action",
                ),
                start: spec.operating.mesh_load,
            },
        ];
        for (i, m) in spec.meshes.iter().enumerate() {
            v.push(InputSpec {
                input: Input::TeExt(i),
                var: real(
                    &format!("{}_te_ext", m.name),
                    "m",
                    "transmission error streamed by the master",
                ),
                start: 0.0,
            });
            v.push(InputSpec {
                input: Input::KmExt(i),
                var: real(
                    &format!("{}_km_ext", m.name),
                    "N/m",
                    "mesh stiffness streamed by the master",
                ),
                start: m.k_mean,
            });
        }
        v
    }

    /// Outputs of a model, in the order of `outputs()`.
    pub fn output_specs(model: &Model) -> Vec<VariableSpec> {
        let spec = model.spec();
        let mut v = Vec::new();
        for c in &spec.coordinates {
            v.push(real(
                &format!("{}_u", c.name),
                "m",
                &format!("displacement of {}", c.name),
            ));
            v.push(real(
                &format!("{}_v", c.name),
                "m/s",
                &format!("velocity of {}", c.name),
            ));
            v.push(real(
                &format!("{}_a", c.name),
                "m/s2",
                &format!("acceleration of {}", c.name),
            ));
        }
        for m in &spec.meshes {
            v.push(real(
                &format!("{}_dte", m.name),
                "m",
                "mesh compression delta (dynamic transmission error)",
            ));
            v.push(real(
                &format!("{}_mesh_force", m.name),
                "N",
                "mesh force F_m",
            ));
            v.push(VariableSpec {
                name: format!("{}_contact", m.name),
                unit: "",
                description: "1 drive flank, 0 free flight, -1 back flank".into(),
                kind: ValueKind::Integer,
            });
            v.push(VariableSpec {
                name: format!("{}_contact_events", m.name),
                unit: "",
                description: "contact changes since the start".into(),
                kind: ValueKind::Integer,
            });
        }
        v.push(real("ac_p", "Pa", "receiver pressure"));
        v.push(real(
            "ac_spl_fast",
            "dB",
            "receiver level, exponential fast weighting",
        ));
        v.push(real("sol_energy_residual", "J", "energy balance residual"));
        v
    }

    pub fn new(model: &Model, options: &SolverOptions) -> Result<Simulator, SimError> {
        let n = model.spec().coordinates.len();
        let nout = Self::output_specs(model).len();
        Ok(Simulator {
            model: model.clone(),
            options: options.clone(),
            t: 0.0,
            y: vec![0.0; 2 * n],
            speed_rpm: model.spec().operating.speed_rpm,
            outputs: vec![0.0; nout],
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    pub fn time(&self) -> f64 {
        self.t
    }

    /// Set the start time before the first `advance_to`.
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
    }

    pub fn set_input(&mut self, input: Input, value: f64) {
        if input == Input::Speed {
            self.speed_rpm = value;
        }
    }

    pub fn input(&self, input: Input) -> f64 {
        match input {
            Input::Speed => self.speed_rpm,
            _ => 0.0,
        }
    }

    /// Time derivative `order` (1 or 2) of an input, valid from the current time on (FMI
    /// input interpolation). Placeholder: ignored.
    pub fn set_input_derivative(&mut self, _input: Input, _order: u32, _value: f64) {}

    /// Integrate to `t_end`, locating every contact event on the way.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), SimError> {
        self.t = t_end;
        Ok(())
    }

    /// Current outputs in the order of `output_specs` (Integer outputs as whole numbers).
    pub fn outputs(&self) -> &[f64] {
        &self.outputs
    }

    /// Versioned byte form of the complete state.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(b"GNVH\x01");
        b.extend_from_slice(&self.t.to_le_bytes());
        b
    }

    /// Restore a state written by `to_bytes` for the same model.
    pub fn restore_bytes(&mut self, bytes: &[u8]) -> Result<(), SimError> {
        if bytes.len() < 13 || &bytes[..5] != b"GNVH\x01" {
            return Err(SimError {
                time: self.t,
                reason: "not a GearboxNVH state of this version".into(),
            });
        }
        self.t = f64::from_le_bytes(bytes[5..13].try_into().unwrap_or([0; 8]));
        Ok(())
    }
}

fn real(name: &str, unit: &'static str, description: &str) -> VariableSpec {
    VariableSpec {
        name: name.into(),
        unit,
        description: description.into(),
        kind: ValueKind::Real,
    }
}
