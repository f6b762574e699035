//! The safe FMU instance, the gearbox [`Slave`]: variable values, the state, logging and the
//! transient simulator. No `unsafe` here; the generic shims of `fmi2-cs` convert pointers,
//! check the state machine and call one method.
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
//! - The simulator is the only owner of the input values (from instantiation on; before the
//!   real one is built a simulator of the model file holds them).
//! - An FMU state is self-contained: it carries the model file with its values and the
//!   descriptors the simulator runs with, so restoring one never reads a file.

use crate::description::{self, MAX_OUTPUT_DERIVATIVE_ORDER};
use crate::state::{Call, State};
use crate::uri;
use crate::variables::{
    Binding, Causality, DerivativeSource, ExcitationSource, VarType, VariableTable,
};
use gearbox_nvh::codec::{self, Codec, Part, Reader, Visitor, Writer};
use gearbox_nvh::excitation::descriptor::Level;
use gearbox_nvh::excitation::{Descriptor, Excitation, MeshExcitation};
use gearbox_nvh::model::params::{self, Target};
use gearbox_nvh::model::{Model, ModelFile};
use gearbox_nvh::signal::Signal;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use std::ffi::{c_char, CString};
use std::path::{Path, PathBuf};

use fmi2_cs::slave::{kind_not_provided, status_query};
use fmi2_cs::{discard, LogCategory, Logger, Slave, StateRegistry};
pub use fmi2_cs::{error, FmiError, FmiResult, LogSink, Status};

/// fmi2StatusKind.
pub use fmi2_cs::slave::{DO_STEP_STATUS, LAST_SUCCESSFUL_TIME, PENDING_STATUS, TERMINATED};

/// Everything an FMU state captures: the mutable part of an instance.
#[derive(Debug, Clone)]
pub struct Dynamic {
    state: State,
    spec: ModelFile,
    rtol_set_by_master: bool,
    start_time: f64,
    stop_time: Option<f64>,
    /// The transient simulator, the only owner of the input values. While `dirty` it only
    /// holds the inputs: it is rebuilt (inputs carried over) before it is used.
    sim: Simulator,
    /// Parameters changed since `sim` was built.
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
    /// Per mesh: the descriptor `sim` was built with (what it was read from, the table), so
    /// restoring an FMU state never reads a file.
    descriptors: Vec<StoredDescriptor>,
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
    /// Per variable (index = value reference - 1): its type and binding, packed, so that
    /// reading thousands of outputs per step walks 16 bytes per value instead of the table's
    /// full entries.
    dispatch: Vec<(VarType, Binding)>,
    exc: ExcitationContext,
    /// Strings handed out by the last fmi2GetString (valid until the next call).
    strings: Vec<CString>,
    logger: Logger,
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
    /// The state after instantiation; its simulator holds the inputs' start values.
    fn initial(base: &Model, table: &VariableTable) -> FmiResult<Dynamic> {
        let n_mesh = base.spec().meshes.len();
        Ok(Dynamic {
            state: State::Instantiated,
            spec: base.spec().clone(),
            rtol_set_by_master: false,
            start_time: 0.0,
            stop_time: None,
            sim: Self::input_holder(base)?,
            dirty: true,
            last_successful_time: 0.0,
            last_step_status: Status::Ok,
            terminated: false,
            prev_outputs: vec![0.0; table.n_outputs],
            last_h: 0.0,
            exc_source: vec![ExcitationSource::Automatic as i32; n_mesh],
            exc_file: vec![String::new(); n_mesh],
            descriptors: vec![StoredDescriptor::default(); n_mesh],
        })
    }

    /// A simulator of the model file that holds the inputs until the real one is built (the
    /// explicit method when the model's own cannot start; errors are reported when the real
    /// one is built).
    fn input_holder(base: &Model) -> FmiResult<Simulator> {
        Simulator::new(base, &solver_options(base))
            .or_else(|_| Simulator::new(base, &SolverOptions::default()))
            .map_err(|e| error(format!("cannot start the transient solver: {e}")))
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn guid(&self) -> &str {
        &self.guid
    }

    pub fn table(&self) -> &VariableTable {
        &self.table
    }

    /// The descriptor of each mesh from the source and file parameters: the named file (read
    /// now), else the packaged one (first mesh); `None` where the source needs none or there is
    /// none. Each comes with what it was read from, for messages.
    fn read_descriptors(
        &self,
        exc_source: &[i32],
        exc_file: &[String],
    ) -> FmiResult<Vec<StoredDescriptor>> {
        let mut out = Vec::with_capacity(exc_source.len());
        for (mesh, m) in self.base.spec().meshes.iter().enumerate() {
            let param = |s: &str| format!("{}_excitation_{s}", m.name);
            let source = ExcitationSource::from_code(exc_source[mesh]).ok_or_else(|| {
                error(format!(
                    "{} = {} is not -1, 0, 1 or 2",
                    param("source"),
                    exc_source[mesh]
                ))
            })?;
            let file = &exc_file[mesh];
            out.push(StoredDescriptor(match source {
                ExcitationSource::Fourier | ExcitationSource::Streamed => None,
                _ if !file.is_empty() => {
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
                    Some((format!("{} = {file:?}", param("file")), d))
                }
                _ => match (&self.exc.packaged, mesh) {
                    (Some((f, d)), 0) => {
                        Some((format!("the packaged descriptor resources/{f}"), d.clone()))
                    }
                    _ => None,
                },
            }));
        }
        Ok(out)
    }

    /// The excitation mesh `mesh` of `model` runs with: `None` keeps the model file's Fourier
    /// series. Reads no file (the descriptor was read before).
    fn mesh_excitation(
        model: &Model,
        mesh: usize,
        source: i32,
        descriptor: Option<&(String, Descriptor)>,
    ) -> FmiResult<Option<Excitation>> {
        let m = &model.spec().meshes[mesh];
        let param = |s: &str| format!("{}_excitation_{s}", m.name);
        let source = ExcitationSource::from_code(source).ok_or_else(|| {
            error(format!(
                "{} = {source} is not -1, 0, 1 or 2",
                param("source")
            ))
        })?;
        match (source, descriptor) {
            (ExcitationSource::Fourier, _) => Ok(None),
            (ExcitationSource::Streamed, _) => {
                let mut e = Excitation::from_mesh(m);
                e.source = MeshExcitation::Streamed;
                Ok(Some(e))
            }
            (_, Some((what, d))) => Excitation::from_descriptor(m, d)
                .map(Some)
                .map_err(|e| error(format!("{what}: {e}"))),
            (ExcitationSource::Table, None) => Err(error(format!(
                "{} = 1 (descriptor table) but there is no descriptor: {} is empty and the FMU has no packaged descriptor{}",
                param("source"),
                param("file"),
                if mesh == 0 { "" } else { " for this mesh" }
            ))),
            (_, None) => Ok(None),
        }
    }

    /// A simulator for `spec` with the given excitation settings, at the start time.
    fn build_sim(
        spec: &ModelFile,
        start_time: f64,
        exc_source: &[i32],
        descriptors: &[StoredDescriptor],
    ) -> FmiResult<Simulator> {
        let model = Model::new(spec.clone(), &spec.name)
            .map_err(|e| error(format!("the parameters do not form a valid model: {e}")))?;
        let options = solver_options(&model);
        let mut sim = Simulator::new(&model, &options)
            .map_err(|e| error(format!("cannot start the transient solver: {e}")))?;
        sim.set_time(start_time);
        for k in 0..spec.meshes.len() {
            if let Some(e) =
                Self::mesh_excitation(&model, k, exc_source[k], descriptors[k].0.as_ref())?
            {
                sim.set_mesh_excitation(k, &e)
                    .map_err(|e| error(format!("cannot use the excitation: {e}")))?;
            }
        }
        Ok(sim)
    }

    /// Set the inputs of `to` to `sigs` (values and derivatives as last set, in the order of
    /// the inputs).
    fn apply_signals(&self, to: &mut Simulator, sigs: &[Signal]) {
        for (s, sig) in Simulator::input_specs(&self.base).iter().zip(sigs) {
            to.set_input(s.input, sig.v);
            for (order, dv) in [(1, sig.d1), (2, sig.d2)] {
                if dv != 0.0 {
                    to.set_input_derivative(s.input, order, dv);
                }
            }
        }
    }

    /// Build the simulator from the current parameters if they changed (reads the descriptor
    /// files); the inputs move over from the previous one.
    fn ensure_sim(&mut self) -> FmiResult<()> {
        if !self.d.dirty {
            return Ok(());
        }
        let descriptors = self.read_descriptors(&self.d.exc_source, &self.d.exc_file)?;
        let mut sim = Self::build_sim(
            &self.d.spec,
            self.d.start_time,
            &self.d.exc_source,
            &descriptors,
        )?;
        self.apply_signals(&mut sim, &self.input_signals(&self.d.sim));
        self.d.prev_outputs.copy_from_slice(sim.outputs());
        self.d.sim = sim;
        self.d.descriptors = descriptors;
        self.d.dirty = false;
        Ok(())
    }

    // ----- get and set ----------------------------------------------------------------------

    fn var(&self, vr: u32, ty: VarType) -> FmiResult<usize> {
        let i = (vr as usize).wrapping_sub(1);
        match self.dispatch.get(i) {
            Some(&(t, _)) if t == ty => Ok(i),
            // The error message names the variable.
            _ => fmi2_cs::resolve(&self.table.vars, vr, ty),
        }
    }

    fn value(&mut self, i: usize) -> FmiResult<f64> {
        let binding = self.dispatch[i].1;
        Ok(match binding {
            Binding::Param(t) => params::get(&self.d.spec, t),
            Binding::Input(_, input) => self.d.sim.input_signal(input).map_or(f64::NAN, |s| s.v),
            Binding::ExcitationSource(m) => f64::from(self.d.exc_source[m]),
            Binding::ExcitationFile(_) => return Err(error("a String variable has no number")),
            Binding::Output(k) => {
                if self.d.state == State::InitializationMode {
                    self.ensure_sim()?;
                }
                if self.d.dirty {
                    return Err(error("outputs are not available before initialization"));
                }
                self.d.sim.outputs()[k]
            }
        })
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

    /// The error of a set of another type than a switch's (fmi2SetReal of `gr_km_source`): it
    /// names the value and the allowed set, so a Real master sees what to send instead.
    fn wrong_type_for_switch(&self, vr: u32, ty: VarType, v: f64) -> Option<FmiError> {
        let var = self.table.get(vr)?;
        let t = var.declared_type.filter(|_| var.ty != ty)?;
        Some(error(format!(
            "{} (value reference {vr}) is an {} switch, not {}: value {v} refused; allowed values: {} (set with fmi2Set{})",
            var.name,
            var.ty.as_str(),
            ty.as_str(),
            allowed_set(t),
            var.ty.as_str()
        )))
    }

    /// A fixed parameter (variable `i`) can only be written before initialization ends.
    fn check_fixed_writable(&self, i: usize) -> FmiResult<()> {
        if matches!(
            self.d.state,
            State::Instantiated | State::InitializationMode
        ) {
            return Ok(());
        }
        let var = &self.table.vars[i];
        Err(error(format!(
            "{} (value reference {}) is a fixed parameter and cannot be changed after initialization (state {})",
            var.name,
            var.vr,
            self.d.state.name()
        )))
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
            Causality::Output => fmi2_cs::refuse_output(var),
            Causality::Input => Ok(()),
            Causality::Parameter => {
                self.check_fixed_writable(i)?;
                let below = var.min.is_some_and(|m| v < m);
                let above = var.max.is_some_and(|m| v > m);
                let fractional = var.ty == VarType::Integer && v.fract() != 0.0;
                if let (true, Some(t)) = (below || above || fractional, var.declared_type) {
                    return Err(error(format!(
                        "{} (value reference {}): value {v} is not allowed; allowed values: {}",
                        var.name,
                        var.vr,
                        allowed_set(t)
                    )));
                }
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
            // A new input value starts a new interpolation segment: its derivatives are
            // cleared until the master sets them again (fmi2SetRealInputDerivatives).
            Binding::Input(_, input) => self.d.sim.set_input(input, v),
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
            let i = self
                .var(r, ty)
                .map_err(|e| self.wrong_type_for_switch(r, ty, value(k)).unwrap_or(e))?;
            self.check_write(i, value(k))?;
        }
        for (k, &r) in vr.iter().enumerate() {
            self.write(r as usize - 1, value(k));
        }
        Ok(Status::Ok)
    }

    // ----- derivatives ---------------------------------------------------------------------

    /// Check one input-derivative entry; returns the input.
    fn input_derivative_target(
        &self,
        vr: u32,
        order: i32,
        value: f64,
    ) -> FmiResult<gearbox_nvh::transient::Input> {
        let i = self.var(vr, VarType::Real)?;
        let var = &self.table.vars[i];
        let Binding::Input(_, input) = var.binding else {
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
        Ok(input)
    }

    // ----- stepping -------------------------------------------------------------------------

    /// Simulation time of the instance.
    pub fn time(&self) -> f64 {
        if self.d.dirty {
            self.d.start_time
        } else {
            self.d.sim.time()
        }
    }

    fn log_events(&self, t0: f64, t1: f64) {
        let y = self.d.sim.outputs();
        for &k in &self.table.event_counters {
            let n = y[k] - self.d.prev_outputs[k];
            if n > 0.0 {
                let name = &Simulator::output_specs(&self.base)[k].name;
                let msg = format!(
                    "{n} contact change(s) in [{t0}, {t1}] s ({name} = {})",
                    y[k]
                );
                self.logger.log(Status::Ok, LogCategory::Events, &msg);
            }
        }
    }

    // ----- FMU state --------------------------------------------------------------------------

    /// The versioned byte form of a snapshot (never raw memory): [`Instance::visit_dynamic`],
    /// followed by a CRC-32 of everything before it (header included).
    fn serialize(&self, s: &Dynamic) -> Vec<u8> {
        let mut w = Writer::default();
        // Writing into a Vec cannot fail; the field list needs `&mut`, so it visits a copy.
        let _ = self.visit_dynamic(&mut s.clone(), &mut w);
        codec::seal(w.buf)
    }

    fn deserialize(&self, bytes: &[u8]) -> FmiResult<Dynamic> {
        let bad = |why: String| error(format!("serialized FMU state rejected: {why}"));
        let payload = check_envelope(bytes).map_err(bad)?;
        let mut d = Self::initial(&self.base, &self.table)?;
        let mut r = Reader::new(payload);
        self.visit_dynamic(&mut d, &mut r).map_err(bad)?;
        if !r.finished() {
            return Err(bad("trailing bytes".into()));
        }
        Ok(d)
    }

    /// The field list of an FMU state, for writing and reading. Self-contained: the model file
    /// with its values and the descriptors the simulator runs with are in it, so reading builds
    /// the simulator without touching a file.
    fn visit_dynamic<V: Visitor>(&self, d: &mut Dynamic, v: &mut V) -> Result<(), String> {
        codec::tag(v, STATE_MAGIC, "a GearboxNVH FMU state")?;
        let mut version = STATE_VERSION;
        version.visit(v)?;
        if version != STATE_VERSION {
            return Err(format!(
                "format version {version}, this FMU reads version {STATE_VERSION}"
            ));
        }
        let mut guid = self.guid.clone();
        guid.visit(v)?;
        if guid != self.guid {
            return Err(format!(
                "it belongs to GUID {guid}, this instance is {}",
                self.guid
            ));
        }
        let mut state = d.state as u32;
        state.visit(v)?;
        d.state = State::from_code(state).ok_or("bad state code")?;
        d.rtol_set_by_master.visit(v)?;
        d.start_time.visit(v)?;
        d.stop_time.visit(v)?;
        // The complete model file (exact: serde_json writes shortest round-trip floats).
        let mut spec = serde_json::to_string(&d.spec).unwrap_or_default();
        spec.visit(v)?;
        d.spec = serde_json::from_str(&spec).map_err(|e| format!("model: {e}"))?;
        if d.spec.name != self.base.spec().name {
            return Err("the state belongs to another model".into());
        }
        d.dirty.visit(v)?;
        d.last_successful_time.visit(v)?;
        let mut status = d.last_step_status as i32;
        status.visit(v)?;
        d.last_step_status = Status::from_code(status);
        d.terminated.visit(v)?;
        codec::fixed(v, &mut d.prev_outputs, "outputs")?;
        d.last_h.visit(v)?;
        codec::fixed(v, &mut d.exc_source, "meshes")?;
        codec::fixed(v, &mut d.exc_file, "meshes")?;
        codec::fixed(v, &mut d.descriptors, "meshes")?;
        // The simulator: its own state when built, else only the inputs it holds.
        v.part(&mut |p| match p {
            Part::Write(w) if d.dirty => {
                let mut sigs = self.input_signals(&d.sim);
                codec::fixed(w, &mut sigs, "inputs")
            }
            Part::Write(w) => d.sim.to_bytes().visit(w),
            Part::Read(r) if d.dirty => {
                let mut sigs = self.input_signals(&d.sim);
                codec::fixed(r, &mut sigs, "inputs")?;
                self.apply_signals(&mut d.sim, &sigs);
                Ok(())
            }
            Part::Read(r) => {
                let mut bytes = Vec::new();
                bytes.visit(r)?;
                let mut sim = Self::build_sim(&d.spec, d.start_time, &d.exc_source, &d.descriptors)
                    .map_err(|e| e.message)?;
                sim.restore_bytes(&bytes).map_err(|e| e.to_string())?;
                d.sim = sim;
                Ok(())
            }
        })
    }

    /// The input signals a simulator holds, in the order of the inputs.
    fn input_signals(&self, sim: &Simulator) -> Vec<Signal> {
        Simulator::input_specs(&self.base)
            .iter()
            .map(|s| {
                sim.input_signal(s.input)
                    .unwrap_or(Signal::constant(0.0, 0.0))
            })
            .collect()
    }
}

impl Slave for Instance {
    /// fmi2Instantiate (Co-Simulation): load the model, check the GUID.
    fn instantiate(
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
        let d = match Self::initial(&base, &table) {
            Ok(d) => d,
            Err(e) => return Err((sink, e.message)),
        };
        Ok(Instance {
            name: name.to_string(),
            guid: own,
            base,
            dispatch: table.vars.iter().map(|v| (v.ty, v.binding)).collect(),
            table,
            exc: ExcitationContext {
                resources,
                packaged,
            },
            strings: Vec::new(),
            logger: Logger::new(logging_on, sink),
            d,
            fmu_states: StateRegistry::default(),
        })
    }

    fn logger(&self) -> &Logger {
        &self.logger
    }

    fn logger_mut(&mut self) -> &mut Logger {
        &mut self.logger
    }

    fn state(&self) -> State {
        self.d.state
    }

    /// Mark the instance unusable after a panic.
    fn set_fatal(&mut self) {
        self.d.state = State::Fatal;
    }

    fn setup_experiment(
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

    fn enter_initialization_mode(&mut self) -> FmiResult {
        self.d.state = State::InitializationMode;
        Ok(Status::Ok)
    }

    fn exit_initialization_mode(&mut self) -> FmiResult {
        self.ensure_sim()?;
        // Inputs set before now (a mesh load, a streamed TE) define the static start state.
        self.d.sim.start_from_static_state();
        self.d.prev_outputs.copy_from_slice(self.d.sim.outputs());
        self.d.state = State::StepComplete;
        self.d.last_successful_time = self.d.start_time;
        Ok(Status::Ok)
    }

    fn terminate(&mut self) -> FmiResult {
        self.d.state = State::Terminated;
        Ok(Status::Ok)
    }

    fn reset(&mut self) -> FmiResult {
        self.d = Self::initial(&self.base, &self.table)?;
        Ok(Status::Ok)
    }

    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> FmiResult {
        // The common case, outputs of a running simulation: straight from its output vector
        // (a master reading thousands of outputs after every step spends its time here).
        let running = !self.d.dirty;
        for (k, &r) in vr.iter().enumerate() {
            let i = (r as usize).wrapping_sub(1);
            if let (true, Some(&(VarType::Real, Binding::Output(j)))) =
                (running, self.dispatch.get(i))
            {
                out[k] = self.d.sim.outputs()[j];
                continue;
            }
            let i = self.var(r, VarType::Real)?;
            out[k] = self.value(i)?;
        }
        Ok(Status::Ok)
    }

    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> FmiResult {
        for (k, &r) in vr.iter().enumerate() {
            let i = self.var(r, VarType::Integer)?;
            out[k] = self.value(i)?.round() as i32;
        }
        Ok(Status::Ok)
    }

    fn get_boolean(&mut self, vr: &[u32], _: &mut [i32]) -> FmiResult {
        match vr.first() {
            None => Ok(Status::Ok),
            Some(r) => Err(self.no_such_type(*r, "Boolean")),
        }
    }

    /// The string values; the pointers stay valid until the next fmi2GetString (FMI 2.0
    /// section 2.1.7).
    fn get_string(&mut self, vr: &[u32], out: &mut [*const c_char]) -> FmiResult {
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

    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> FmiResult {
        self.set_values(vr, VarType::Real, |k| values[k])
    }

    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> FmiResult {
        self.set_values(vr, VarType::Integer, |k| f64::from(values[k]))
    }

    fn set_boolean(&mut self, vr: &[u32], _: &[i32]) -> FmiResult {
        match vr.first() {
            None => Ok(Status::Ok),
            Some(r) => Err(self.no_such_type(*r, "Boolean")),
        }
    }

    /// Set String parameters (`None`: the master passed a null or non-UTF-8 string). All are
    /// checked first, then all are written. The file is read when the simulator is built
    /// (fmi2ExitInitializationMode), not here.
    fn set_string(&mut self, vr: &[u32], values: &[Option<&str>]) -> FmiResult {
        for (k, &r) in vr.iter().enumerate() {
            let i = self.var(r, VarType::String)?;
            let var = &self.table.vars[i];
            if values[k].is_none() {
                return Err(error(format!(
                    "{} (value reference {r}): the value is a null pointer or not UTF-8",
                    var.name
                )));
            }
            self.check_fixed_writable(i)?;
        }
        for (k, &r) in vr.iter().enumerate() {
            if let Binding::ExcitationFile(m) = self.table.vars[r as usize - 1].binding {
                self.d.exc_file[m] = values[k].unwrap_or_default().to_string();
                self.d.dirty = true;
            }
        }
        Ok(Status::Ok)
    }

    /// All entries are checked first, then all are applied (no partial effect, no allocation).
    fn set_real_input_derivatives(
        &mut self,
        vr: &[u32],
        order: &[i32],
        values: &[f64],
    ) -> FmiResult {
        for k in 0..vr.len() {
            self.input_derivative_target(vr[k], order[k], values[k])?;
        }
        for k in 0..vr.len() {
            let input = self.input_derivative_target(vr[k], order[k], values[k])?;
            self.d
                .sim
                .set_input_derivative(input, order[k] as u32, values[k]);
        }
        Ok(Status::Ok)
    }

    fn get_real_output_derivatives(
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
            if self.d.dirty {
                return Err(error("no simulation yet"));
            }
            let sim = &self.d.sim;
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

    fn do_step(&mut self, tc: f64, h: f64) -> FmiResult {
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
        let sim = &mut self.d.sim;
        self.d.prev_outputs.copy_from_slice(sim.outputs());
        let result = sim.advance_to(t_end);
        self.d.last_h = h;
        match result {
            Ok(()) => {
                self.d.last_successful_time = sim.time();
                self.d.last_step_status = Status::Ok;
                if self.logger.enabled(LogCategory::Events) {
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

    fn get_status(&self, kind: i32) -> FmiResult<Status> {
        let s = self.d.last_step_status;
        status_query(Call::GetStatus, kind, DO_STEP_STATUS, s)
    }

    fn get_real_status(&self, kind: i32) -> FmiResult<f64> {
        let t = self.d.last_successful_time;
        status_query(Call::GetRealStatus, kind, LAST_SUCCESSFUL_TIME, t)
    }

    fn get_integer_status(&self, kind: i32) -> FmiResult<i32> {
        Err(kind_not_provided(Call::GetIntegerStatus, kind))
    }

    fn get_boolean_status(&self, kind: i32) -> FmiResult<bool> {
        status_query(Call::GetBooleanStatus, kind, TERMINATED, self.d.terminated)
    }

    fn get_string_status(&self, kind: i32) -> FmiResult<*const c_char> {
        Err(discard(format!(
            "fmi2GetStringStatus: status kind {kind} is not provided (no asynchronous steps)"
        )))
    }

    /// fmi2GetFMUstate: a new state (`None`), or overwrite the registered state `handle` in
    /// place. Returns the handle.
    fn get_fmu_state(&mut self, handle: Option<usize>) -> FmiResult<usize> {
        match handle {
            None => Ok(self.fmu_states.insert(self.d.clone())),
            Some(h) => {
                self.fmu_states.get_mut(h)?.clone_from(&self.d);
                Ok(h)
            }
        }
    }

    /// fmi2SetFMUstate.
    fn set_fmu_state(&mut self, handle: usize) -> FmiResult {
        self.d.clone_from(self.fmu_states.get(handle)?);
        Ok(Status::Ok)
    }

    /// fmi2FreeFMUstate.
    fn free_fmu_state(&mut self, handle: usize) -> FmiResult {
        self.fmu_states.remove(handle)?;
        Ok(Status::Ok)
    }

    /// fmi2SerializeFMUstate (and its size).
    fn serialize_fmu_state(&self, handle: usize) -> FmiResult<Vec<u8>> {
        Ok(self.serialize(self.fmu_states.get(handle)?))
    }

    /// fmi2DeSerializeFMUstate: into a new state (`None`) or the registered state `handle`.
    fn deserialize_fmu_state(&mut self, bytes: &[u8], handle: Option<usize>) -> FmiResult<usize> {
        let d = self.deserialize(bytes)?;
        match handle {
            None => Ok(self.fmu_states.insert(d)),
            Some(h) => {
                *self.fmu_states.get_mut(h)? = d;
                Ok(h)
            }
        }
    }
}

/// `0, 1 (0 internal mesh stiffness, 1 the streamed input km_ext)`: the codes of a switch and
/// what they mean.
fn allowed_set(t: &fmi2_cs::IntegerType) -> String {
    let hi = t.max.unwrap_or(t.min);
    format!(
        "{} ({})",
        params::allowed_codes(f64::from(t.min), f64::from(hi)),
        t.description
    )
}

/// A descriptor as an FMU state stores it: what it was read from, and the table.
#[derive(Debug, Clone, Default)]
pub struct StoredDescriptor(Option<(String, Descriptor)>);

impl Codec for StoredDescriptor {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        let mut some = self.0.is_some();
        some.visit(v)?;
        if !some {
            self.0 = None;
            return Ok(());
        }
        let (what, d) = self
            .0
            .get_or_insert_with(|| (String::new(), empty_descriptor()));
        what.visit(v)?;
        d.label.visit(v)?;
        d.synthetic.visit(v)?;
        d.source.visit(v)?;
        d.pinion_teeth.visit(v)?;
        d.gear_teeth.visit(v)?;
        d.phase_reference.visit(v)?;
        let n = v.len(d.levels.len())?;
        d.levels.resize_with(n, || Level {
            load: 0.0,
            phi: Vec::new(),
            te: Vec::new(),
            stiffness: Vec::new(),
        });
        for l in &mut d.levels {
            l.load.visit(v)?;
            l.phi.visit(v)?;
            l.te.visit(v)?;
            l.stiffness.visit(v)?;
        }
        d.mesh_damping.visit(v)?;
        d.contact_ratio.visit(v)?;
        d.pinion_errors.visit(v)?;
        d.gear_errors.visit(v)?;
        d.pinion_runout.visit(v)?;
        d.gear_runout.visit(v)?;
        d.warnings.visit(v)
    }
}

fn empty_descriptor() -> Descriptor {
    Descriptor {
        label: String::new(),
        synthetic: false,
        source: String::new(),
        pinion_teeth: 0,
        gear_teeth: 0,
        phase_reference: String::new(),
        levels: Vec::new(),
        mesh_damping: None,
        contact_ratio: None,
        pinion_errors: Vec::new(),
        gear_errors: Vec::new(),
        pinion_runout: (0.0, 0.0),
        gear_runout: (0.0, 0.0),
        warnings: Vec::new(),
    }
}

const STATE_MAGIC: &[u8] = b"GNVH-FMUSTATE\0";
/// 5: the state ends with a CRC-32 of the bytes before it.
const STATE_VERSION: u32 = 5;

/// The payload of a serialized FMU state, checked before any field is read: the tag and the
/// format version first (so a foreign or older state is named as such), then the checksum, so
/// a corrupted state is refused as corrupted rather than by whatever field it happens to break.
fn check_envelope(bytes: &[u8]) -> Result<&[u8], String> {
    let mut r = Reader::new(bytes);
    codec::tag(&mut r, STATE_MAGIC, "a GearboxNVH FMU state")?;
    let mut version = 0u32;
    version.visit(&mut r)?;
    if version != STATE_VERSION {
        return Err(format!(
            "format version {version}, this FMU reads version {STATE_VERSION}"
        ));
    }
    codec::unseal(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Quiet;
    impl LogSink for Quiet {
        fn log(&self, _: Status, _: &str, _: &str) {}
    }

    fn instance() -> Instance {
        let m = Model::benchmark();
        let guid = description::guid(&m, &VariableTable::new(&m));
        Instance::instantiate("t", &guid, None, false, Box::new(Quiet))
            .map_err(|e| e.1)
            .unwrap()
    }

    fn vr(i: &Instance, name: &str) -> u32 {
        i.table().by_name(name).unwrap().vr
    }

    fn outputs(i: &mut Instance) -> Vec<u64> {
        let vrs: Vec<u32> = i
            .table()
            .vars
            .iter()
            .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
            .map(|v| v.vr)
            .collect();
        let mut out = vec![0.0; vrs.len()];
        i.get_real(&vrs, &mut out).unwrap();
        out.iter().map(|x| x.to_bits()).collect()
    }

    /// An FMU state of an instance running a descriptor file restores without the file and
    /// continues bit-identically; the inputs held by the simulator travel with it.
    #[test]
    fn serialized_state_is_self_contained() {
        let sample = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/data/spur_23x67_synthetic.json");
        let dir = std::env::temp_dir().join(format!("gnvh-state-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("descriptor.json");
        std::fs::copy(&sample, &file).unwrap();
        let mut a = instance();
        let path = file.to_str().unwrap();
        a.set_string(&[vr(&a, "gr_excitation_file")], &[Some(path)])
            .unwrap();
        a.set_integer(&[vr(&a, "gr_excitation_source")], &[1])
            .unwrap();
        a.set_real(&[vr(&a, "op_speed")], &[2500.0]).unwrap();
        a.setup_experiment(None, 0.0, None).unwrap();
        a.enter_initialization_mode().unwrap();
        a.exit_initialization_mode().unwrap();
        let h = 1e-4;
        for n in 0..20 {
            a.do_step(n as f64 * h, h).unwrap();
        }
        let speed = vr(&a, "op_speed");
        a.set_real_input_derivatives(&[speed], &[1], &[100.0])
            .unwrap();
        let handle = a.get_fmu_state(None).unwrap();
        let bytes = a.serialize_fmu_state(handle).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();

        let mut b = instance();
        let hb = b.deserialize_fmu_state(&bytes, None).unwrap();
        b.set_fmu_state(hb).unwrap();
        let mut got = [0.0];
        b.get_real(&[speed], &mut got).unwrap();
        assert_eq!(got, [2500.0]);
        for n in 20..60 {
            a.do_step(n as f64 * h, h).unwrap();
            b.do_step(n as f64 * h, h).unwrap();
        }
        assert_eq!(outputs(&mut a), outputs(&mut b));
        // the serialized form of the restored state is the same bytes
        assert_eq!(b.serialize_fmu_state(hb).unwrap(), bytes);
    }

    /// Before initialization the simulator holds only the inputs; they survive an FMU state.
    #[test]
    fn inputs_set_before_initialization_travel_with_the_state() {
        let mut a = instance();
        let load = vr(&a, "op_mesh_load");
        a.set_real(&[load], &[1234.5]).unwrap();
        a.set_real(&[vr(&a, "gr_k_mean")], &[2.0e8]).unwrap();
        let bytes = {
            let h = a.get_fmu_state(None).unwrap();
            a.serialize_fmu_state(h).unwrap()
        };
        let mut b = instance();
        let h = b.deserialize_fmu_state(&bytes, None).unwrap();
        b.set_fmu_state(h).unwrap();
        b.enter_initialization_mode().unwrap();
        let mut got = [0.0];
        b.get_real(&[load], &mut got).unwrap();
        assert_eq!(got, [1234.5]);
        b.exit_initialization_mode().unwrap();
        a.enter_initialization_mode().unwrap();
        a.exit_initialization_mode().unwrap();
        a.do_step(0.0, 1e-4).unwrap();
        b.do_step(0.0, 1e-4).unwrap();
        assert_eq!(outputs(&mut a), outputs(&mut b));
    }
}
