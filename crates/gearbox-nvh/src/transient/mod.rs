//! The nonlinear transient model (docs/model.md section 2) and its resumable integration: what
//! `fmi2DoStep` advances.
//!
//! Architecture: [`system`] holds the equations (right-hand side for a fixed contact mode, root
//! functions of the contact boundaries, energy; each mesh's excitation through the one
//! interface of [`crate::excitation::Excitation`]; it is an [`crate::ode::OdeSystem`], so the
//! adaptive steppers of [`crate::ode`] with their root location integrate it), [`acoustic`] the
//! delayed receiver pressure and levels, [`atv_fir`] the receivers of imported acoustic transfer
//! vectors (their causal FIR), [`state_io`] the serialized state. [`Simulator`] is the
//! driver: it steps to a stop time, never across a contact change, and keeps every buffer it
//! needs from `new()` on, so `advance_to` allocates nothing.
//!
//! Solver selection: [`SolverOptions`] (from the model file's `solver` section, FMU parameters
//! `sol_method` 0 explicit / 1 implicit / 2 exponential, `sol_rtol`, `sol_atol`,
//! `sol_max_step`). The explicit method suits the usual models; the implicit one is for stiff
//! models (housing modes far above the band of interest), where explicit steps would be limited
//! by stability, not accuracy; the exponential one propagates linear time-invariant models
//! exactly.

pub mod acoustic;
pub mod atv_fir;
pub mod basis;
pub mod state_io;
pub mod stepped;
pub mod system;

use crate::codec::{self, Codec, Reader, Visitor, Writer};
use crate::model::format::Drive;
use crate::model::Model;
use crate::ode::exponential::{self, Exponential};
use crate::ode::{Integrator, Solver, Step};
use crate::signal::Signal;
use acoustic::Acoustics;
use std::fmt;
use system::{System, D_MESH, D_STRUCT, W_EXT, W_PARAM, W_TE};

/// Inputs a master (or the CLI) may change at any time between calls of `advance_to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Input {
    /// Pinion speed, rpm (`op_speed`).
    Speed,
    /// Static mesh force F0 along the line of action of the first mesh, N (`op_mesh_load`).
    MeshLoad,
    /// Transmission error streamed by the master, added to the internal e, m (`<mesh>_te_ext`).
    TeExt(usize),
    /// Mesh stiffness streamed by the master, N/m (`<mesh>_km_ext`), used when the mesh's
    /// `stiffness_source` is `external`.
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

/// What a variable's value stands for, where more than a plain value (hosts derive ranges,
/// declared types and event logging from it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Value,
    /// Integer contact state of a mesh: 1 drive flank, 0 free flight, -1 back flank.
    ContactState,
    /// Integer count of contact changes since the start (>= 0).
    EventCount,
}

impl Role {
    /// Inclusive range of the values.
    pub fn range(self) -> (Option<f64>, Option<f64>) {
        match self {
            Role::Value => (None, None),
            Role::ContactState => (Some(-1.0), Some(1.0)),
            Role::EventCount => (Some(0.0), None),
        }
    }
}

/// Description of one input or output variable, named by docs/model.md section 3.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableSpec {
    pub name: String,
    pub unit: &'static str,
    pub description: String,
    pub kind: ValueKind,
    pub role: Role,
    /// Index (in `output_specs`) of the output that is exactly this output's first time
    /// derivative (`_u` -> `_v`, `_v` -> `_a`).
    pub derivative: Option<usize>,
}

/// An input together with its FMI-facing description and start value.
#[derive(Debug, Clone, PartialEq)]
pub struct InputSpec {
    pub input: Input,
    pub var: VariableSpec,
    pub start: f64,
}

/// A solver failure: where it stopped, what kind of failure with its data, and the reason in
/// words (naming the input or option).
#[derive(Debug, Clone, PartialEq)]
pub struct SimError {
    /// Last time the state is valid at (the solver stopped there).
    pub time: f64,
    pub kind: SimErrorKind,
    pub reason: String,
}

/// What kind of failure a [`SimError`] is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimErrorKind {
    /// Solver options out of their ranges.
    Options,
    /// The chosen method cannot integrate this model (the exponential method needs a linear
    /// time-invariant one).
    Method,
    /// Model data given to the simulator (a mesh index, an initial state, a sweep).
    Model,
    /// An input that the model does not have, that is not finite or out of its range.
    Input,
    /// A stop time that is not finite or lies behind the current time.
    StopTime { t_end: f64 },
    /// The step-size control failed.
    Step(crate::ode::StepError),
    /// More steps than the span allows (a runaway step control).
    TooManySteps { limit: u64 },
    /// Contact changes without time progress (chattering contact).
    Chattering { events: u32 },
    /// A serialized state that is not this simulator's.
    State,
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

pub use crate::ode::{Method, SolverOptions};

impl SolverOptions {
    /// The model file's `solver` section.
    pub fn from_model(model: &Model) -> SolverOptions {
        model.spec().solver.clone()
    }
}

/// Counters of the integration (pinned by tests so step-control regressions show).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    pub steps: u64,
    pub rejected: u64,
    pub events: u64,
}

/// Consecutive events without time progress before the solver gives up (chattering contact).
const MAX_STALLED_EVENTS: u32 = 1000;

/// A resumable transient simulation of one model. `Clone` is a complete snapshot (used for
/// FMU state get/set); `to_bytes`/`restore_bytes` are the versioned serialized form.
#[derive(Debug, Clone)]
pub struct Simulator {
    model: Model,
    options: SolverOptions,
    sys: System,
    /// The adaptive driver with its stepper (DOP853 or TR-BDF2; the exponential method keeps
    /// its `f0` there).
    solver: Solver,
    /// The exponential method with its buffers (its steps bypass the solver, which keeps `f0`).
    expo: Option<Box<ExponentialRun>>,
    t: f64,
    y: Vec<f64>,
    /// Scratch state for dense output and events.
    y_ev: Vec<f64>,
    f_ev: Vec<f64>,
    f0_valid: bool,
    /// Contact changes per element (meshes, then bearings).
    contact_events: Vec<u64>,
    e0: f64,
    /// Energy changed by jumps of streamed inputs (te_ext, km_ext), J.
    energy_jumps: f64,
    acoustics: Acoustics,
    atv: atv_fir::AtvReceivers,
    outputs: Vec<f64>,
    stats: Stats,
    last_event: Option<(f64, usize)>,
    stalled: u32,
    /// theta_p when the speed input was last set: theta_p is pinned to the exact integral of
    /// the speed polynomial after every step, so rounding does not accumulate in the phase.
    theta_anchor: f64,
    /// Relative force residual of the static operating point the run started from.
    static_residual: f64,
}

/// The exponential method of one simulator: the propagators and the buffers of its steps.
#[derive(Debug, Clone)]
struct ExponentialRun {
    prop: Exponential,
    /// Excitation of each mesh at each Gauss node.
    w_nodes: Vec<f64>,
    /// The step start and the monomial coefficients of the excitation.
    w_z: Vec<f64>,
    /// Each mesh at zero deflection at each node.
    node_exc: Vec<system::MeshRest>,
}

impl ExponentialRun {
    fn new(prop: Exponential, n: usize, meshes: usize) -> ExponentialRun {
        ExponentialRun {
            prop,
            w_nodes: vec![0.0; exponential::Q * meshes],
            w_z: vec![0.0; 2 * n + exponential::Q * meshes],
            node_exc: vec![system::MeshRest::default(); exponential::Q * meshes],
        }
    }
}

impl Simulator {
    /// Inputs of a model, in a stable order, with start values from the model file.
    pub fn input_specs(model: &Model) -> Vec<InputSpec> {
        let spec = model.spec();
        let mut v = Vec::new();
        if spec.operating.drive == Drive::Speed {
            v.push(InputSpec {
                input: Input::Speed,
                var: real("op_speed", "rpm", "input shaft (pinion) speed"),
                start: spec.operating.speed_rpm,
            });
        } else {
            v.push(InputSpec {
                input: Input::DriveTorque,
                var: real(
                    "op_drive_torque",
                    "N.m",
                    "driving torque on the input shaft",
                ),
                start: spec.operating.drive_torque,
            });
        }
        if crate::model::params::has_load_torque(spec) {
            v.push(InputSpec {
                input: Input::LoadTorque,
                var: real(
                    "op_load_torque",
                    "N.m",
                    "load torque on the output shaft, opposing its rotation",
                ),
                start: spec.operating.load_torque,
            });
        }
        v.push(InputSpec {
            input: Input::MeshLoad,
            var: real(
                "op_mesh_load",
                "N",
                "static mesh force F0 along the line of action",
            ),
            start: spec.operating.mesh_load,
        });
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
        let structure = model.structure();
        let mut v = Vec::new();
        for (name, kind) in structure.names.iter().zip(&structure.kinds) {
            let c = crate::model::format::Coordinate {
                name: name.clone(),
                kind: *kind,
                mass: None,
                inertia: None,
                speed_output: None,
            };
            use crate::model::format::CoordinateKind as K;
            let (u, uv, ua) = match c.kind {
                K::Rotational => ("rad", "rad/s", "rad/s2"),
                K::Translational => ("m", "m/s", "m/s2"),
                // The amplitude of a mode shape normalised in the FE code's way.
                K::Modal => ("1", "1/s", "1/s2"),
            };
            v.push(real(
                &format!("{}_u", c.name),
                u,
                &format!("displacement of {}", c.name),
            ));
            v.push(real(
                &format!("{}_v", c.name),
                uv,
                &format!("velocity of {}", c.name),
            ));
            v.push(real(
                &format!("{}_a", c.name),
                ua,
                &format!("acceleration of {}", c.name),
            ));
            let k = v.len();
            v[k - 3].derivative = Some(k - 2);
            v[k - 2].derivative = Some(k - 1);
        }
        let mesh_reals = [
            (
                "dte",
                "m",
                "mesh compression delta (dynamic transmission error)",
            ),
            ("x_rel", "m", "relative mesh displacement x = delta - e"),
            ("mesh_force", "N", "mesh force F_m"),
        ];
        for m in &spec.meshes {
            for (suffix, unit, description) in mesh_reals {
                v.push(real(&format!("{}_{suffix}", m.name), unit, description));
            }
            v.push(integer(
                &format!("{}_contact", m.name),
                "1 drive flank, 0 free flight, -1 back flank",
                Role::ContactState,
            ));
            v.push(integer(
                &format!("{}_contact_events", m.name),
                "contact changes since the start",
                Role::EventCount,
            ));
        }
        for b in &spec.bearings {
            let name = b.force_output.clone();
            v.push(real(
                &name.unwrap_or_else(|| format!("{}_force", b.name)),
                "N",
                "bearing force (from -> to positive)",
            ));
        }
        if let Some(a) = &spec.acoustics {
            for (k, r) in a.receivers.iter().enumerate() {
                let prefix = if k == 0 {
                    "ac".to_string()
                } else {
                    r.name.clone()
                };
                v.push(real(
                    &format!("{prefix}_p"),
                    "Pa",
                    &format!("pressure at receiver {}", r.name),
                ));
                v.push(real(
                    &format!("{prefix}_spl_fast"),
                    "dB",
                    "receiver level, exponential fast weighting (0.125 s)",
                ));
                v.push(real(
                    &format!("{prefix}_spl_steady"),
                    "dB",
                    "receiver level over the latest window of whole mesh periods",
                ));
            }
            for tv in &a.transfer_vectors {
                let name = &tv.name;
                v.push(real(
                    &format!("{name}_p"),
                    "Pa",
                    &format!("pressure at receiver {name} from its transfer vectors (causal FIR)"),
                ));
                v.push(real(
                    &format!("{name}_spl_fast"),
                    "dB",
                    "transfer-vector receiver level, exponential fast weighting (0.125 s)",
                ));
                v.push(real(
                    &format!("{name}_spl_steady"),
                    "dB",
                    "transfer-vector receiver level over the latest window of whole mesh periods",
                ));
                v.push(real(
                    &format!("{name}_fir_error"),
                    "1",
                    "root of the kernel energy the causal FIR drops (before t = 0 and after its last tap) over the whole",
                ));
            }
            if !a.patches.is_empty() {
                v.push(real(
                    "ac_erp",
                    "W",
                    "equivalent radiated power of the patches, instantaneous (rho c sum A v_n^2; its mean over a period is the ERP)",
                ));
                v.push(real(
                    "ac_erp_fast",
                    "dB",
                    "ERP level re 1 pW, exponential fast weighting (0.125 s)",
                ));
                v.push(real(
                    "ac_erp_steady",
                    "dB",
                    "ERP level re 1 pW, mean over the latest window of whole mesh periods",
                ));
            }
        }
        v.push(real("sol_energy", "J", "mechanical energy E"));
        v.push(real(
            "sol_work_ext",
            "J",
            "work of the external forces and torques",
        ));
        v.push(real(
            "sol_work_param",
            "J",
            "parametric work of the varying mesh stiffness (1/2 k_m' g^2)",
        ));
        v.push(real(
            "sol_work_te",
            "J",
            "work of the transmission-error excitation (-k_m g e')",
        ));
        v.push(real(
            "sol_diss_struct",
            "J",
            "energy dissipated by structural damping",
        ));
        v.push(real(
            "sol_diss_mesh",
            "J",
            "energy dissipated by mesh damping",
        ));
        v.push(real(
            "sol_energy_residual",
            "J",
            "energy balance residual (docs/model.md section 2)",
        ));
        v.push(real(
            "sol_static_residual",
            "1",
            "largest unbalanced force of the static operating point the run started from, relative to the largest applied load",
        ));
        v.push(real(
            "sol_modal_truncation",
            "1",
            "modal coordinates: largest change of a loaded direction's receptance below half the cut-off when the basis is enriched, relative to its largest value (0 in the model's own coordinates)",
        ));
        for shaft in system::shafts(&structure, spec) {
            v.push(real(
                &format!("{}_speed", shaft.name),
                "rpm",
                &format!("speed of {} (rigid rotation and vibration)", shaft.name),
            ));
            v.push(real(
                &format!("{}_angle", shaft.name),
                "rad",
                &format!("angle of {} (rigid rotation and vibration)", shaft.name),
            ));
        }
        for (group, members) in system::load_groups(spec) {
            for (i, j) in members.iter().enumerate() {
                v.push(real(
                    &format!("{group}_load_share[{}]", i + 1),
                    "1",
                    &format!(
                        "force of mesh {} over the mean force of group {group}",
                        spec.meshes[*j].name
                    ),
                ));
            }
        }
        for pt in &spec.points {
            let rot = pt.kind == crate::model::format::CoordinateKind::Rotational;
            let units = if rot {
                ["rad", "rad/s", "rad/s2"]
            } else {
                ["m", "m/s", "m/s2"]
            };
            for (suffix, (unit, what)) in ["u", "v", "a"].iter().zip(units.iter().zip([
                "displacement",
                "velocity",
                "acceleration",
            ])) {
                v.push(real(
                    &format!("{}_{suffix}", pt.name),
                    unit,
                    &format!("{what} of output point {} (recovered)", pt.name),
                ));
            }
        }
        v
    }

    pub fn new(model: &Model, options: &SolverOptions) -> Result<Simulator, SimError> {
        options.check().map_err(|reason| SimError {
            time: 0.0,
            kind: SimErrorKind::Options,
            reason: format!("solver options: {reason}"),
        })?;
        let mut sys = System::new(model, options.rtol, options.atol);
        if options.modal_cutoff > 0.0 {
            let basis =
                basis::Basis::build(model, options.modal_cutoff).map_err(|why| SimError {
                    time: 0.0,
                    kind: SimErrorKind::Options,
                    reason: format!(
                        "modal coordinates (modal_cutoff {} Hz): {why}",
                        options.modal_cutoff
                    ),
                })?;
            sys = sys.in_basis(std::sync::Arc::new(basis));
        }
        let atv = Self::atv_receivers(model, &sys)?;
        let len = sys.layout.len;
        let nroots = sys.roots.len();
        let nmodes = sys.mode.len();
        let solver = Solver::new(
            options.method,
            len,
            sys.layout.n_err,
            nroots,
            options.max_step,
        );
        let expo = match options.method {
            Method::Exponential => {
                let (a, b) = sys.linear_form().map_err(|why| SimError {
                    time: 0.0,
                    kind: SimErrorKind::Method,
                    reason: format!("the exponential method needs a linear model: {why}"),
                })?;
                Some(Box::new(ExponentialRun::new(
                    Exponential::new(a, b),
                    sys.n(),
                    sys.meshes.len(),
                )))
            }
            _ => None,
        };
        let mut s = Simulator {
            expo,
            model: model.clone(),
            options: options.clone(),
            solver,
            t: 0.0,
            y: vec![0.0; len],
            y_ev: vec![0.0; len],
            f_ev: vec![0.0; len],
            f0_valid: false,
            contact_events: vec![0; nmodes],
            e0: 0.0,
            energy_jumps: 0.0,
            acoustics: Acoustics::new(model, sys.basis.as_deref()),
            atv,
            outputs: vec![0.0; Self::output_specs(model).len()],
            stats: Stats::default(),
            last_event: None,
            stalled: 0,
            theta_anchor: 0.0,
            static_residual: 0.0,
            sys,
        };
        if let Some(e) = s.expo.as_mut() {
            let ac = &s.acoustics;
            e.prop.set_output(|a| ac.source(a));
        }
        s.start_from_static_state();
        Ok(s)
    }

    /// Start at the current time from the static equilibrium under the current inputs (mesh
    /// load, streamed TE; the initial speed of torque-driven models): what a master's inputs
    /// set in initialization mode ask for. The work integrals and levels restart.
    pub fn start_from_static_state(&mut self) {
        self.sys.static_state(self.t, &mut self.y);
        self.static_residual = self.sys.static_residual(self.t, &self.y);
        if self.sys.torque.is_some() {
            // Rigid rotation of the whole train at the initial speed: every coordinate turns
            // with its speed ratio, no mesh or shaft deforms.
            let n = self.sys.n();
            let w = self.sys.omega(0.0);
            for (i, r) in self.sys.ratio.iter().enumerate() {
                self.y[n + i] = w * r;
            }
        }
        self.begin();
    }

    /// The FIRs of the model's loaded transfer vectors.
    fn atv_receivers(model: &Model, sys: &System) -> Result<atv_fir::AtvReceivers, SimError> {
        let tables: Vec<(&str, &crate::analysis::atv::Table)> = model
            .spec()
            .acoustics
            .iter()
            .flat_map(|a| &a.transfer_vectors)
            .filter_map(|tv| tv.table.as_ref().map(|t| (tv.name.as_str(), t)))
            .collect();
        let patches = sys.patches.as_ref().map_or(0, |p| p.count());
        atv_fir::AtvReceivers::new(&tables, patches).map_err(|reason| SimError {
            time: 0.0,
            kind: SimErrorKind::Model,
            reason,
        })
    }

    /// Take the current `(t, y)` as the start: modes, energy reference, acoustics.
    fn begin(&mut self) {
        let acc = self.sys.layout.acc;
        self.y[acc..].fill(0.0);
        self.anchor_theta();
        self.sys.classify_all(self.t, &self.y);
        self.e0 = self.sys.energy(self.t, &self.y);
        self.energy_jumps = 0.0;
        self.refresh();
        let n = self.sys.n();
        let e = self.emit(&self.y, &self.solver.stepper.f0()[n..2 * n]);
        let period = self.period(self.t, &self.y);
        self.acoustics.restart(self.t, e, period);
        let f = &self.solver.stepper.f0()[n..2 * n];
        let patches = self.sys.patches.as_ref();
        self.atv.restart(self.t, patches, &self.y, f, period);
        self.fill_outputs();
    }

    fn anchor_theta(&mut self) {
        if let Some(it) = self.sys.layout.theta {
            self.theta_anchor = self.y[it];
        }
    }

    /// theta_p = anchor + exact integral of the speed polynomial since it was set.
    fn pin_theta(&mut self) {
        if let Some(it) = self.sys.layout.theta {
            self.y[it] = self.theta_at(self.t);
        }
    }

    fn theta_at(&self, t: f64) -> f64 {
        let s = &self.sys.inputs.speed;
        let dt = t - s.t0;
        let turns = dt * (s.v + dt * (0.5 * s.d1 + dt * s.d2 * (1.0 / 6.0)));
        self.theta_anchor + turns * (std::f64::consts::PI / 30.0)
    }

    /// Recompute `f(t, y)` and the root values after a change of inputs or modes.
    fn refresh(&mut self) {
        self.solver.restart(&self.sys, self.t, &self.y);
        self.f0_valid = true;
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// The reduced basis of a run in modal coordinates (`modal_cutoff > 0`).
    pub fn basis(&self) -> Option<&basis::Basis> {
        self.sys.basis.as_deref()
    }

    /// The receivers of the model's acoustic transfer vectors (their FIRs).
    pub fn transfer_receivers(&self) -> &atv_fir::AtvReceivers {
        &self.atv
    }

    pub fn time(&self) -> f64 {
        self.t
    }

    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Time and element (mesh index, then bearings after the meshes) of the latest contact
    /// change.
    pub fn last_event(&self) -> Option<(f64, usize)> {
        self.last_event
    }

    /// Use an excitation of [`crate::excitation`] for mesh `mesh` (descriptor tables with
    /// tooth-indexed data, or the streamed source) instead of the model file's Fourier series.
    /// The streamed values inside `exc` are not used: the inputs `<mesh>_te_ext` and
    /// `<mesh>_km_ext` of this simulator are. With the streamed source, `e` comes from
    /// `te_ext` (and tooth data) only and `k_m` from `km_ext`. A descriptor's mesh damping is used
    /// when the model file gives none. Before the first step the start state is recomputed;
    /// later, the energy change counts as supplied by the inputs.
    pub fn set_mesh_excitation(
        &mut self,
        mesh: usize,
        exc: &crate::excitation::Excitation,
    ) -> Result<(), SimError> {
        let Some(spec_mesh) = self.model.spec().meshes.get(mesh) else {
            return Err(self.error(SimErrorKind::Model, format!("the model has no mesh {mesh}")));
        };
        let explicit_damping = spec_mesh.damping.is_some();
        let external =
            spec_mesh.stiffness_source == crate::model::format::StiffnessSource::External;
        let e_before = self.sys.energy(self.t, &self.y);
        let before = self.sys.meshes[mesh].clone();
        let m = &mut self.sys.meshes[mesh];
        // The streamed inputs are this simulator's: they keep their values.
        m.exc = crate::excitation::Excitation {
            te_ext: m.exc.te_ext,
            km_ext: m.exc.km_ext,
            external_stiffness: external || exc.external_stiffness,
            ..exc.clone()
        };
        if let (false, Some(c)) = (explicit_damping, exc.mesh_damping) {
            m.c_m = c;
        }
        if self.expo.is_some() {
            // The exponential method's matrices depend on the mesh; it needs a linear one.
            match self.sys.linear_form() {
                Ok((a, b)) => {
                    let mut e = Exponential::new(a, b);
                    let ac = &self.acoustics;
                    e.set_output(|a| ac.source(a));
                    if let Some(run) = self.expo.as_mut() {
                        run.prop = e;
                    }
                }
                Err(why) => {
                    self.sys.meshes[mesh] = before;
                    return Err(self.error(
                        SimErrorKind::Method,
                        format!(
                        "the exponential method needs a linear model: with this excitation {why}"
                    ),
                    ));
                }
            }
        }
        if self.stats.steps == 0 && self.stats.rejected == 0 {
            self.start_from_static_state();
        } else {
            self.reclassify();
            self.energy_jumps += self.sys.energy(self.t, &self.y) - e_before;
            self.refresh();
            self.fill_outputs();
        }
        Ok(())
    }

    /// The full state vector `[q, q', theta_p?, work integrals]`.
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// Set the start time before the first `advance_to`.
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
        let inp = &mut self.sys.inputs;
        for s in [
            &mut inp.speed,
            &mut inp.mesh_load,
            &mut inp.drive_torque,
            &mut inp.load_torque,
        ] {
            *s = Signal::constant(s.v, t);
        }
        for m in self.sys.meshes.iter_mut() {
            for s in [&mut m.exc.te_ext, &mut m.exc.km_ext] {
                *s = Signal::constant(s.v, t);
            }
        }
        self.begin();
    }

    /// Back to the state after `new()` (time 0, inputs from the model file).
    pub fn reset(&mut self) {
        if let Ok(s) = Simulator::new(&self.model, &self.options) {
            *self = s;
        }
    }

    /// Start from the given displacements and velocities at the current time (the work
    /// integrals and the energy reference restart).
    pub fn set_initial_state(&mut self, q: &[f64], v: &[f64]) -> Result<(), SimError> {
        let n = self.sys.dof();
        if q.len() != n || v.len() != n {
            return Err(self.error(
                SimErrorKind::Model,
                format!(
                    "initial state needs {n} displacements and {n} velocities, got {} and {}",
                    q.len(),
                    v.len()
                ),
            ));
        }
        if q.iter().chain(v).any(|x| !x.is_finite()) {
            return Err(self.error(SimErrorKind::Model, "initial state is not finite".into()));
        }
        match self.sys.basis.clone() {
            // Modal coordinates: the projection (exact when the state lies in the basis).
            Some(b) => {
                let r = b.len();
                self.y[..r].copy_from_slice(&b.project_state(q));
                self.y[r..2 * r].copy_from_slice(&b.project_state(v));
            }
            None => {
                self.y[..n].copy_from_slice(q);
                self.y[n..2 * n].copy_from_slice(v);
            }
        }
        self.begin();
        Ok(())
    }

    fn signal_mut(&mut self, input: Input) -> Option<&mut Signal> {
        let inp = &mut self.sys.inputs;
        match input {
            Input::Speed => Some(&mut inp.speed),
            Input::MeshLoad => Some(&mut inp.mesh_load),
            Input::TeExt(i) => self.sys.meshes.get_mut(i).map(|m| &mut m.exc.te_ext),
            Input::KmExt(i) => self.sys.meshes.get_mut(i).map(|m| &mut m.exc.km_ext),
            Input::DriveTorque => Some(&mut inp.drive_torque),
            Input::LoadTorque => Some(&mut inp.load_torque),
        }
    }

    fn signal(&self, input: Input) -> Option<&Signal> {
        let inp = &self.sys.inputs;
        match input {
            Input::Speed => Some(&inp.speed),
            Input::MeshLoad => Some(&inp.mesh_load),
            Input::TeExt(i) => self.sys.meshes.get(i).map(|m| &m.exc.te_ext),
            Input::KmExt(i) => self.sys.meshes.get(i).map(|m| &m.exc.km_ext),
            Input::DriveTorque => Some(&inp.drive_torque),
            Input::LoadTorque => Some(&inp.load_torque),
        }
    }

    /// Name of an input for messages.
    fn input_name(&self, input: Input) -> String {
        Self::input_specs(&self.model)
            .into_iter()
            .find(|s| s.input == input)
            .map_or_else(|| format!("{input:?}"), |s| s.var.name)
    }

    /// Set an input from the current time on (its derivatives are cleared). Inputs the model
    /// does not have are ignored; use `try_set_input` to get an error instead.
    pub fn set_input(&mut self, input: Input, value: f64) {
        let t = self.t;
        self.change_input(
            |s| {
                s.set(value, t);
                true
            },
            input,
        );
    }

    /// `set_input` that refuses unknown inputs, non-finite values and a non-positive streamed
    /// stiffness, naming the input.
    pub fn try_set_input(&mut self, input: Input, value: f64) -> Result<(), SimError> {
        self.check_input(input, value)?;
        self.set_input(input, value);
        Ok(())
    }

    /// An input refused for `reason`.
    fn input_error(&self, reason: String) -> SimError {
        self.error(SimErrorKind::Input, reason)
    }

    /// The name of `input`, or an error when the model does not have it.
    fn known_input(&self, input: Input) -> Result<String, SimError> {
        match self.signal(input) {
            Some(_) => Ok(self.input_name(input)),
            None => Err(self.input_error(format!("the model has no input {input:?}"))),
        }
    }

    fn check_input(&self, input: Input, value: f64) -> Result<(), SimError> {
        let name = self.known_input(input)?;
        if !value.is_finite() {
            return Err(self.input_error(format!("input {name} = {value} is not finite")));
        }
        if matches!(input, Input::KmExt(_)) && value <= 0.0 {
            return Err(self.input_error(format!(
                "input {name} = {value} must be a positive stiffness"
            )));
        }
        Ok(())
    }

    pub fn input(&self, input: Input) -> f64 {
        self.signal(input).map_or(f64::NAN, |s| s.value(self.t))
    }

    /// Time derivative `order` (1 or 2) of an input, valid from the current time on (FMI
    /// input interpolation: `value(t) = v + d1 (t - t0) + d2 (t - t0)^2 / 2`). Other orders and
    /// inputs the model does not have are ignored; `try_set_input_derivative` reports them.
    pub fn set_input_derivative(&mut self, input: Input, order: u32, value: f64) {
        let t = self.t;
        self.change_input(|s| s.set_derivative(order, value, t), input);
    }

    /// `set_input_derivative` that refuses unknown inputs, orders other than 1 and 2 and
    /// non-finite values, naming the input.
    pub fn try_set_input_derivative(
        &mut self,
        input: Input,
        order: u32,
        value: f64,
    ) -> Result<(), SimError> {
        let name = self.known_input(input)?;
        if !(1..=2).contains(&order) {
            return Err(self.input_error(format!(
                "input {name}: derivative order {order} is not supported (1 or 2)"
            )));
        }
        if !value.is_finite() {
            return Err(self.input_error(format!("input {name}: derivative {value} is not finite")));
        }
        self.set_input_derivative(input, order, value);
        Ok(())
    }

    /// Apply a change to one input; account the energy jump of streamed mesh inputs and any
    /// contact change it causes.
    fn change_input(&mut self, apply: impl FnOnce(&mut Signal) -> bool, input: Input) {
        let e_before = self.sys.energy(self.t, &self.y);
        if input == Input::Speed {
            self.anchor_theta();
        }
        let changed = match self.signal_mut(input) {
            Some(s) => apply(s),
            None => false,
        };
        if !changed {
            return;
        }
        if !self.sys.inputs_finite() {
            // advance_to reports it; keep the outputs of the last valid state.
            self.f0_valid = false;
            return;
        }
        self.reclassify();
        self.energy_jumps += self.sys.energy(self.t, &self.y) - e_before;
        self.refresh();
        self.fill_outputs();
    }

    /// Contact modes and clip states from the current state; counts contact changes.
    fn reclassify(&mut self) {
        for i in 0..self.sys.mode.len() {
            if !self.sys.has_boundaries(i) {
                continue;
            }
            let m = self.sys.classify(i, self.t, &self.y);
            if m != self.sys.mode[i] {
                self.sys.mode[i] = m;
                self.count_event(i);
                if i < self.sys.sliding.len() {
                    self.sys.sliding[i] = false;
                }
            }
        }
        for j in 0..self.sys.meshes.len() {
            self.sys.clipped[j] = self.sys.classify_clip(j, self.t, &self.y);
        }
    }

    /// Clip states of the first 64 meshes as bits (stall detection).
    fn clip_bits(&self) -> u64 {
        self.sys
            .clipped
            .iter()
            .take(64)
            .enumerate()
            .fold(0, |a, (j, &c)| a | (u64::from(c) << j))
    }

    fn count_event(&mut self, i: usize) {
        self.contact_events[i] += 1;
        self.stats.events += 1;
        self.last_event = Some((self.t, i));
    }

    fn error(&self, kind: SimErrorKind, reason: String) -> SimError {
        SimError {
            time: self.t,
            kind,
            reason,
        }
    }

    fn check_inputs(&self) -> Result<(), SimError> {
        for spec_input in [
            Input::Speed,
            Input::MeshLoad,
            Input::DriveTorque,
            Input::LoadTorque,
        ] {
            if let Some(s) = self.signal(spec_input) {
                if !s.is_finite() {
                    return Err(self.error(
                        SimErrorKind::Input,
                        format!("input {} is not finite", self.input_name(spec_input)),
                    ));
                }
            }
        }
        for (j, m) in self.sys.meshes.iter().enumerate() {
            if !m.exc.te_ext.is_finite() {
                return Err(self.error(
                    SimErrorKind::Input,
                    format!("input {} is not finite", self.input_name(Input::TeExt(j))),
                ));
            }
            let km = &m.exc.km_ext;
            if !km.is_finite() || (m.exc.streamed_stiffness() && km.value(self.t) <= 0.0) {
                return Err(self.error(
                    SimErrorKind::Input,
                    format!(
                        "input {} must be a finite positive stiffness",
                        self.input_name(Input::KmExt(j))
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Integrate to `t_end`, locating every contact event on the way. Steps end exactly at
    /// `t_end`. Allocates nothing.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), SimError> {
        // A stop time behind the current one by rounding (a master's accumulated grid) is a no-op.
        let slack = 1e-12 * self.t.abs().max(1.0);
        if !t_end.is_finite() || t_end < self.t - slack {
            return Err(self.error(
                SimErrorKind::StopTime { t_end },
                format!(
                    "cannot advance to t = {t_end} s (current time {} s)",
                    self.t
                ),
            ));
        }
        self.check_inputs()?;
        if !self.f0_valid {
            self.refresh();
        }
        if self.expo.is_some() {
            self.advance_exponential(t_end);
            self.fill_outputs();
            return Ok(());
        }
        let span = t_end - self.t;
        let max_steps = 1_000_000 + 100 * (span / self.options.max_step).ceil() as u64;
        let mut steps = 0u64;
        while self.t < t_end {
            steps += 1;
            if steps > max_steps {
                return Err(self.error(
                    SimErrorKind::TooManySteps { limit: max_steps },
                    format!("more than {max_steps} steps for {span} s"),
                ));
            }
            self.step_towards(t_end)?;
        }
        self.fill_outputs();
        Ok(())
    }

    /// Exponential method: equal steps of at most `max_step` that end exactly at `t_end`.
    fn advance_exponential(&mut self, t_end: f64) {
        let span = t_end - self.t;
        if span <= 0.0 {
            return;
        }
        let m = (span / self.options.max_step * (1.0 - 1e-9))
            .ceil()
            .max(1.0);
        let h = span / m;
        if let Some(e) = self.expo.as_mut() {
            e.prop.prepare(h);
        }
        let t_start = self.t;
        for k in 1..=m as u64 {
            let t1 = if k == m as u64 {
                t_end
            } else {
                t_start + k as f64 * h
            };
            self.exponential_step(t1);
        }
    }

    /// One exponential step from `self.t` to `t1` (the propagators are prepared).
    fn exponential_step(&mut self, t1: f64) {
        let Some(mut ex) = self.expo.take() else {
            return;
        };
        let (t0, h) = (self.t, t1 - self.t);
        let (n, nm, acc) = (self.sys.n(), ex.prop.meshes(), self.sys.layout.acc);
        // Excitation at the nodes: a zero structure state carrying theta_p.
        self.y_ev.fill(0.0);
        let mut theta = [0.0; exponential::Q];
        for (i, c) in exponential::NODES.iter().enumerate() {
            let ti = t0 + c * h;
            theta[i] = self.theta_at(ti);
            if let Some(it) = self.sys.layout.theta {
                self.y_ev[it] = theta[i];
            }
            for j in 0..nm {
                let s = self.sys.mesh_at_rest(j, ti, &self.y_ev);
                ex.node_exc[i * nm + j] = s;
                ex.w_nodes[i * nm + j] = s.w;
            }
        }
        ex.w_z[..2 * n].copy_from_slice(&self.y[..2 * n]);
        ex.prop.coefficients(&ex.w_nodes, &mut ex.w_z[2 * n..]);
        // Work integrals (Gauss quadrature of the powers) and receiver source at the nodes.
        let mut work = [0.0; system::N_WORK];
        for (i, (c, wt)) in exponential::NODES
            .iter()
            .zip(exponential::WEIGHTS)
            .enumerate()
        {
            let ti = t0 + c * h;
            ex.prop.apply(i, &ex.w_z, &mut self.y_ev);
            let exc = &ex.node_exc[i * nm..(i + 1) * nm];
            let p = self.sys.linear_powers(&self.y_ev, exc);
            for (w, p) in work.iter_mut().zip(p) {
                *w += wt * h * p;
            }
            let w = ex.w_nodes[i * nm..(i + 1) * nm].iter().copied();
            let a = ex.prop.output(&self.y_ev[..2 * n], w);
            let mut e = self.acoustics.emission_at(&self.y_ev[..2 * n], a);
            e.erp = self.erp(&self.y_ev[n..2 * n]);
            if let Some(it) = self.sys.layout.theta {
                self.y_ev[it] = theta[i];
            }
            let period = self.period(ti, &self.y_ev);
            self.acoustics.advance(ti, e, period);
            if self.atv.receivers() > 0 {
                // The patches' accelerations at the node (the propagator gives the radiators'
                // source only).
                self.sys.rhs(ti, &self.y_ev, &mut self.f_ev);
                let patches = self.sys.patches.as_ref();
                let a = &self.f_ev[n..2 * n];
                self.atv.advance(ti, patches, &self.y_ev, a, period);
            }
        }
        ex.prop.apply(exponential::Q, &ex.w_z, &mut self.y_ev);
        self.expo = Some(ex);
        self.y[..2 * n].copy_from_slice(&self.y_ev[..2 * n]);
        for (y, w) in self.y[acc..].iter_mut().zip(work) {
            *y += w;
        }
        self.t = t1;
        self.pin_theta();
        self.stats.steps += 1;
        self.sys.rhs(t1, &self.y, self.solver.stepper.f0_mut());
        self.hear_step_end();
    }

    /// The receivers take the step end `(t, y)` with the accelerations of `f0`.
    fn hear_step_end(&mut self) {
        let n = self.sys.n();
        let f = &self.solver.stepper.f0()[n..2 * n];
        let e = self.emit(&self.y, f);
        let period = self.period(self.t, &self.y);
        self.acoustics.advance(self.t, e, period);
        let patches = self.sys.patches.as_ref();
        self.atv.advance(self.t, patches, &self.y, f, period);
    }

    /// One attempted step towards `t_end` (accepted, rejected, or cut at an event).
    fn step_towards(&mut self, t_end: f64) -> Result<(), SimError> {
        let step = self
            .solver
            .step(&self.sys, self.t, &self.y, t_end)
            .map_err(|e| self.error(SimErrorKind::Step(e), e.to_string()))?;
        match step {
            Step::Rejected => self.stats.rejected += 1,
            Step::Root { t, theta } => {
                self.stats.steps += 1;
                return self.take_event(t, theta);
            }
            Step::Accepted { t, .. } => {
                self.stats.steps += 1;
                self.stalled = 0;
                self.y.copy_from_slice(self.solver.y_new());
                self.t = t;
                self.pin_theta();
                self.hear_step_end();
            }
        }
        Ok(())
    }

    /// Cut the step at the located root: state from the dense output, switch the element's
    /// mode, restart the stepper.
    fn take_event(&mut self, t_ev: f64, theta: f64) -> Result<(), SimError> {
        self.solver.dense(theta, &mut self.y_ev);
        let n = self.sys.n();
        // The acoustic source up to the event uses the old mode (left limit).
        self.sys.rhs(t_ev, &self.y_ev, &mut self.f_ev);
        let left = self.emit(&self.y_ev, &self.f_ev[n..2 * n]);
        let period = self.period(t_ev, &self.y_ev);
        self.acoustics.advance(t_ev, left, period);
        let patches = self.sys.patches.as_ref();
        self.atv
            .advance(t_ev, patches, &self.y_ev, &self.f_ev[n..2 * n], period);
        let no_progress = 1e-15 * self.t.abs().max(1.0) + 1e-9 * self.options.max_step.min(1e-3);
        let stalled = t_ev - self.t <= no_progress;
        if stalled {
            self.stalled += 1;
            if self.stalled > MAX_STALLED_EVENTS {
                return Err(self.error(SimErrorKind::Chattering { events: MAX_STALLED_EVENTS }, format!("{MAX_STALLED_EVENTS} contact changes without time progress (chattering contact)")));
            }
        } else {
            self.stalled = 0;
        }
        self.y.copy_from_slice(&self.y_ev);
        self.t = t_ev;
        // No re-pinning of theta_p here: the located state is on the new side of its root, and
        // moving the phase by a rounding step could put it back on the old side, so that the
        // classification below would keep the old mode and the same root would be found again
        // at once, forever (the next accepted step pins theta_p).
        // Every element is re-classified: roots that coincide (a flank and the clip of an
        // undamped mesh) switch together.
        let modes_before = self.stats.events;
        let clip_before = self.clip_bits();
        self.reclassify();
        if stalled && self.stalled >= 2 && self.stats.events == modes_before {
            // The clip switches back and forth without progress: the unclipped force slides
            // along zero; apply the clip continuously there.
            let clip_after = self.clip_bits();
            for j in 0..self.sys.meshes.len() {
                if (clip_before >> j) & 1 != (clip_after >> j) & 1 || self.stalled >= 4 {
                    self.sys.sliding[j] = self.sys.mode[j] != 0;
                    self.sys.clipped[j] = false;
                }
            }
        }
        self.refresh();
        let f = &self.solver.stepper.f0()[n..2 * n];
        let a = self.emit(&self.y, f).a;
        self.acoustics.jump(a);
        self.atv.jump(self.sys.patches.as_ref(), &self.y, f);
        Ok(())
    }

    /// The receivers' emission of the state `y` with accelerations `a`, and the patches' ERP.
    fn emit(&self, y: &[f64], a: &[f64]) -> acoustic::Emission {
        let mut e = self.acoustics.emission(y, a);
        e.erp = self.erp(&y[a.len()..2 * a.len()]);
        e
    }

    /// Instantaneous ERP of the velocities `v` (0 without patches).
    fn erp(&self, v: &[f64]) -> f64 {
        self.sys.patches.as_ref().map_or(0.0, |p| p.power(v))
    }

    /// First mesh's phase in mesh periods (a 1 ms clock without meshes).
    fn period(&self, t: f64, y: &[f64]) -> f64 {
        if self.sys.meshes.is_empty() {
            return t * 1000.0;
        }
        self.sys.phase(0, t, y).0 / std::f64::consts::TAU
    }

    fn fill_outputs(&mut self) {
        let n = self.sys.n();
        let (t, y) = (self.t, &self.y);
        let f = self.solver.stepper.f0();
        let (q, v, a) = (&y[..n], &y[n..2 * n], &f[n..2 * n]);
        let dof = self.sys.dof();
        let (coords, rest) = self.outputs.split_at_mut(3 * dof);
        match &self.sys.basis {
            Some(b) => b.recover(q, v, a, coords),
            None => {
                for (i, c) in coords.chunks_exact_mut(3).enumerate() {
                    c.copy_from_slice(&[q[i], v[i], a[i]]);
                }
            }
        }
        let o = rest;
        let mut k = 0;
        let mut push = |v: f64| {
            o[k] = v;
            k += 1;
        };
        for j in 0..self.sys.meshes.len() {
            let s = self.sys.mesh_state(j, t, y);
            push(s.delta);
            push(s.x);
            push(s.fm);
            push(f64::from(s.contact));
            push(self.contact_events[j] as f64);
        }
        for j in 0..self.sys.bearings.len() {
            push(self.sys.bearing_output(j, y));
        }
        for r in 0..self.acoustics.receivers() {
            push(self.acoustics.pressure(r, t));
            push(self.acoustics.spl_fast(r));
            push(self.acoustics.spl_steady(r));
        }
        for r in 0..self.atv.receivers() {
            push(self.atv.pressure(r, t));
            push(self.atv.spl_fast(r));
            push(self.atv.spl_steady(r));
            push(self.atv.fir_error(r));
        }
        if let Some(patches) = &self.sys.patches {
            push(patches.power(&y[n..2 * n]));
            let (fast, steady) = self.acoustics.erp_levels();
            push(fast);
            push(steady);
        }
        let w = &y[self.sys.layout.acc..];
        let e = self.sys.energy(t, y);
        push(e);
        push(w[W_EXT]);
        push(w[W_PARAM]);
        push(w[W_TE]);
        push(w[D_STRUCT]);
        push(w[D_MESH]);
        let supplied =
            w[W_EXT] + w[W_PARAM] + w[W_TE] - w[D_STRUCT] - w[D_MESH] + self.energy_jumps;
        push(e - self.e0 - supplied);
        let (theta, omega) = match self.sys.layout.theta {
            Some(it) => (y[it], self.sys.omega(t)),
            None => (0.0, 0.0),
        };
        push(self.static_residual);
        push(self.sys.basis.as_ref().map_or(0.0, |b| b.truncation));
        for shaft in &self.sys.shafts {
            let (q, v) = (
                system::dot(&shaft.terms, y),
                system::dot(&shaft.terms, &y[n..]),
            );
            push((shaft.ratio * omega + v) * (30.0 / std::f64::consts::PI));
            push(shaft.ratio * theta + q);
        }
        for (_, members) in &self.sys.groups {
            let force = |j: usize| self.sys.mesh_state(j, t, y).fm;
            let mean = members.iter().map(|&j| force(j)).sum::<f64>() / members.len() as f64;
            for &j in members {
                // Equal sharing of nothing when the group carries no load.
                push(if mean.abs() > 0.0 {
                    force(j) / mean
                } else {
                    1.0
                });
            }
        }
        for terms in &self.sys.points {
            let sum = |x: &[f64]| terms.iter().map(|&(i, c)| c * x[i]).sum::<f64>();
            push(sum(&y[..n]));
            push(sum(&y[n..2 * n]));
            push(sum(&f[n..2 * n]));
        }
    }

    /// Current outputs in the order of `output_specs` (Integer outputs as whole numbers).
    pub fn outputs(&self) -> &[f64] {
        &self.outputs
    }

    /// Time derivative `order` of output `index` where it follows from the state: of every
    /// `_u` (orders 1, 2), `_v` (order 1) and `_dte` (order 1). `None` otherwise.
    pub fn output_derivative(&self, index: usize, order: u32) -> Option<f64> {
        let (n, dof) = (self.sys.n(), self.sys.dof());
        let f = self.solver.stepper.f0();
        if index < 3 * dof {
            let (i, which) = (index / 3, index % 3);
            return match (which, order) {
                (0, 1) => Some(self.sys.coordinate(i, &self.y[n..2 * n])),
                (0, 2) | (1, 1) => Some(self.sys.coordinate(i, &f[n..2 * n])),
                _ => None,
            };
        }
        let m = index - 3 * dof;
        if m < 5 * self.sys.meshes.len() && m.is_multiple_of(5) && order == 1 {
            return Some(self.sys.mesh_state(m / 5, self.t, &self.y).delta_d);
        }
        None
    }

    /// Versioned byte form of the complete state (header, then [`Simulator::visit_fields`]).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::default();
        let mut head = StateHeader::of(self);
        // Writing into a Vec cannot fail; the field list needs `&mut`, so it visits a copy.
        let _ = head.visit(&mut w);
        let _ = self.clone().visit_fields(&mut w);
        w.buf
    }

    /// Restore a state written by `to_bytes` for the same model, parameters and mesh
    /// excitations (solver options included). On error nothing changes.
    pub fn restore_bytes(&mut self, bytes: &[u8]) -> Result<(), SimError> {
        let restored = self.read_state(bytes).map_err(|reason| {
            self.error(
                SimErrorKind::State,
                format!("cannot restore the state: {reason}"),
            )
        })?;
        *self = restored;
        Ok(())
    }

    fn read_state(&self, bytes: &[u8]) -> Result<Simulator, String> {
        let mut r = Reader::new(bytes);
        let mut head = StateHeader::default();
        head.visit(&mut r)?;
        let options = head.options()?;
        let mut s = if options == self.options {
            self.clone()
        } else {
            // A fresh simulator has the model file's excitation: a state of one with other mesh
            // excitations fails the fingerprint check below instead of continuing wrongly.
            Simulator::new(&self.model, &options).map_err(|e| e.reason)?
        };
        if head.fingerprint != s.fingerprint() {
            return Err(
                "the state belongs to a different model, parameter set or mesh excitation".into(),
            );
        }
        s.visit_fields(&mut r)?;
        if !r.finished() {
            return Err("trailing bytes after the state".into());
        }
        s.check_restored()?;
        s.fill_outputs();
        Ok(s)
    }

    /// What every state written by `to_bytes` satisfies: a state that parses but breaks one of
    /// these (edited or corrupted bytes with a matching checksum) is refused instead of making the
    /// next step run away (a time far ahead of the acoustic grid would sample it for hours).
    fn check_restored(&self) -> Result<(), String> {
        let finite = |x: f64| x.is_finite();
        if !finite(self.t) {
            return Err(format!("time {} is not finite", self.t));
        }
        if !self.y.iter().copied().all(finite)
            || !self.solver.stepper.f0().iter().copied().all(finite)
        {
            return Err("the state vector or its derivative is not finite".into());
        }
        if !(self.solver.h_next > 0.0 && finite(self.solver.h_next)) {
            return Err(format!(
                "next step size {} is not positive and finite",
                self.solver.h_next
            ));
        }
        if !(self.solver.ctrl.err_old > 0.0 && finite(self.solver.ctrl.err_old)) {
            return Err(
                "the step-size controller's error memory is not positive and finite".into(),
            );
        }
        if ![
            self.e0,
            self.energy_jumps,
            self.theta_anchor,
            self.static_residual,
        ]
        .iter()
        .copied()
        .all(finite)
        {
            return Err("an energy, angle anchor or residual field is not finite".into());
        }
        self.acoustics.check_restored(self.t)?;
        self.atv.check_restored(self.t)
    }

    /// The field list of the state after the header: one list for writing and reading.
    fn visit_fields<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        self.t.visit(v)?;
        codec::fixed(v, &mut self.y, "state vector")?;
        codec::fixed(v, self.solver.stepper.f0_mut(), "derivative")?;
        self.f0_valid.visit(v)?;
        codec::fixed(v, &mut self.sys.mode, "contact modes")?;
        codec::fixed(v, &mut self.sys.clipped, "clip states")?;
        codec::fixed(v, &mut self.sys.sliding, "sliding states")?;
        codec::fixed(v, &mut self.solver.roots_prev, "root values")?;
        let inp = &mut self.sys.inputs;
        for s in [
            &mut inp.speed,
            &mut inp.mesh_load,
            &mut inp.drive_torque,
            &mut inp.load_torque,
        ] {
            s.visit(v)?;
        }
        // The streamed mesh inputs: every te_ext, then every km_ext.
        for m in self.sys.meshes.iter_mut() {
            m.exc.te_ext.visit(v)?;
        }
        for m in self.sys.meshes.iter_mut() {
            m.exc.km_ext.visit(v)?;
        }
        self.solver.h_next.visit(v)?;
        self.solver.ctrl.err_old.visit(v)?;
        self.solver.stepper.visit_cache(v)?;
        codec::fixed(v, &mut self.contact_events, "contact counters")?;
        self.e0.visit(v)?;
        self.energy_jumps.visit(v)?;
        self.stats.steps.visit(v)?;
        self.stats.rejected.visit(v)?;
        self.stats.events.visit(v)?;
        self.last_event.visit(v)?;
        self.stalled.visit(v)?;
        self.theta_anchor.visit(v)?;
        self.static_residual.visit(v)?;
        let mut h = self
            .expo
            .as_ref()
            .map_or(f64::NAN, |e| e.prop.step_length());
        h.visit(v)?;
        if let Some(e) = self.expo.as_mut() {
            if h > 0.0 && h.is_finite() {
                e.prop.set_step_length(h);
            }
        }
        let (acoustics, atv) = (&mut self.acoustics, &mut self.atv);
        v.part(&mut |p| match p {
            codec::Part::Write(w) => {
                acoustics.write(w);
                atv.write(w);
                Ok(())
            }
            codec::Part::Read(r) => {
                acoustics.read(r)?;
                atv.read(r)
            }
        })
    }

    /// Identifies what a state depends on besides its own fields: the model with all its values
    /// and the excitation of every mesh (descriptor tables included).
    fn fingerprint(&self) -> u64 {
        use sha2::{Digest, Sha256};
        let mut h = Sha256::new();
        h.update(serde_json::to_string(self.model.spec()).unwrap_or_default());
        for m in &self.sys.meshes {
            // Debug writes every number in its shortest round-trip form. The streamed inputs
            // are state, not part of the fingerprint.
            let e = &m.exc;
            h.update(format!(
                "{:?}|{:?}|{}|{:?}|{:?}",
                e.source,
                e.tooth,
                e.external_stiffness,
                e.mesh_damping,
                m.c_m.to_bits()
            ));
        }
        let d = h.finalize();
        u64::from_le_bytes([d[0], d[1], d[2], d[3], d[4], d[5], d[6], d[7]])
    }

    /// The value, derivatives and start time of an input as last set (`None`: the model has
    /// no such input). Hosts report inputs from here; the simulator is their only owner.
    pub fn input_signal(&self, input: Input) -> Option<Signal> {
        self.signal(input).copied()
    }
}

/// What a state starts with: the format, the fingerprint and the solver options.
#[derive(Debug, Default)]
struct StateHeader {
    fingerprint: u64,
    method: u64,
    rtol: f64,
    atol: f64,
    max_step: f64,
    modal_cutoff: f64,
}

impl StateHeader {
    fn of(s: &Simulator) -> StateHeader {
        StateHeader {
            fingerprint: s.fingerprint(),
            method: s.options.method.code() as u64,
            rtol: s.options.rtol,
            atol: s.options.atol,
            max_step: s.options.max_step,
            modal_cutoff: s.options.modal_cutoff,
        }
    }

    fn options(&self) -> Result<SolverOptions, String> {
        let method = i64::try_from(self.method)
            .ok()
            .and_then(Method::from_code)
            .ok_or_else(|| format!("unknown method code {}", self.method))?;
        Ok(SolverOptions {
            method,
            rtol: self.rtol,
            atol: self.atol,
            max_step: self.max_step,
            modal_cutoff: self.modal_cutoff,
        })
    }
}

impl Codec for StateHeader {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        codec::tag(v, state_io::MAGIC, "a GearboxNVH state")?;
        let mut version = state_io::VERSION;
        version.visit(v)?;
        if version != state_io::VERSION {
            return Err(format!(
                "state format version {version}, this build reads {}",
                state_io::VERSION
            ));
        }
        self.fingerprint.visit(v)?;
        self.method.visit(v)?;
        self.rtol.visit(v)?;
        self.atol.visit(v)?;
        self.max_step.visit(v)?;
        self.modal_cutoff.visit(v)
    }
}

fn real(name: &str, unit: &'static str, description: &str) -> VariableSpec {
    VariableSpec {
        name: name.into(),
        unit,
        description: description.into(),
        kind: ValueKind::Real,
        role: Role::Value,
        derivative: None,
    }
}

fn integer(name: &str, description: &str, role: Role) -> VariableSpec {
    VariableSpec {
        name: name.into(),
        unit: "",
        description: description.into(),
        kind: ValueKind::Integer,
        role,
        derivative: None,
    }
}
