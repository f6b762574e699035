//! The FMU's variable table: declared once, generated from the model (named parameters,
//! transient inputs and outputs, solver controls). Both the get/set dispatch of the instance
//! and `modelDescription.xml` are generated from this table, so they cannot disagree.
//!
//! Value references are the 1-based position in the table (one namespace for all types),
//! so they are stable for a given model file. Order: inputs, model parameters, solver
//! parameters, outputs, then the excitation parameters of each mesh (`<mesh>_excitation_source`,
//! `<mesh>_excitation_file`; appended last so the earlier references did not move).

use gearbox_nvh::model::params::{self, Target};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Input, Simulator, SolverOptions, ValueKind};

pub use fmi2_cs::{Causality, Initial, VarType, Variability};

/// A solver control exposed as a fixed parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverField {
    Rtol,
    Atol,
    MaxStep,
    /// 0 explicit embedded Runge-Kutta pair, 1 A-stable implicit method.
    Method,
}

/// What a variable reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    /// A named model parameter (`model::params`).
    Param(Target),
    /// A transient input; the index is into `Simulator::input_specs`.
    Input(usize, Input),
    /// A transient output; the index is into `Simulator::outputs()`.
    Output(usize),
    Solver(SolverField),
    /// `<mesh>_excitation_source` of mesh `i` (Integer, see [`ExcitationSource`]).
    ExcitationSource(usize),
    /// `<mesh>_excitation_file` of mesh `i` (String: a descriptor path).
    ExcitationFile(usize),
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

#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub vr: u32,
    pub name: String,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    /// `None`: the attribute is not written (inputs).
    pub initial: Option<Initial>,
    pub ty: VarType,
    pub unit: &'static str,
    /// Start value (parameters and inputs); outputs have none. String variables use
    /// `start_string`.
    pub start: Option<f64>,
    /// Start value of a String variable.
    pub start_string: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub binding: Binding,
}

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

/// Names that are parameters in `model::params` but inputs of the FMU.
fn is_input_name(name: &str) -> bool {
    matches!(name, "op_speed" | "op_mesh_load")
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
                binding: Binding::Input(i, s.input),
            });
        }
        let model_params = params::parameters(spec);
        // Solver controls the model file itself declares as parameters are not repeated.
        let declared = |name: &str| model_params.iter().any(|p| p.name == name);
        for p in model_params.clone() {
            if is_input_name(&p.name) {
                continue;
            }
            // The integration method is a choice, an Integer on the FMI side.
            let method = p.name == "sol_method";
            push(Variable {
                vr: 0,
                start: Some(params::get(spec, p.target)),
                start_string: None,
                name: p.name,
                description: p.description,
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                ty: if method {
                    VarType::Integer
                } else {
                    VarType::Real
                },
                unit: if method { "" } else { p.unit },
                min: method.then_some(0.0),
                max: method.then_some(2.0),
                binding: Binding::Param(p.target),
            });
        }
        let o = SolverOptions::default();
        let solver = [
            ("sol_rtol", "1", "relative tolerance of the transient solver (fmi2SetupExperiment's tolerance overrides it when defined)", o.rtol, SolverField::Rtol),
            ("sol_atol", "m", "absolute tolerance of the transient solver", o.atol, SolverField::Atol),
            ("sol_max_step", "s", "largest internal step of the transient solver", o.max_step, SolverField::MaxStep),
        ];
        for (name, unit, d, start, f) in solver {
            if declared(name) {
                continue;
            }
            push(Variable {
                vr: 0,
                name: name.into(),
                description: d.into(),
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                ty: VarType::Real,
                unit,
                start: Some(start),
                start_string: None,
                min: Some(0.0),
                max: None,
                binding: Binding::Solver(f),
            });
        }
        if !declared("sol_method") {
            push(Variable {
            vr: 0,
            name: "sol_method".into(),
            description: "integration method: 0 explicit embedded Runge-Kutta pair, 1 A-stable implicit method (stiff models), 2 exponential integrator (linear time-invariant models)".into(),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            ty: VarType::Integer,
            unit: "",
            start: Some(method_code(&o) as f64),
            start_string: None,
            min: Some(0.0),
            max: Some(2.0),
            binding: Binding::Solver(SolverField::Method),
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
            let (min, max) = if s.name.ends_with("_contact") && ty == VarType::Integer {
                (Some(-1.0), Some(1.0))
            } else if s.name.ends_with("_contact_events") {
                event_counters.push(k);
                (Some(0.0), None)
            } else {
                (None, None)
            };
            let sibling = |from: &str, to: &str| {
                s.name.strip_suffix(from).and_then(|stem| {
                    let target = format!("{stem}{to}");
                    outputs
                        .iter()
                        .position(|x| x.name == target && x.kind == ValueKind::Real)
                })
            };
            output_derivatives.push(match sibling("_u", "_v").or_else(|| sibling("_v", "_a")) {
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
                min: Some(-1.0),
                max: Some(2.0),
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

    /// The variable of a value reference.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        (vr as usize).checked_sub(1).and_then(|i| self.vars.get(i))
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.vars.iter().find(|v| v.name == name)
    }
}

pub fn method_code(o: &SolverOptions) -> i32 {
    o.method.code()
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
}
