//! The FMU's variable table: declared once, generated from the model (named parameters,
//! transient inputs and outputs, solver controls). Both the get/set dispatch of the instance
//! and `modelDescription.xml` are generated from this table, so they cannot disagree.
//!
//! Every attribute comes from where the variable is declared: inputs and outputs from
//! `Simulator::input_specs`/`output_specs` (kind, role, derivative links), parameters from
//! `model::params` (kind, range, whether an operating value is an input); nothing is inferred
//! from a name.
//!
//! Value references are the 1-based position in the table (one namespace for all types),
//! so they are stable for a given model file. Order: inputs, model parameters (the solver
//! controls among them), outputs, then the excitation parameters of each mesh (`<mesh>_excitation_source`,
//! `<mesh>_excitation_file`; appended last so the earlier references did not move).

use fmi2_cs::{IntegerType, ScalarVariable};
use gearbox_nvh::model::params::{self, Target};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Input, Role, Simulator, ValueKind};

pub use fmi2_cs::{Causality, Initial, VarType, Variability};

/// What a variable reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    /// A named model parameter (`model::params`).
    Param(Target),
    /// A transient input; the index is into `Simulator::input_specs`.
    Input(usize, Input),
    /// A transient output; the index is into `Simulator::outputs()`.
    Output(usize),
    /// `<mesh>_excitation_source` of mesh `i` (Integer, see [`ExcitationSource`]).
    ExcitationSource(usize),
    /// `<mesh>_excitation_file` of mesh `i` (String: a descriptor path).
    ExcitationFile(usize),
}

/// The Integer types of the TypeDefinitions, in the order they are written.
pub const CONTACT_STATE: IntegerType = IntegerType {
    name: "ContactState",
    description: "1 drive flank, 0 free flight, -1 back flank",
    min: -1,
    max: Some(1),
};
pub const EVENT_COUNT: IntegerType = IntegerType {
    name: "EventCount",
    description: "number of contact changes",
    min: 0,
    max: None,
};
pub const SOLVER_METHOD: IntegerType = IntegerType {
    name: "SolverMethod",
    description:
        "0 explicit Runge-Kutta pair, 1 A-stable implicit method, 2 exponential integrator",
    min: 0,
    max: Some(2),
};
pub const EXCITATION_SOURCE: IntegerType = IntegerType {
    name: "ExcitationSource",
    description: "-1 automatic, 0 Fourier series, 1 descriptor table, 2 streamed inputs",
    min: -1,
    max: Some(2),
};
pub const STIFFNESS_SOURCE: IntegerType = IntegerType {
    name: "StiffnessSource",
    description: "0 internal mesh stiffness, 1 the streamed input km_ext",
    min: 0,
    max: Some(1),
};
pub const INTEGER_TYPES: [&IntegerType; 5] = [
    &CONTACT_STATE,
    &EVENT_COUNT,
    &SOLVER_METHOD,
    &EXCITATION_SOURCE,
    &STIFFNESS_SOURCE,
];

/// The declared type of a parameter that selects a mode.
fn switch_type(t: Target) -> Option<&'static IntegerType> {
    match t {
        Target::SolverMethod => Some(&SOLVER_METHOD),
        Target::Mesh(_, params::MeshField::KmSource) => Some(&STIFFNESS_SOURCE),
        _ => None,
    }
}

/// Values of `<mesh>_excitation_source`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExcitationSource {
    /// -1 (default): the descriptor table when one is present (packaged in `resources/` or named
    /// by `<mesh>_excitation_file`), else the model file's Fourier series.
    Automatic = -1,
    /// 0: the model file's Fourier series (the Fourier parameters).
    Fourier = 0,
    /// 1: the descriptor table (an error at initialization when there is no descriptor).
    Table = 1,
    /// 2: streamed: `e` only from `<mesh>_te_ext`, `k_m` from `<mesh>_km_ext`.
    Streamed = 2,
}

impl ExcitationSource {
    pub fn from_code(c: i32) -> Option<ExcitationSource> {
        Some(match c {
            -1 => ExcitationSource::Automatic,
            0 => ExcitationSource::Fourier,
            1 => ExcitationSource::Table,
            2 => ExcitationSource::Streamed,
            _ => return None,
        })
    }
}

/// How `fmi2GetRealOutputDerivatives` obtains the first derivative of a Real output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeSource {
    /// Exactly another output (`x_u' = x_v`, `x_v' = x_a`), by output index.
    Output(usize),
    /// Backward difference over the last communication step (documented approximation).
    Difference,
}

/// A variable of the FMU: the generic attributes and what it reads and writes.
pub type Variable = ScalarVariable<Binding>;

#[derive(Debug, Clone, PartialEq)]
pub struct VariableTable {
    pub vars: Vec<Variable>,
    /// Per output index: how its first time derivative is obtained.
    pub output_derivatives: Vec<DerivativeSource>,
    /// Output indices of the `<mesh>_contact_events` counters (for the logEvents category).
    pub event_counters: Vec<usize>,
    pub n_inputs: usize,
    pub n_outputs: usize,
}

impl VariableTable {
    pub fn new(model: &Model) -> VariableTable {
        let spec = model.spec();
        let mut vars = Vec::new();
        let mut push = |mut v: Variable| {
            v.vr = vars.len() as u32 + 1;
            vars.push(v);
        };
        let inputs = Simulator::input_specs(model);
        let n_inputs = inputs.len();
        for (i, s) in inputs.iter().enumerate() {
            push(Variable {
                vr: 0,
                name: s.var.name.clone(),
                description: s.var.description.clone(),
                causality: Causality::Input,
                variability: Variability::Continuous,
                initial: None,
                ty: VarType::Real,
                unit: s.var.unit,
                start: Some(s.start),
                start_string: None,
                min: None,
                max: None,
                positive: false,
                declared_type: None,
                binding: Binding::Input(i, s.input),
            });
        }
        // Operating values that are transient inputs are declared once, as the input above.
        for p in params::parameters(spec)
            .into_iter()
            .filter(|p| p.input.is_none())
        {
            let integer = p.kind == ValueKind::Integer;
            push(Variable {
                vr: 0,
                start: Some(params::get(spec, p.target)),
                start_string: None,
                name: p.name,
                description: p.description,
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                ty: if integer {
                    VarType::Integer
                } else {
                    VarType::Real
                },
                // Integers have no unit on the FMI side.
                unit: if integer { "" } else { p.unit },
                min: p.min,
                max: p.max,
                positive: p.positive,
                declared_type: switch_type(p.target),
                binding: Binding::Param(p.target),
            });
        }
        let outputs = Simulator::output_specs(model);
        let n_outputs = outputs.len();
        let mut output_derivatives = Vec::with_capacity(n_outputs);
        let mut event_counters = Vec::new();
        for (k, s) in outputs.iter().enumerate() {
            let (ty, variability) = match s.kind {
                ValueKind::Real => (VarType::Real, Variability::Continuous),
                ValueKind::Integer => (VarType::Integer, Variability::Discrete),
            };
            let declared_type = match s.role {
                Role::Value => None,
                Role::ContactState => Some(&CONTACT_STATE),
                Role::EventCount => {
                    event_counters.push(k);
                    Some(&EVENT_COUNT)
                }
            };
            let (min, max) = s.role.range();
            output_derivatives.push(match s.derivative {
                Some(j) => DerivativeSource::Output(j),
                None => DerivativeSource::Difference,
            });
            push(Variable {
                vr: 0,
                name: s.name.clone(),
                description: s.description.clone(),
                causality: Causality::Output,
                variability,
                initial: Some(Initial::Calculated),
                ty,
                unit: s.unit,
                start: None,
                start_string: None,
                min,
                max,
                positive: false,
                declared_type,
                binding: Binding::Output(k),
            });
        }
        for (i, m) in spec.meshes.iter().enumerate() {
            push(Variable {
                vr: 0,
                name: format!("{}_excitation_source", m.name),
                description: "source of the mesh excitation: -1 automatic (the descriptor table when one is present, else Fourier), 0 the Fourier series of the model file, 1 the descriptor table, 2 streamed through the inputs te_ext and km_ext".into(),
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                ty: VarType::Integer,
                unit: "",
                start: Some(ExcitationSource::Automatic as i32 as f64),
                start_string: None,
                min: Some(f64::from(EXCITATION_SOURCE.min)),
                max: EXCITATION_SOURCE.max.map(f64::from),
                positive: false,
                declared_type: Some(&EXCITATION_SOURCE),
                binding: Binding::ExcitationSource(i),
            });
            push(Variable {
                vr: 0,
                name: format!("{}_excitation_file", m.name),
                description: if i == 0 {
                    "excitation descriptor (JSON or CSV) read at initialization; a relative path is resolved against the FMU's resources directory; empty: the descriptor packaged in resources/ (if any)".into()
                } else {
                    "excitation descriptor (JSON or CSV) read at initialization; a relative path is resolved against the FMU's resources directory; empty: none".into()
                },
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                ty: VarType::String,
                unit: "",
                start: None,
                start_string: Some(String::new()),
                min: None,
                max: None,
                positive: false,
                declared_type: None,
                binding: Binding::ExcitationFile(i),
            });
        }
        VariableTable {
            vars,
            output_derivatives,
            event_counters,
            n_inputs,
            n_outputs,
        }
    }

    /// Check the table as FMI 2.0 requires: unique names, legal attribute combinations and
    /// declared types whose range is the variable's (`fmi2_cs::check_table`).
    pub fn check(&self) -> Result<(), String> {
        fmi2_cs::check_table(&self.vars)
    }

    /// The variable of a value reference.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        fmi2_cs::variable::by_vr(&self.vars, vr)
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.vars.iter().find(|v| v.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn benchmark_names_of_model_md_section_3() {
        let t = VariableTable::new(&Model::benchmark());
        let want = [
            ("op_speed", Causality::Input),
            ("op_mesh_load", Causality::Input),
            ("gr_te_ext", Causality::Input),
            ("gr_km_ext", Causality::Input),
            ("gr_backlash", Causality::Parameter),
            ("gr_k_mean", Causality::Parameter),
            ("gr_force_amp", Causality::Parameter),
            ("gr_te_amp[1]", Causality::Parameter),
            ("gr_te_phase[1]", Causality::Parameter),
            ("gr_km_rel[1]", Causality::Parameter),
            ("gr_km_phase[1]", Causality::Parameter),
            ("hsg_alpha", Causality::Parameter),
            ("hsg_beta", Causality::Parameter),
            ("hsg_panel_u", Causality::Output),
            ("hsg_panel_v", Causality::Output),
            ("hsg_panel_a", Causality::Output),
            ("gr_dte", Causality::Output),
            ("gr_mesh_force", Causality::Output),
            ("gr_contact", Causality::Output),
            ("gr_contact_events", Causality::Output),
            ("ac_p", Causality::Output),
            ("ac_spl_fast", Causality::Output),
            ("sol_energy_residual", Causality::Output),
        ];
        for (name, c) in want {
            let v = t.by_name(name).unwrap_or_else(|| panic!("{name} missing"));
            assert_eq!(v.causality, c, "{name}");
        }
        assert_eq!(
            t.by_name("gr_contact").map(|v| v.ty),
            Some(VarType::Integer)
        );
        // value references are unique and positional
        for (i, v) in t.vars.iter().enumerate() {
            assert_eq!(v.vr as usize, i + 1);
        }
        let u = t.by_name("hsg_panel_u").and_then(|v| match v.binding {
            Binding::Output(k) => Some(k),
            _ => None,
        });
        let vv = t.by_name("hsg_panel_v").and_then(|v| match v.binding {
            Binding::Output(k) => Some(k),
            _ => None,
        });
        assert_eq!(
            t.output_derivatives[u.unwrap()],
            DerivativeSource::Output(vv.unwrap())
        );
    }

    fn by(t: &VariableTable, name: &str) -> Variable {
        t.by_name(name)
            .unwrap_or_else(|| panic!("{name} missing"))
            .clone()
    }

    fn model(file: &str) -> Model {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../models")
            .join(file);
        Model::load(&path).unwrap()
    }

    #[test]
    fn declared_attributes_of_the_benchmark() {
        let t = VariableTable::new(&Model::benchmark());
        t.check().unwrap();
        // Integer switches with their declared types and ranges
        let m = by(&t, "sol_method");
        assert_eq!(
            (m.ty, m.causality),
            (VarType::Integer, Causality::Parameter)
        );
        assert_eq!(m.declared_type, Some(&SOLVER_METHOD));
        assert_eq!((m.min, m.max), (Some(0.0), Some(2.0)));
        let k = by(&t, "gr_km_source");
        assert_eq!(
            (k.ty, k.declared_type),
            (VarType::Integer, Some(&STIFFNESS_SOURCE))
        );
        assert_eq!((k.min, k.max), (Some(0.0), Some(1.0)));
        let e = by(&t, "gr_excitation_source");
        assert_eq!(e.declared_type, Some(&EXCITATION_SOURCE));
        assert_eq!((e.min, e.max), (Some(-1.0), Some(2.0)));
        assert!(by(&t, "sol_rtol").positive && by(&t, "sol_max_step").positive);
        assert!(!by(&t, "gr_k_mean").positive);
        // contact state and event counter
        let c = by(&t, "gr_contact");
        assert_eq!(
            (c.ty, c.declared_type),
            (VarType::Integer, Some(&CONTACT_STATE))
        );
        assert_eq!((c.min, c.max), (Some(-1.0), Some(1.0)));
        let n = by(&t, "gr_contact_events");
        assert_eq!(n.declared_type, Some(&EVENT_COUNT));
        assert_eq!((n.min, n.max), (Some(0.0), None));
        let Binding::Output(k) = n.binding else {
            panic!("not an output")
        };
        assert_eq!(t.event_counters, vec![k]);
        // derivative links u -> v -> a, and none elsewhere
        let out = |name: &str| match by(&t, name).binding {
            Binding::Output(k) => k,
            b => panic!("{name}: {b:?}"),
        };
        let d = &t.output_derivatives;
        assert_eq!(
            d[out("hsg_panel_u")],
            DerivativeSource::Output(out("hsg_panel_v"))
        );
        assert_eq!(
            d[out("hsg_panel_v")],
            DerivativeSource::Output(out("hsg_panel_a"))
        );
        assert_eq!(d[out("hsg_panel_a")], DerivativeSource::Difference);
        assert_eq!(d[out("gr_mesh_force")], DerivativeSource::Difference);
        // operating inputs are inputs only
        for name in ["op_speed", "op_mesh_load"] {
            assert_eq!(t.vars.iter().filter(|v| v.name == name).count(), 1);
            assert_eq!(by(&t, name).causality, Causality::Input);
        }
    }

    #[test]
    fn torque_model_declares_each_name_once() {
        let t = VariableTable::new(&model("torsional_rattle.json"));
        t.check().unwrap();
        for name in ["op_drive_torque", "op_load_torque", "op_mesh_load"] {
            assert_eq!(
                t.vars.iter().filter(|v| v.name == name).count(),
                1,
                "{name}"
            );
            assert_eq!(by(&t, name).causality, Causality::Input, "{name}");
        }
        // the initial speed of a torque-driven model is a parameter
        assert_eq!(by(&t, "op_speed").causality, Causality::Parameter);
        assert_eq!(by(&t, "sol_method").ty, VarType::Integer);
    }

    #[test]
    fn every_shipped_model_has_a_valid_table() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
        for f in std::fs::read_dir(dir).unwrap() {
            let p = f.unwrap().path();
            if p.extension().is_some_and(|e| e == "json") {
                if let Ok(m) = Model::load(&p) {
                    VariableTable::new(&m)
                        .check()
                        .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                }
            }
        }
    }
}
