//! The FMI 2.0 Co-Simulation operations as a safe trait ([`Slave`]), and the one generic place
//! where every call is checked against the state machine, guarded against panics and mapped to
//! the status it returns ([`run`]).

use crate::logging::{CallLog, Categories, LogCategory, LogSink};
use crate::state::{check, Call, State};
use crate::status::{discard, error, FmiError, FmiResult, Status};
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The switches of the log categories and the sink the messages go to.
pub struct Logger {
    categories: Categories,
    sink: Box<dyn LogSink>,
}

impl Logger {
    pub fn new(logging_on: bool, sink: Box<dyn LogSink>) -> Logger {
        Logger {
            categories: Categories::new(logging_on),
            sink,
        }
    }

    /// Whether messages of a category are passed on.
    pub fn enabled(&self, cat: LogCategory) -> bool {
        self.categories.enabled(cat)
    }

    /// Pass a message on, whatever the switches.
    pub fn log(&self, status: Status, cat: LogCategory, message: &str) {
        self.sink.log(status, cat.name(), message);
    }

    /// Log a message of a status. Errors and fatal errors are always reported; warnings and
    /// discards when their category (or logAll) is enabled.
    pub fn log_status(&self, status: Status, message: &str) {
        let (cat, always) = LogCategory::of_status(status);
        if always || self.enabled(cat) {
            self.log(status, cat, message);
        }
    }

    /// Log an API call with its arguments (category logCalls): `args` writes them and is only
    /// run when the category is on.
    pub fn log_call(&self, name: &str, status: Status, args: impl FnOnce(&mut CallLog)) {
        if self.enabled(LogCategory::Calls) {
            let mut l = CallLog::new(name, status <= Status::Warning);
            args(&mut l);
            self.log(Status::Ok, LogCategory::Calls, &l.finish(status));
        }
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> FmiResult {
        self.categories.set(on, categories)
    }

    /// The sink (to report a failed instantiation).
    pub fn into_sink(self) -> Box<dyn LogSink> {
        self.sink
    }
}

/// An FMU instance: the FMI 2.0 Co-Simulation functions as safe methods. The C boundary
/// converts the arguments and calls one method through [`run`], which has checked the state
/// machine before, so a method only checks its arguments. FMU states are addressed by the
/// handles of a [`crate::StateRegistry`] the slave keeps.
pub trait Slave: Sized {
    /// fmi2Instantiate (Co-Simulation). On failure the sink comes back with the reason.
    fn instantiate(
        name: &str,
        guid: &str,
        resource_location: Option<&str>,
        logging_on: bool,
        sink: Box<dyn LogSink>,
    ) -> Result<Self, (Box<dyn LogSink>, String)>;

    /// The state of the state machine.
    fn state(&self) -> State;
    /// Make the instance unusable after a panic (the Fatal state).
    fn set_fatal(&mut self);
    fn logger(&self) -> &Logger;
    fn logger_mut(&mut self) -> &mut Logger;

    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> FmiResult {
        self.logger_mut().set_debug_logging(on, categories)
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> FmiResult;
    fn enter_initialization_mode(&mut self) -> FmiResult;
    fn exit_initialization_mode(&mut self) -> FmiResult;
    fn terminate(&mut self) -> FmiResult;
    fn reset(&mut self) -> FmiResult;

    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> FmiResult;
    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> FmiResult;
    fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> FmiResult;
    /// The pointers stay valid until the next call of fmi2GetString (FMI 2.0 section 2.1.7).
    fn get_string(&mut self, vr: &[u32], out: &mut [*const c_char]) -> FmiResult;
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> FmiResult;
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> FmiResult;
    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> FmiResult;
    /// `None`: the master passed a null or non-UTF-8 string.
    fn set_string(&mut self, vr: &[u32], values: &[Option<&str>]) -> FmiResult;

    /// fmi2GetFMUstate: a new state (`None`) or overwrite the state `handle`; its handle.
    fn get_fmu_state(&mut self, handle: Option<usize>) -> FmiResult<usize>;
    fn set_fmu_state(&mut self, handle: usize) -> FmiResult;
    fn free_fmu_state(&mut self, handle: usize) -> FmiResult;
    fn serialize_fmu_state(&self, handle: usize) -> FmiResult<Vec<u8>>;
    /// Into a new state (`None`) or the state `handle`; its handle.
    fn deserialize_fmu_state(&mut self, bytes: &[u8], handle: Option<usize>) -> FmiResult<usize>;

    fn get_directional_derivative(&mut self) -> FmiResult {
        Err(error(
            "directional derivatives are not provided (providesDirectionalDerivative=\"false\")",
        ))
    }
    fn set_real_input_derivatives(
        &mut self,
        vr: &[u32],
        order: &[i32],
        values: &[f64],
    ) -> FmiResult;
    fn get_real_output_derivatives(
        &mut self,
        vr: &[u32],
        order: &[i32],
        out: &mut [f64],
    ) -> FmiResult;

    /// fmi2DoStep from `tc` over `h`.
    fn do_step(&mut self, tc: f64, h: f64) -> FmiResult;
    fn cancel_step(&mut self) -> FmiResult {
        Err(error("no asynchronous step to cancel"))
    }
    fn get_status(&self, kind: i32) -> FmiResult<Status>;
    fn get_real_status(&self, kind: i32) -> FmiResult<f64>;
    fn get_integer_status(&self, kind: i32) -> FmiResult<i32>;
    fn get_boolean_status(&self, kind: i32) -> FmiResult<bool>;
    fn get_string_status(&self, kind: i32) -> FmiResult<*const c_char>;
}

/// fmi2StatusKind.
pub const DO_STEP_STATUS: i32 = 0;
pub const PENDING_STATUS: i32 = 1;
pub const LAST_SUCCESSFUL_TIME: i32 = 2;
pub const TERMINATED: i32 = 3;

/// The `fmi2Discard` of a status query (`call`) for a kind the slave does not provide.
pub fn kind_not_provided(call: Call, kind: i32) -> FmiError {
    discard(format!(
        "{}: status kind {kind} is not provided",
        call.name()
    ))
}

/// A status query (`call`) of which the slave provides one kind: `value` for it, else
/// [`kind_not_provided`].
pub fn status_query<T>(call: Call, kind: i32, provided: i32, value: T) -> FmiResult<T> {
    if kind == provided {
        Ok(value)
    } else {
        Err(kind_not_provided(call, kind))
    }
}

/// The text of a panic payload.
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Run one call on a slave, in one place for every function: check it against the state
/// machine, run `f` behind a panic barrier, log the call with its arguments (`args`, category
/// logCalls), return its status; an error is logged with the function's name, a panic logs an
/// internal error, moves the slave to the Fatal state and returns `Fatal`.
pub fn run<S: Slave>(
    slave: &mut S,
    call: Call,
    args: impl FnOnce(&mut CallLog),
    f: impl FnOnce(&mut S) -> FmiResult,
) -> Status {
    let r = catch_unwind(AssertUnwindSafe(|| {
        check(slave.state(), call)?;
        f(slave)
    }));
    let status = match &r {
        Ok(Ok(s)) => *s,
        Ok(Err(e)) => e.status,
        Err(_) => Status::Fatal,
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        slave.logger().log_call(call.name(), status, args)
    }));
    match r {
        Ok(Ok(s)) => s,
        Ok(Err(FmiError { status, message })) => {
            let _ = catch_unwind(AssertUnwindSafe(|| {
                slave
                    .logger()
                    .log_status(status, &format!("{}: {message}", call.name()))
            }));
            status
        }
        Err(p) => {
            slave.set_fatal();
            let text = panic_text(p.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| {
                slave.logger().log_status(
                    Status::Fatal,
                    &format!("{}: internal error (panic): {text}", call.name()),
                )
            }));
            Status::Fatal
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registry::StateRegistry;
    use crate::variable::{refuse_output, resolve, Causality, ScalarVariable, VarType};
    use std::sync::{Arc, Mutex};

    type Log = Arc<Mutex<Vec<(Status, String, String)>>>;
    struct Sink(Log);
    impl LogSink for Sink {
        fn log(&self, status: Status, category: &str, message: &str) {
            let entry = (status, category.to_string(), message.to_string());
            self.0.lock().unwrap().push(entry);
        }
    }

    /// What an FMU state of the lag captures.
    #[derive(Clone)]
    struct LagState {
        state: State,
        u: f64,
        y: f64,
    }

    /// A first-order lag `T y' = u - y` (input u, output y), stepped exactly; `u = NaN` makes
    /// it panic (a stand-in for a bug).
    struct Lag {
        vars: Vec<ScalarVariable<()>>,
        s: LagState,
        logger: Logger,
        states: StateRegistry<LagState>,
    }

    const T: f64 = 0.5;

    fn variable(vr: u32, name: &str, causality: Causality) -> ScalarVariable<()> {
        ScalarVariable {
            unit: "1",
            start: (causality == Causality::Input).then_some(0.0),
            ..ScalarVariable::new(vr, name, VarType::Real, causality, ())
        }
    }

    fn no_such(vr: &[u32]) -> FmiResult {
        match vr.first() {
            None => Ok(Status::Ok),
            Some(r) => Err(error(format!("value reference {r} is not of this type"))),
        }
    }

    impl Slave for Lag {
        fn instantiate(
            _: &str,
            guid: &str,
            _: Option<&str>,
            logging_on: bool,
            sink: Box<dyn LogSink>,
        ) -> Result<Lag, (Box<dyn LogSink>, String)> {
            if guid != "lag" {
                return Err((sink, "GUID mismatch".into()));
            }
            let vars = vec![
                variable(1, "u", Causality::Input),
                variable(2, "y", Causality::Output),
            ];
            crate::variable::check_table(&vars).unwrap();
            Ok(Lag {
                vars,
                s: LagState {
                    state: State::Instantiated,
                    u: 0.0,
                    y: 0.0,
                },
                logger: Logger::new(logging_on, sink),
                states: StateRegistry::default(),
            })
        }
        fn state(&self) -> State {
            self.s.state
        }
        fn set_fatal(&mut self) {
            self.s.state = State::Fatal;
        }
        fn logger(&self) -> &Logger {
            &self.logger
        }
        fn logger_mut(&mut self) -> &mut Logger {
            &mut self.logger
        }
        fn setup_experiment(&mut self, _: Option<f64>, _: f64, _: Option<f64>) -> FmiResult {
            Ok(Status::Ok)
        }
        fn enter_initialization_mode(&mut self) -> FmiResult {
            self.s.state = State::InitializationMode;
            Ok(Status::Ok)
        }
        fn exit_initialization_mode(&mut self) -> FmiResult {
            self.s.state = State::StepComplete;
            Ok(Status::Ok)
        }
        fn terminate(&mut self) -> FmiResult {
            self.s.state = State::Terminated;
            Ok(Status::Ok)
        }
        fn reset(&mut self) -> FmiResult {
            self.s = LagState {
                state: State::Instantiated,
                u: 0.0,
                y: 0.0,
            };
            Ok(Status::Ok)
        }
        fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> FmiResult {
            for (o, &r) in out.iter_mut().zip(vr) {
                let i = resolve(&self.vars, r, VarType::Real)?;
                *o = [self.s.u, self.s.y][i];
            }
            Ok(Status::Ok)
        }
        fn get_integer(&mut self, vr: &[u32], _: &mut [i32]) -> FmiResult {
            no_such(vr)
        }
        fn get_boolean(&mut self, vr: &[u32], _: &mut [i32]) -> FmiResult {
            no_such(vr)
        }
        fn get_string(&mut self, vr: &[u32], _: &mut [*const c_char]) -> FmiResult {
            no_such(vr)
        }
        fn set_real(&mut self, vr: &[u32], values: &[f64]) -> FmiResult {
            for (&r, &v) in vr.iter().zip(values) {
                let i = resolve(&self.vars, r, VarType::Real)?;
                refuse_output(&self.vars[i])?;
                self.s.u = v;
            }
            Ok(Status::Ok)
        }
        fn set_integer(&mut self, vr: &[u32], _: &[i32]) -> FmiResult {
            no_such(vr)
        }
        fn set_boolean(&mut self, vr: &[u32], _: &[i32]) -> FmiResult {
            no_such(vr)
        }
        fn set_string(&mut self, vr: &[u32], _: &[Option<&str>]) -> FmiResult {
            no_such(vr)
        }
        fn get_fmu_state(&mut self, handle: Option<usize>) -> FmiResult<usize> {
            match handle {
                None => Ok(self.states.insert(self.s.clone())),
                Some(h) => {
                    *self.states.get_mut(h)? = self.s.clone();
                    Ok(h)
                }
            }
        }
        fn set_fmu_state(&mut self, handle: usize) -> FmiResult {
            self.s = self.states.get(handle)?.clone();
            Ok(Status::Ok)
        }
        fn free_fmu_state(&mut self, handle: usize) -> FmiResult {
            self.states.remove(handle)?;
            Ok(Status::Ok)
        }
        fn serialize_fmu_state(&self, _: usize) -> FmiResult<Vec<u8>> {
            Err(error("not serializable"))
        }
        fn deserialize_fmu_state(&mut self, _: &[u8], _: Option<usize>) -> FmiResult<usize> {
            Err(error("not serializable"))
        }
        fn set_real_input_derivatives(&mut self, vr: &[u32], _: &[i32], _: &[f64]) -> FmiResult {
            no_such(vr)
        }
        fn get_real_output_derivatives(
            &mut self,
            vr: &[u32],
            _: &[i32],
            _: &mut [f64],
        ) -> FmiResult {
            no_such(vr)
        }
        fn do_step(&mut self, _: f64, h: f64) -> FmiResult {
            assert!(!self.s.u.is_nan(), "the input is NaN");
            let a = (-h / T).exp();
            self.s.y = a * self.s.y + (1.0 - a) * self.s.u;
            Ok(Status::Ok)
        }
        fn get_status(&self, _: i32) -> FmiResult<Status> {
            Ok(Status::Ok)
        }
        fn get_real_status(&self, _: i32) -> FmiResult<f64> {
            Err(discard("no"))
        }
        fn get_integer_status(&self, _: i32) -> FmiResult<i32> {
            Err(discard("no"))
        }
        fn get_boolean_status(&self, _: i32) -> FmiResult<bool> {
            Err(discard("no"))
        }
        fn get_string_status(&self, _: i32) -> FmiResult<*const c_char> {
            Err(discard("no"))
        }
    }

    fn lag(logging_on: bool) -> (Lag, Log) {
        let log = Log::default();
        let lag = Lag::instantiate("lag", "lag", None, logging_on, Box::new(Sink(log.clone())))
            .map_err(|e| e.1)
            .unwrap();
        (lag, log)
    }

    fn initialized(logging_on: bool) -> (Lag, Log) {
        let (mut l, log) = lag(logging_on);
        assert_eq!(
            run(
                &mut l,
                Call::EnterInitializationMode,
                |_| {},
                |s| s.enter_initialization_mode()
            ),
            Status::Ok
        );
        assert_eq!(
            run(
                &mut l,
                Call::ExitInitializationMode,
                |_| {},
                |s| s.exit_initialization_mode()
            ),
            Status::Ok
        );
        (l, log)
    }

    #[test]
    fn steps_a_lag_through_the_generic_wrapper() {
        let (mut l, log) = initialized(true);
        assert_eq!(
            run(&mut l, Call::SetReal, |_| {}, |s| s.set_real(&[1], &[1.0])),
            Status::Ok
        );
        assert_eq!(
            run(&mut l, Call::DoStep, |_| {}, |s| s.do_step(0.0, T)),
            Status::Ok
        );
        let mut y = [0.0];
        assert_eq!(
            run(&mut l, Call::GetReal, |_| {}, |s| s.get_real(&[2], &mut y)),
            Status::Ok
        );
        assert!((y[0] - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
        // an FMU state restores the output
        let mut h = 0;
        run(
            &mut l,
            Call::GetFmuState,
            |_| {},
            |s| {
                h = s.get_fmu_state(None)?;
                Ok(Status::Ok)
            },
        );
        run(&mut l, Call::DoStep, |_| {}, |s| s.do_step(T, T));
        run(&mut l, Call::SetFmuState, |_| {}, |s| s.set_fmu_state(h));
        let mut y2 = [0.0];
        run(&mut l, Call::GetReal, |_| {}, |s| s.get_real(&[2], &mut y2));
        assert_eq!(y, y2);
        // logCalls is on: every call was logged by its C name and status
        assert!(log
            .lock()
            .unwrap()
            .iter()
            .any(|e| e.1 == "logCalls" && e.2 == "fmi2DoStep() -> fmi2OK"));
    }

    #[test]
    fn the_state_machine_refuses_an_illegal_sequence() {
        let (mut l, log) = lag(false);
        // fmi2DoStep before initialization: refused, logged, no effect
        assert_eq!(
            run(&mut l, Call::DoStep, |_| {}, |s| s.do_step(0.0, 0.1)),
            Status::Error
        );
        assert_eq!(l.state(), State::Instantiated);
        let log = log.lock().unwrap();
        let (status, cat, msg) = log.last().unwrap();
        assert_eq!((*status, cat.as_str()), (Status::Error, "logStatusError"));
        assert!(
            msg.starts_with("fmi2DoStep: not allowed in state Instantiated"),
            "{msg}"
        );
        drop(log);
        let (mut l, _) = initialized(false);
        assert_eq!(
            run(&mut l, Call::Terminate, |_| {}, |s| s.terminate()),
            Status::Ok
        );
        assert_eq!(
            run(&mut l, Call::SetReal, |_| {}, |s| s.set_real(&[1], &[1.0])),
            Status::Error
        );
    }

    #[test]
    fn a_set_on_an_output_is_refused() {
        let (mut l, log) = initialized(false);
        assert_eq!(
            run(&mut l, Call::SetReal, |_| {}, |s| s.set_real(&[2], &[1.0])),
            Status::Error
        );
        let log = log.lock().unwrap();
        assert!(log
            .last()
            .unwrap()
            .2
            .contains("y (value reference 2) is an output and cannot be set"));
    }

    #[test]
    fn a_panic_becomes_fatal_and_only_free_remains() {
        let (mut l, log) = initialized(false);
        run(
            &mut l,
            Call::SetReal,
            |_| {},
            |s| s.set_real(&[1], &[f64::NAN]),
        );
        assert_eq!(
            run(&mut l, Call::DoStep, |_| {}, |s| s.do_step(0.0, 0.1)),
            Status::Fatal
        );
        assert_eq!(l.state(), State::Fatal);
        assert!(log
            .lock()
            .unwrap()
            .iter()
            .any(|(s, cat, msg)| *s == Status::Fatal
                && cat == "logStatusFatal"
                && msg.contains("fmi2DoStep: internal error (panic): the input is NaN")));
        assert_eq!(
            run(&mut l, Call::Reset, |_| {}, |s| s.reset()),
            Status::Fatal
        );
        assert_eq!(
            run(&mut l, Call::FreeInstance, |_| {}, |_| Ok(Status::Ok)),
            Status::Ok
        );
    }
}
