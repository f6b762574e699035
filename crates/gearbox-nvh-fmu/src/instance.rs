//! The safe FMU instance: variable values, the state machine, logging and the transient
//! simulator. No `unsafe` here; the C shims in `ffi` convert pointers and call one method.
//!
//! Choices where the standard leaves room (documented in the FMU's documentation/index.html):
//! - A call that is illegal in the current state, or has a bad argument (null pointer, unknown
//!   value reference, wrong type, NaN/inf, write to a fixed parameter after initialization),
//!   returns `fmi2Error`, logs why, and has no effect: the instance stays in its state and
//!   remains usable. Only a panic (a bug) moves the instance to the Fatal state.
//! - A solver failure in `fmi2DoStep` returns `fmi2Discard`; the instance is in StepFailed,
//!   `fmi2GetRealStatus(fmi2LastSuccessfulTime)` says where the solver stopped and
//!   `fmi2GetBooleanStatus(fmi2Terminated)` is true. The master may restore an FMU state.
//! - `currentCommunicationPoint` is compared with the FMU's time with a tolerance of
//!   `1e-9*max(|t|,|tc|) + 1e-3*h`; inside it the FMU re-synchronises to the master's time
//!   (the step ends at exactly `tc + h`), outside it the call is refused.
//! - fmi2SetupExperiment's tolerance, when defined, sets `sol_rtol` unless the master set
//!   `sol_rtol` itself.
//! - Excitation descriptors (the packaged `resources/excitation.{json,csv}` and the files named by
//!   `<mesh>_excitation_file`) are read when the simulator is built; a bad file makes
//!   fmi2ExitInitializationMode return `fmi2Error` with the file and the loader's reason, and
//!   the instance stays in initialization mode, where the master may fix the parameter.
//! - Parameters are validated as a whole model (model-file checks) when initialization needs
//!   the simulator (fmi2ExitInitializationMode or a get of an output in initialization mode).

use crate::description::{self, MAX_OUTPUT_DERIVATIVE_ORDER};
use crate::state::{Call, State};
use crate::uri;
use crate::variables::{
    Binding, Causality, DerivativeSource, ExcitationSource, VarType, VariableTable,
};
use gearbox_nvh::excitation::{Descriptor, Excitation, MeshExcitation};
use gearbox_nvh::model::params::{self, Target};
use gearbox_nvh::model::{Model, ModelFile};
use gearbox_nvh::transient::{Simulator, SolverOptions};
use std::ffi::{c_char, CString};
use std::path::{Path, PathBuf};

use fmi2_cs::{discard, Categories, LogCategory, StateRegistry};
pub use fmi2_cs::{error, FmiError, FmiResult, LogSink, Status};

/// fmi2StatusKind.
pub const DO_STEP_STATUS: i32 = 0;
pub const PENDING_STATUS: i32 = 1;
pub const LAST_SUCCESSFUL_TIME: i32 = 2;
pub const TERMINATED: i32 = 3;

/// Everything an FMU state captures: the mutable part of an instance.
#[derive(Debug, Clone)]
pub struct Dynamic {
    state: State,
    spec: ModelFile,
    rtol_set_by_master: bool,
    start_time: f64,
    stop_time: Option<f64>,
    inputs: Vec<f64>,
    /// First and second time derivatives of each input.
    input_derivatives: Vec<[f64; 2]>,
    sim: Option<Simulator>,
    /// Parameters or solver options changed since `sim` was built.
    dirty: bool,
    last_successful_time: f64,
    last_step_status: Status,
    terminated: bool,
    /// Outputs at the start of the last step and its length (output derivative estimates).
    prev_outputs: Vec<f64>,
    last_h: f64,
    /// Per mesh: `<mesh>_excitation_source` (an [`ExcitationSource`] code).
    exc_source: Vec<i32>,
    /// Per mesh: `<mesh>_excitation_file`.
    exc_file: Vec<String>,
}

/// Where the excitation of the meshes comes from, fixed at instantiation.
struct ExcitationContext {
    /// The unzipped `resources/` directory (relative descriptor paths are resolved against it).
    resources: Option<PathBuf>,
    /// The descriptor packaged in `resources/` (for the first mesh), with its file name.
    packaged: Option<(String, Descriptor)>,
}

pub struct Instance {
    name: String,
    guid: String,
    base: Model,
    table: VariableTable,
    exc: ExcitationContext,
    /// Strings handed out by the last fmi2GetString (valid until the next call).
    strings: Vec<CString>,
    categories: Categories,
    sink: Box<dyn LogSink>,
    d: Dynamic,
    /// FMU states handed out and not yet freed.
    pub fmu_states: StateRegistry<Dynamic>,
}

/// Tolerance for comparing communication points.
pub fn time_tolerance(t: f64, tc: f64, h: f64) -> f64 {
    1e-9 * t.abs().max(tc.abs()) + 1e-3 * h.abs()
}

/// The solver options an instance of `model` runs with: the model file's `solver` section,
/// whose values are the FMU parameters `sol_*`. References computed with the library use the
/// same.
pub fn solver_options(model: &Model) -> SolverOptions {
    SolverOptions::from_model(model)
}

/// File names the packager gives a descriptor in `resources/`, by the form it was in.
pub const EXCITATION_FILES: [&str; 2] = ["excitation.json", "excitation.csv"];

/// The descriptor packaged in a resources directory, if any: `(file name, descriptor)`.
pub fn packaged_descriptor(dir: &Path) -> Result<Option<(String, Descriptor)>, String> {
    for f in EXCITATION_FILES {
        let p = dir.join(f);
        if p.is_file() {
            let d = Descriptor::load(&p)
                .map_err(|e| format!("the packaged excitation descriptor resources/{f}: {e}"))?;
            return Ok(Some((f.to_string(), d)));
        }
    }
    Ok(None)
}

/// Load the model that an instance runs: from `resources/model.json`, or the built-in benchmark
/// for a null or empty resource location.
pub fn load_model(location: Option<&str>) -> Result<Model, String> {
    match location {
        None => Ok(Model::benchmark()),
        Some(l) if l.trim().is_empty() => Ok(Model::benchmark()),
        Some(l) => {
            let dir = uri::resource_dir(l)?;
            let path = dir.join(uri::MODEL_FILE);
            Model::load(&path).map_err(|e| format!("cannot load the model from resources: {e}"))
        }
    }
}

fn normalise_guid(g: &str) -> String {
    g.trim()
        .trim_start_matches('{')
        .trim_end_matches('}')
        .to_ascii_lowercase()
}

impl Instance {
    /// fmi2Instantiate (Co-Simulation): load the model, check the GUID.
    pub fn new(
        name: &str,
        guid: &str,
        location: Option<&str>,
        logging_on: bool,
        sink: Box<dyn LogSink>,
    ) -> Result<Instance, (Box<dyn LogSink>, String)> {
        let base = match load_model(location) {
            Ok(m) => m,
            Err(e) => return Err((sink, e)),
        };
        let resources = match location {
            Some(l) if !l.trim().is_empty() => match uri::resource_dir(l) {
                Ok(d) => Some(d),
                Err(e) => return Err((sink, e)),
            },
            _ => None,
        };
        let packaged = match resources.as_deref().map(packaged_descriptor) {
            Some(Ok(p)) => p,
            Some(Err(e)) => return Err((sink, e)),
            None => None,
        };
        if let (Some((f, d)), Some(m)) = (&packaged, base.spec().meshes.first()) {
            if let Err(e) = Excitation::from_descriptor(m, d) {
                return Err((
                    sink,
                    format!("the packaged excitation descriptor resources/{f}: {e}"),
                ));
            }
        }
        let table = VariableTable::new(&base);
        let own = description::guid(&base, &table);
        if normalise_guid(guid) != normalise_guid(&own) {
            let msg = format!(
                "GUID mismatch: the master passed {guid} but the model in the resources (model `{}`) has {own}; the modelDescription.xml does not belong to this model file",
                base.spec().name
            );
            return Err((sink, msg));
        }
        let d = Self::initial(&base, &table);
        Ok(Instance {
            name: name.to_string(),
            guid: own,
            base,
            table,
            exc: ExcitationContext {
                resources,
                packaged,
            },
            strings: Vec::new(),
            categories: Categories::new(logging_on),
            sink,
            d,
            fmu_states: StateRegistry::default(),
        })
    }

    fn initial(base: &Model, table: &VariableTable) -> Dynamic {
        let inputs: Vec<f64> = Simulator::input_specs(base)
            .iter()
            .map(|s| s.start)
            .collect();
        Dynamic {
            state: State::Instantiated,
            spec: base.spec().clone(),
            rtol_set_by_master: false,
            start_time: 0.0,
            stop_time: None,
            input_derivatives: vec![[0.0; 2]; inputs.len()],
            inputs,
            sim: None,
            dirty: true,
            last_successful_time: 0.0,
            last_step_status: Status::Ok,
            terminated: false,
            prev_outputs: vec![0.0; table.n_outputs],
            last_h: 0.0,
            exc_source: vec![ExcitationSource::Automatic as i32; base.spec().meshes.len()],
            exc_file: vec![String::new(); base.spec().meshes.len()],
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn guid(&self) -> &str {
        &self.guid
    }

    pub fn state(&self) -> State {
        self.d.state
    }

    pub fn table(&self) -> &VariableTable {
        &self.table
    }

    /// Mark the instance unusable after a panic.
    pub fn set_fatal(&mut self) {
        self.d.state = State::Fatal;
    }

    // ----- logging -----------------------------------------------------------------------

    fn enabled(&self, cat: LogCategory) -> bool {
        self.categories.enabled(cat)
    }

    /// Log a message of a status. Errors and fatal errors are always reported; warnings and
    /// discards when their category (or logAll) is enabled.
    pub fn log_status(&self, status: Status, message: &str) {
        let (cat, always) = LogCategory::of_status(status);
        if always || self.enabled(cat) {
            self.sink.log(status, cat.name(), message);
        }
    }

    /// Log an API call (category logCalls).
    pub fn log_call(&self, call: Call) {
        if self.enabled(LogCategory::Calls) {
            self.sink
                .log(Status::Ok, LogCategory::Calls.name(), call.name());
        }
    }

    /// The state-machine check, in one place.
    pub fn check(&self, call: Call) -> FmiResult<()> {
        fmi2_cs::state::check(self.d.state, call)
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> FmiResult {
        self.categories.set(on, categories)
    }

    // ----- life cycle ---------------------------------------------------------------------

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> FmiResult {
        if !start.is_finite() {
            return Err(error(format!("startTime {start} is not finite")));
        }
        if let Some(s) = stop {
            if !s.is_finite() || s < start {
                return Err(error(format!(
                    "stopTime {s} is not a finite time >= startTime {start}"
                )));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(error(format!("tolerance {tol} is not a positive number")));
            }
            if !self.d.rtol_set_by_master {
                params::set(&mut self.d.spec, Target::SolverRtol, tol);
                self.d.dirty = true;
            }
        }
        self.d.start_time = start;
        self.d.stop_time = stop;
        self.d.last_successful_time = start;
        self.d.dirty = true;
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.d.state = State::InitializationMode;
        Ok(Status::Ok)
    }

    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        self.ensure_sim()?;
        // Inputs set before now (a mesh load, a streamed TE) define the static start state.
        if let Some(sim) = self.d.sim.as_mut() {
            sim.start_from_static_state();
            self.d.prev_outputs.copy_from_slice(sim.outputs());
        }
        self.d.state = State::StepComplete;
        self.d.last_successful_time = self.d.start_time;
        Ok(Status::Ok)
    }

    pub fn terminate(&mut self) -> FmiResult {
        self.d.state = State::Terminated;
        Ok(Status::Ok)
    }

    pub fn reset(&mut self) -> FmiResult {
        self.d = Self::initial(&self.base, &self.table);
        Ok(Status::Ok)
    }

    /// The excitation mesh `mesh` of `model` runs with, from the source and file parameters:
    /// `None` keeps the model file's Fourier series.
    fn mesh_excitation(
        &self,
        model: &Model,
        mesh: usize,
        source: i32,
        file: &str,
    ) -> FmiResult<Option<Excitation>> {
        let m = &model.spec().meshes[mesh];
        let param = |s: &str| format!("{}_excitation_{s}", m.name);
        let source = ExcitationSource::from_code(source).ok_or_else(|| {
            error(format!(
                "{} = {source} is not -1, 0, 1 or 2",
                param("source")
            ))
        })?;
        if source == ExcitationSource::Fourier {
            return Ok(None);
        }
        if source == ExcitationSource::Streamed {
            let mut e = Excitation::from_mesh(m);
            e.source = MeshExcitation::Streamed;
            return Ok(Some(e));
        }
        // the descriptor: the named file, else the packaged one (first mesh)
        let descriptor: Option<(String, std::borrow::Cow<Descriptor>)> = if !file.is_empty() {
            let p = Path::new(file);
            let path = match (&self.exc.resources, p.is_relative()) {
                (Some(r), true) => r.join(p),
                _ => p.to_path_buf(),
            };
            let d = Descriptor::load(&path).map_err(|e| {
                error(format!(
                    "{} = {file:?} ({}): {e}",
                    param("file"),
                    path.display()
                ))
            })?;
            Some((
                format!("{} = {file:?}", param("file")),
                std::borrow::Cow::Owned(d),
            ))
        } else {
            match (&self.exc.packaged, mesh) {
                (Some((f, d)), 0) => Some((
                    format!("the packaged descriptor resources/{f}"),
                    std::borrow::Cow::Borrowed(d),
                )),
                _ => None,
            }
        };
        match descriptor {
            Some((what, d)) => Excitation::from_descriptor(m, &d)
                .map(Some)
                .map_err(|e| error(format!("{what}: {e}"))),
            None if source == ExcitationSource::Table => Err(error(format!(
                "{} = 1 (descriptor table) but there is no descriptor: {} is empty and the FMU has no packaged descriptor{}",
                param("source"),
                param("file"),
                if mesh == 0 { "" } else { " for this mesh" }
            ))),
            None => Ok(None),
        }
    }

    /// A simulator for `spec` with the instance's excitation settings, at the start time.
    fn build_sim(
        &self,
        spec: &ModelFile,
        start_time: f64,
        exc_source: &[i32],
        exc_file: &[String],
    ) -> FmiResult<Simulator> {
        let model = Model::new(spec.clone(), &spec.name)
            .map_err(|e| error(format!("the parameters do not form a valid model: {e}")))?;
        let options = solver_options(&model);
        let mut sim = Simulator::new(&model, &options)
            .map_err(|e| error(format!("cannot start the transient solver: {e}")))?;
        sim.set_time(start_time);
        for k in 0..spec.meshes.len() {
            if let Some(e) = self.mesh_excitation(&model, k, exc_source[k], &exc_file[k])? {
                sim.set_mesh_excitation(k, &e)
                    .map_err(|e| error(format!("cannot use the excitation: {e}")))?;
            }
        }
        Ok(sim)
    }

    /// Build the simulator from the current parameters if they changed.
    fn ensure_sim(&mut self) -> FmiResult<()> {
        if self.d.sim.is_some() && !self.d.dirty {
            return Ok(());
        }
        let mut sim = self.build_sim(
            &self.d.spec,
            self.d.start_time,
            &self.d.exc_source,
            &self.d.exc_file,
        )?;
        let model = sim.model().clone();
        for (i, s) in Simulator::input_specs(&model).iter().enumerate() {
            sim.set_input(s.input, self.d.inputs[i]);
            for (o, &dv) in self.d.input_derivatives[i].iter().enumerate() {
                if dv != 0.0 {
                    sim.set_input_derivative(s.input, o as u32 + 1, dv);
                }
            }
        }
        self.d.prev_outputs.copy_from_slice(sim.outputs());
        self.d.sim = Some(sim);
        self.d.dirty = false;
        Ok(())
    }

    // ----- get and set ----------------------------------------------------------------------

    fn var(&self, vr: u32, ty: VarType) -> FmiResult<usize> {
        let v = self
            .table
            .get(vr)
            .ok_or_else(|| error(format!("unknown value reference {vr}")))?;
        if v.ty != ty {
            return Err(error(format!(
                "value reference {vr} ({}) is {}, not {}",
                v.name,
                v.ty.as_str(),
                ty.as_str()
            )));
        }
        Ok(vr as usize - 1)
    }

    fn value(&mut self, i: usize) -> FmiResult<f64> {
        let binding = self.table.vars[i].binding;
        Ok(match binding {
            Binding::Param(t) => params::get(&self.d.spec, t),
            Binding::Input(k, _) => self.d.inputs[k],
            Binding::ExcitationSource(m) => f64::from(self.d.exc_source[m]),
            Binding::ExcitationFile(_) => return Err(error("a String variable has no number")),
            Binding::Output(k) => {
                if self.d.state == State::InitializationMode {
                    self.ensure_sim()?;
                }
                match &self.d.sim {
                    Some(s) => s.outputs()[k],
                    None => return Err(error("outputs are not available before initialization")),
                }
            }
        })
    }

    pub fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> FmiResult {
        for (k, &r) in vr.iter().enumerate() {
            let i = self.var(r, VarType::Real)?;
            out[k] = self.value(i)?;
        }
        Ok(Status::Ok)
    }

    pub fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> FmiResult {
        for (k, &r) in vr.iter().enumerate() {
            let i = self.var(r, VarType::Integer)?;
            out[k] = self.value(i)?.round() as i32;
        }
        Ok(Status::Ok)
    }

    pub fn get_boolean(&mut self, vr: &[u32]) -> FmiResult {
        match vr.first() {
            None => Ok(Status::Ok),
            Some(r) => Err(self.no_such_type(*r, "Boolean")),
        }
    }

    /// The string values; the pointers stay valid until the next fmi2GetString (FMI 2.0
    /// section 2.1.7).
    pub fn get_string(&mut self, vr: &[u32], out: &mut [*const c_char]) -> FmiResult {
        let mut files = Vec::with_capacity(vr.len());
        for &r in vr {
            let i = self.var(r, VarType::String)?;
            let Binding::ExcitationFile(m) = self.table.vars[i].binding else {
                return Err(error(format!("value reference {r} has no string value")));
            };
            files.push(CString::new(self.d.exc_file[m].clone()).unwrap_or_default());
        }
        self.strings = files;
        for (o, s) in out.iter_mut().zip(&self.strings) {
            *o = s.as_ptr();
        }
        Ok(Status::Ok)
    }

    fn no_such_type(&self, vr: u32, ty: &str) -> FmiError {
        match self.table.get(vr) {
            Some(v) => error(format!(
                "value reference {vr} ({}) is {}, not {ty} (this FMU has no {ty} variables)",
                v.name,
                v.ty.as_str()
            )),
            None => error(format!(
                "unknown value reference {vr} (this FMU has no {ty} variables)"
            )),
        }
    }

    /// Check that variable `i` may be written with `v` now.
    fn check_write(&self, i: usize, v: f64) -> FmiResult<()> {
        let var = &self.table.vars[i];
        if !v.is_finite() {
            return Err(error(format!(
                "{} (value reference {}): value {v} is not finite",
                var.name, var.vr
            )));
        }
        match var.causality {
            Causality::Output => Err(error(format!(
                "{} (value reference {}) is an output and cannot be set",
                var.name, var.vr
            ))),
            Causality::Input => Ok(()),
            Causality::Parameter => {
                if !matches!(
                    self.d.state,
                    State::Instantiated | State::InitializationMode
                ) {
                    return Err(error(format!(
                        "{} (value reference {}) is a fixed parameter and cannot be changed after initialization (state {})",
                        var.name,
                        var.vr,
                        self.d.state.name()
                    )));
                }
                let below = var.min.is_some_and(|m| v < m);
                let above = var.max.is_some_and(|m| v > m);
                let fractional = var.ty == VarType::Integer && v.fract() != 0.0;
                if below || above || fractional {
                    return Err(error(format!(
                        "{} (value reference {}): value {v} outside [{}, {}]{}",
                        var.name,
                        var.vr,
                        var.min.map_or("-inf".into(), |m| m.to_string()),
                        var.max.map_or("inf".into(), |m| m.to_string()),
                        if fractional { " or not whole" } else { "" }
                    )));
                }
                if var.positive && v <= 0.0 {
                    return Err(error(format!(
                        "{} (value reference {}): value {v} must be > 0",
                        var.name, var.vr
                    )));
                }
                Ok(())
            }
        }
    }

    fn write(&mut self, i: usize, v: f64) {
        if self.table.vars[i].binding == Binding::Param(Target::SolverRtol) {
            self.d.rtol_set_by_master = true;
        }
        match self.table.vars[i].binding {
            Binding::Param(t) => {
                params::set(&mut self.d.spec, t, v);
                self.d.dirty = true;
            }
            Binding::Input(k, input) => {
                // A new input value starts a new interpolation segment: its derivatives are
                // cleared until the master sets them again (fmi2SetRealInputDerivatives).
                self.d.inputs[k] = v;
                self.d.input_derivatives[k] = [0.0; 2];
                if !self.d.dirty {
                    if let Some(s) = self.d.sim.as_mut() {
                        s.set_input(input, v);
                    }
                }
            }
            Binding::ExcitationSource(m) => {
                self.d.exc_source[m] = v as i32;
                self.d.dirty = true;
            }
            Binding::Output(_) | Binding::ExcitationFile(_) => {}
        }
    }

    /// Set several values: all are checked first, then all are written (no partial effect).
    fn set_values(&mut self, vr: &[u32], ty: VarType, value: impl Fn(usize) -> f64) -> FmiResult {
        for (k, &r) in vr.iter().enumerate() {
            let i = self.var(r, ty)?;
            self.check_write(i, value(k))?;
        }
        for (k, &r) in vr.iter().enumerate() {
            self.write(r as usize - 1, value(k));
        }
        Ok(Status::Ok)
    }

    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> FmiResult {
        self.set_values(vr, VarType::Real, |k| values[k])
    }

    pub fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> FmiResult {
        self.set_values(vr, VarType::Integer, |k| f64::from(values[k]))
    }

    pub fn set_boolean(&mut self, vr: &[u32]) -> FmiResult {
        match vr.first() {
            None => Ok(Status::Ok),
            Some(r) => Err(self.no_such_type(*r, "Boolean")),
        }
    }

    /// Set String parameters (`None`: the master passed a null or non-UTF-8 string). All are
    /// checked first, then all are written. The file is read when the simulator is built
    /// (fmi2ExitInitializationMode), not here.
    pub fn set_string(&mut self, vr: &[u32], values: &[Option<&str>]) -> FmiResult {
        for (k, &r) in vr.iter().enumerate() {
            let i = self.var(r, VarType::String)?;
            let var = &self.table.vars[i];
            if values[k].is_none() {
                return Err(error(format!(
                    "{} (value reference {r}): the value is a null pointer or not UTF-8",
                    var.name
                )));
            }
            if !matches!(
                self.d.state,
                State::Instantiated | State::InitializationMode
            ) {
                return Err(error(format!(
                    "{} (value reference {r}) is a fixed parameter and cannot be changed after initialization (state {})",
                    var.name,
                    self.d.state.name()
                )));
            }
        }
        for (k, &r) in vr.iter().enumerate() {
            if let Binding::ExcitationFile(m) = self.table.vars[r as usize - 1].binding {
                self.d.exc_file[m] = values[k].unwrap_or_default().to_string();
                self.d.dirty = true;
            }
        }
        Ok(Status::Ok)
    }

    // ----- derivatives ---------------------------------------------------------------------

    /// Check one input-derivative entry; returns (input index, input).
    fn input_derivative_target(
        &self,
        vr: u32,
        order: i32,
        value: f64,
    ) -> FmiResult<(usize, gearbox_nvh::transient::Input)> {
        let i = self.var(vr, VarType::Real)?;
        let var = &self.table.vars[i];
        let Binding::Input(j, input) = var.binding else {
            return Err(error(format!(
                "{} (value reference {vr}) is not an input; derivatives can only be set for inputs",
                var.name
            )));
        };
        if !(1..=2).contains(&order) {
            return Err(error(format!(
                "{}: derivative order {order} not supported (1 or 2)",
                var.name
            )));
        }
        if !value.is_finite() {
            return Err(error(format!(
                "{}: derivative value {value} is not finite",
                var.name
            )));
        }
        Ok((j, input))
    }

    /// All entries are checked first, then all are applied (no partial effect, no allocation).
    pub fn set_real_input_derivatives(
        &mut self,
        vr: &[u32],
        order: &[i32],
        values: &[f64],
    ) -> FmiResult {
        for k in 0..vr.len() {
            self.input_derivative_target(vr[k], order[k], values[k])?;
        }
        for k in 0..vr.len() {
            let (j, input) = self.input_derivative_target(vr[k], order[k], values[k])?;
            let (o, v) = (order[k], values[k]);
            self.d.input_derivatives[j][o as usize - 1] = v;
            if !self.d.dirty {
                if let Some(s) = self.d.sim.as_mut() {
                    s.set_input_derivative(input, o as u32, v);
                }
            }
        }
        Ok(Status::Ok)
    }

    pub fn get_real_output_derivatives(
        &mut self,
        vr: &[u32],
        order: &[i32],
        out: &mut [f64],
    ) -> FmiResult {
        for (k, &r) in vr.iter().enumerate() {
            let i = self.var(r, VarType::Real)?;
            let var = &self.table.vars[i];
            let Binding::Output(j) = var.binding else {
                return Err(error(format!(
                    "{} (value reference {r}) is not an output",
                    var.name
                )));
            };
            if order[k] < 1 || order[k] > MAX_OUTPUT_DERIVATIVE_ORDER {
                return Err(error(format!(
                    "{}: derivative order {} not provided (maxOutputDerivativeOrder = {MAX_OUTPUT_DERIVATIVE_ORDER})",
                    var.name, order[k]
                )));
            }
            let Some(sim) = &self.d.sim else {
                return Err(error("no simulation yet"));
            };
            let y = sim.outputs();
            out[k] = match sim.output_derivative(j, order[k] as u32) {
                Some(d) => d,
                None => match self.table.output_derivatives[j] {
                    DerivativeSource::Output(src) => y[src],
                    DerivativeSource::Difference if self.d.last_h > 0.0 => {
                        (y[j] - self.d.prev_outputs[j]) / self.d.last_h
                    }
                    DerivativeSource::Difference => 0.0,
                },
            };
        }
        Ok(Status::Ok)
    }

    pub fn get_directional_derivative(&mut self) -> FmiResult {
        Err(error(
            "directional derivatives are not provided (providesDirectionalDerivative=\"false\")",
        ))
    }

    // ----- stepping -------------------------------------------------------------------------

    /// Simulation time of the instance.
    pub fn time(&self) -> f64 {
        match &self.d.sim {
            Some(s) => s.time(),
            None => self.d.start_time,
        }
    }

    pub fn do_step(&mut self, tc: f64, h: f64) -> FmiResult {
        if !(h.is_finite() && h > 0.0) {
            return Err(error(format!(
                "communicationStepSize {h} must be a positive finite number"
            )));
        }
        if !tc.is_finite() {
            return Err(error(format!(
                "currentCommunicationPoint {tc} is not finite"
            )));
        }
        self.ensure_sim()?;
        let t = self.time();
        let tol = time_tolerance(t, tc, h);
        if (tc - t).abs() > tol {
            return Err(error(format!(
                "currentCommunicationPoint {tc} does not match the FMU time {t} (difference {:e} s beyond the tolerance {tol:e} s)",
                tc - t
            )));
        }
        let t_end = tc + h;
        if let Some(stop) = self.d.stop_time {
            if t_end > stop + time_tolerance(stop, t_end, h) {
                return Err(error(format!(
                    "the step to {t_end} would pass the stopTime {stop}"
                )));
            }
        }
        let Some(sim) = self.d.sim.as_mut() else {
            return Err(error("no simulator"));
        };
        self.d.prev_outputs.copy_from_slice(sim.outputs());
        let result = sim.advance_to(t_end);
        self.d.last_h = h;
        match result {
            Ok(()) => {
                self.d.last_successful_time = sim.time();
                self.d.last_step_status = Status::Ok;
                if self.enabled(LogCategory::Events) {
                    self.log_events(tc, t_end);
                }
                Ok(Status::Ok)
            }
            Err(e) => {
                self.d.state = State::StepFailed;
                self.d.last_successful_time = e.time;
                self.d.last_step_status = Status::Discard;
                self.d.terminated = true;
                Err(FmiError {
                    status: Status::Discard,
                    message: format!(
                        "step [{tc}, {t_end}] not completed: {e}; fmi2LastSuccessfulTime = {}",
                        e.time
                    ),
                })
            }
        }
    }

    fn log_events(&self, t0: f64, t1: f64) {
        let Some(sim) = &self.d.sim else { return };
        let y = sim.outputs();
        for &k in &self.table.event_counters {
            let n = y[k] - self.d.prev_outputs[k];
            if n > 0.0 {
                let name = &Simulator::output_specs(&self.base)[k].name;
                let msg = format!(
                    "{n} contact change(s) in [{t0}, {t1}] s ({name} = {})",
                    y[k]
                );
                self.sink.log(Status::Ok, LogCategory::Events.name(), &msg);
            }
        }
    }

    pub fn get_status(&self, kind: i32) -> FmiResult<Status> {
        match kind {
            DO_STEP_STATUS => Ok(self.d.last_step_status),
            _ => Err(discard(format!(
                "fmi2GetStatus: status kind {kind} is not provided"
            ))),
        }
    }

    pub fn get_real_status(&self, kind: i32) -> FmiResult<f64> {
        match kind {
            LAST_SUCCESSFUL_TIME => Ok(self.d.last_successful_time),
            _ => Err(discard(format!(
                "fmi2GetRealStatus: status kind {kind} is not provided"
            ))),
        }
    }

    pub fn get_integer_status(&self, kind: i32) -> FmiResult<i32> {
        Err(discard(format!(
            "fmi2GetIntegerStatus: status kind {kind} is not provided"
        )))
    }

    pub fn get_boolean_status(&self, kind: i32) -> FmiResult<bool> {
        match kind {
            TERMINATED => Ok(self.d.terminated),
            _ => Err(discard(format!(
                "fmi2GetBooleanStatus: status kind {kind} is not provided"
            ))),
        }
    }

    pub fn get_string_status(&self, kind: i32) -> FmiResult<()> {
        Err(discard(format!(
            "fmi2GetStringStatus: status kind {kind} is not provided (no asynchronous steps)"
        )))
    }

    pub fn cancel_step(&mut self) -> FmiResult {
        Err(error("no asynchronous step to cancel"))
    }

    // ----- FMU state --------------------------------------------------------------------------

    /// fmi2GetFMUstate: a new state (`None`), or overwrite the registered state `handle` in
    /// place. Returns the handle.
    pub fn get_fmu_state(&mut self, handle: Option<usize>) -> FmiResult<usize> {
        match handle {
            None => Ok(self.fmu_states.insert(self.d.clone())),
            Some(h) => {
                self.fmu_states.get_mut(h)?.clone_from(&self.d);
                Ok(h)
            }
        }
    }

    /// fmi2SetFMUstate.
    pub fn set_fmu_state(&mut self, handle: usize) -> FmiResult {
        self.d.clone_from(self.fmu_states.get(handle)?);
        Ok(Status::Ok)
    }

    /// fmi2FreeFMUstate.
    pub fn free_fmu_state(&mut self, handle: usize) -> FmiResult {
        self.fmu_states.remove(handle)?;
        Ok(Status::Ok)
    }

    /// fmi2SerializeFMUstate (and its size).
    pub fn serialize_fmu_state(&self, handle: usize) -> FmiResult<Vec<u8>> {
        Ok(self.serialize(self.fmu_states.get(handle)?))
    }

    /// fmi2DeSerializeFMUstate: into a new state (`None`) or the registered state `handle`.
    pub fn deserialize_fmu_state(
        &mut self,
        bytes: &[u8],
        handle: Option<usize>,
    ) -> FmiResult<usize> {
        let d = self.deserialize(bytes)?;
        match handle {
            None => Ok(self.fmu_states.insert(d)),
            Some(h) => {
                *self.fmu_states.get_mut(h)? = d;
                Ok(h)
            }
        }
    }

    /// The versioned byte form of a snapshot (never raw memory).
    fn serialize(&self, s: &Dynamic) -> Vec<u8> {
        let mut w = Bytes(Vec::with_capacity(256));
        w.0.extend_from_slice(STATE_MAGIC);
        w.u32(STATE_VERSION);
        w.str(&self.guid);
        w.u32(s.state as u32);
        w.u8(s.rtol_set_by_master as u8);
        w.f64(s.start_time);
        w.u8(s.stop_time.is_some() as u8);
        w.f64(s.stop_time.unwrap_or(0.0));
        // The complete model file (exact: serde_json writes shortest round-trip floats).
        w.str(&serde_json::to_string(&s.spec).unwrap_or_default());
        w.f64s(&s.inputs);
        let d: Vec<f64> = s.input_derivatives.iter().flatten().copied().collect();
        w.f64s(&d);
        w.u8(s.dirty as u8);
        w.f64(s.last_successful_time);
        w.i32(s.last_step_status as i32);
        w.u8(s.terminated as u8);
        w.f64s(&s.prev_outputs);
        w.f64(s.last_h);
        w.u64(s.exc_source.len() as u64);
        for (c, f) in s.exc_source.iter().zip(&s.exc_file) {
            w.i32(*c);
            w.str(f);
        }
        match &s.sim {
            Some(sim) => {
                w.u8(1);
                let b = sim.to_bytes();
                w.u64(b.len() as u64);
                w.0.extend_from_slice(&b);
            }
            None => w.u8(0),
        }
        w.0
    }

    fn deserialize(&self, bytes: &[u8]) -> FmiResult<Dynamic> {
        let mut r = Reader { b: bytes, pos: 0 };
        let bad = |why: &str| error(format!("serialized FMU state rejected: {why}"));
        if r.take(STATE_MAGIC.len()).map_err(|e| bad(&e))? != STATE_MAGIC {
            return Err(bad("not a GearboxNVH FMU state"));
        }
        let version = r.u32().map_err(|e| bad(&e))?;
        if version != STATE_VERSION {
            return Err(bad(&format!(
                "format version {version}, this FMU reads version {STATE_VERSION}"
            )));
        }
        let guid = r.str().map_err(|e| bad(&e))?;
        if guid != self.guid {
            return Err(bad(&format!(
                "it belongs to GUID {guid}, this instance is {}",
                self.guid
            )));
        }
        let mut inner = || -> Result<Dynamic, String> {
            let state = State::from_code(r.u32()?).ok_or("bad state code")?;
            let rtol_set_by_master = r.u8()? != 0;
            let start_time = r.f64()?;
            let has_stop = r.u8()? != 0;
            let stop = r.f64()?;
            let spec: ModelFile =
                serde_json::from_str(&r.str()?).map_err(|e| format!("model: {e}"))?;
            if spec.name != self.base.spec().name {
                return Err("the state belongs to another model".into());
            }
            let inputs = r.f64s()?;
            let dv = r.f64s()?;
            if inputs.len() != self.table.n_inputs || dv.len() != 2 * inputs.len() {
                return Err("input count differs".into());
            }
            let input_derivatives = dv.chunks(2).map(|c| [c[0], c[1]]).collect();
            let dirty = r.u8()? != 0;
            let last_successful_time = r.f64()?;
            let last_step_status = Status::from_code(r.i32()?);
            let terminated = r.u8()? != 0;
            let prev_outputs = r.f64s()?;
            if prev_outputs.len() != self.table.n_outputs {
                return Err("output count differs".into());
            }
            let last_h = r.f64()?;
            let n_mesh = r.u64()? as usize;
            if n_mesh != self.base.spec().meshes.len() {
                return Err("mesh count differs".into());
            }
            let mut exc_source = Vec::with_capacity(n_mesh);
            let mut exc_file = Vec::with_capacity(n_mesh);
            for _ in 0..n_mesh {
                exc_source.push(r.i32()?);
                exc_file.push(r.str()?);
            }
            let sim = if r.u8()? != 0 {
                let n = r.u64()? as usize;
                let b = r.take(n)?;
                let mut sim = self
                    .build_sim(&spec, start_time, &exc_source, &exc_file)
                    .map_err(|e| e.message)?;
                sim.restore_bytes(b).map_err(|e| e.to_string())?;
                Some(sim)
            } else {
                None
            };
            if r.pos != r.b.len() {
                return Err("trailing bytes".into());
            }
            Ok(Dynamic {
                state,
                spec,
                rtol_set_by_master,
                start_time,
                stop_time: has_stop.then_some(stop),
                inputs,
                input_derivatives,
                sim,
                dirty,
                last_successful_time,
                last_step_status,
                terminated,
                prev_outputs,
                last_h,
                exc_source,
                exc_file,
            })
        };
        inner().map_err(|e| bad(&e))
    }
}

const STATE_MAGIC: &[u8] = b"GNVH-FMUSTATE\0";
const STATE_VERSION: u32 = 3;

struct Bytes(Vec<u8>);

impl Bytes {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for x in v {
            self.f64(*x);
        }
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
}

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.b.len())
            .ok_or("truncated")?;
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn arr<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let s = self.take(N)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.arr::<1>()?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.arr()?))
    }
    fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.arr()?))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.arr()?))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.arr()?))
    }
    fn f64s(&mut self) -> Result<Vec<f64>, String> {
        let n = self.u64()? as usize;
        if n > self.b.len() / 8 {
            return Err("truncated".into());
        }
        (0..n).map(|_| self.f64()).collect()
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.u64()? as usize;
        let s = self.take(n)?;
        String::from_utf8(s.to_vec()).map_err(|_| "bad string".into())
    }
}
