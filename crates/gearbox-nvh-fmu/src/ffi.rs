//! The exported FMI 2.0 Co-Simulation C API: thin shims, and the only `unsafe` code of the crate.
//!
//! Every shim: null checks, `catch_unwind`, converts pointers to slices and `&CStr`, calls ONE
//! safe `Instance` method returning a `Result`, maps it to `fmi2Status` (a panic becomes
//! `fmi2Fatal` and moves the instance to the Fatal state). Soundness rests on the FMI contract
//! that the master passes pointers that are valid for the stated lengths and an `fmi2Component`
//! returned by `fmi2Instantiate` and not yet freed, and does not call one instance from two
//! threads at the same time.
//!
//! No globals, no `thread_local!`, no background threads: the library can be unloaded and
//! loaded again.
#![allow(unsafe_code)]

use crate::instance::{FmiError, FmiResult, Instance, LogSink, Status};
use crate::state::Call;
use fmi2_cs::Slave;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub type Fmi2Component = *mut c_void;
pub type Fmi2FmuState = *mut c_void;
pub type Fmi2Status = c_int;
pub type Fmi2Boolean = c_int;

/// `fmi2CallbackLogger`: variadic; we always pass `"%s"` and the message.
pub type Fmi2Logger = unsafe extern "C" fn(
    env: *mut c_void,
    instance_name: *const c_char,
    status: Fmi2Status,
    category: *const c_char,
    message: *const c_char,
    ...
);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    pub logger: Option<Fmi2Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Fmi2Status)>,
    pub component_environment: *mut c_void,
}

/// The master's logger with its `componentEnvironment` and our copy of `instanceName`.
struct MasterLogger {
    logger: Option<Fmi2Logger>,
    env: *mut c_void,
    name: CString,
}

fn c_string(s: &str) -> CString {
    // Interior NULs cannot be passed to C; they are replaced.
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl LogSink for MasterLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let cat = c_string(category);
        let msg = c_string(message);
        // SAFETY: the master guarantees that its logger stays callable with its
        // componentEnvironment for the instance's lifetime; all strings are NUL-terminated
        // and live across the call; the format "%s" consumes exactly the one string argument.
        unsafe {
            logger(
                self.env,
                self.name.as_ptr(),
                status as Fmi2Status,
                cat.as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            )
        }
    }
}

/// Run one call on an instance through the generic [`fmi2_cs::run`] (state check, panic
/// barrier, status mapping, logging).
///
/// # Safety
/// `c` is null or an instance returned by `fmi2Instantiate` that is not freed and not used by
/// another thread during the call.
unsafe fn with_instance(
    c: Fmi2Component,
    call: Call,
    f: impl FnOnce(&mut Instance) -> FmiResult,
) -> Fmi2Status {
    if c.is_null() {
        return Status::Error as Fmi2Status;
    }
    // SAFETY: see the function's contract; the reference does not outlive this call.
    let inst = unsafe { &mut *(c as *mut Instance) };
    fmi2_cs::run(inst, call, f) as Fmi2Status
}

fn null(what: &str) -> FmiError {
    crate::instance::error(format!("{what} is a null pointer"))
}

/// A slice from a master's array; `n == 0` accepts a null pointer.
///
/// # Safety
/// Non-null `p` points to `n` valid, aligned `T` that are not written during the call.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> FmiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(null(what));
    }
    // SAFETY: the caller's contract (FMI: arrays have the length the master passes).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// As `slice`, and nothing else accesses the array during the call.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> FmiResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(null(what));
    }
    // SAFETY: the caller's contract (FMI: output arrays have the length the master passes).
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// # Safety
/// Non-null `p` is a NUL-terminated string.
unsafe fn opt_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: FMI strings are NUL-terminated; the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// Define an exported function of an instance: `#[no_mangle]`, the instance `c` first, then the
/// listed C arguments; the body runs through [`with_instance`] (state check, panic barrier,
/// status mapping, logging) with the instance bound to the given name.
macro_rules! export {
    ($(#[$m:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) => $call:ident |$i:ident| $body:expr) => {
        $(#[$m])*
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi2Component, $($arg: $ty),*) -> Fmi2Status {
            // SAFETY: the FMI contract stated on this function: `c` is a live instance used by
            // one thread, pointers are valid for the lengths passed with them, and the body
            // null-checks every pointer (`slice`, `slice_mut`, `opt_str`) before use.
            unsafe { with_instance(c, Call::$call, |$i| $body) }
        }
    };
}

// ----- functions without an instance ----------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// FMI 2.0 contract: strings are NUL-terminated or null; `functions` is null or points to a
/// valid `fmi2CallbackFunctions` whose logger stays valid for the instance's lifetime.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null, points to the master's callback struct (function contract).
        let f = unsafe { &*functions };
        // SAFETY: NUL-terminated or null (function contract).
        let name = unsafe { opt_str(instance_name) };
        let sink = MasterLogger {
            logger: f.logger,
            env: f.component_environment,
            name: c_string(name.unwrap_or("")),
        };
        let fail = |sink: &dyn LogSink, msg: &str| {
            sink.log(
                Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {msg}"),
            );
            std::ptr::null_mut()
        };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return fail(&sink, "instanceName is null or empty");
        };
        if fmu_type != 1 {
            return fail(&sink, &format!("fmuType {fmu_type}: this FMU supports Co-Simulation (fmi2CoSimulation = 1) only"));
        }
        // SAFETY: NUL-terminated or null (function contract).
        let Some(guid) = (unsafe { opt_str(guid) }) else {
            return fail(&sink, "fmuGUID is null");
        };
        // SAFETY: NUL-terminated or null (function contract).
        let location = unsafe { opt_str(resource_location) };
        if location.is_none() && !resource_location.is_null() {
            return fail(&sink, "fmuResourceLocation is not UTF-8");
        }
        match Instance::new(name, guid, location, logging_on != 0, Box::new(sink)) {
            Ok(inst) => Box::into_raw(Box::new(inst)) as Fmi2Component,
            Err((sink, msg)) => fail(sink.as_ref(), &msg),
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` is null or an instance from `fmi2Instantiate`; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: function contract.
    let status = unsafe { with_instance(c, Call::FreeInstance, |_| Ok(Status::Ok)) };
    if status != Status::Ok as Fmi2Status {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` came from Box::into_raw in fmi2Instantiate and is freed exactly once here.
        // The FMU states it still holds are freed with it (its registry owns them).
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }));
}

// ----- life cycle ----------------------------------------------------------------------------

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `categories` holds `n` strings.
    fn fmi2SetDebugLogging(logging_on: Fmi2Boolean, n: usize, categories: *const *const c_char) => SetDebugLogging |inst| {
        let cats = slice(categories, n, "categories[]")?;
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            names.push(opt_str(p).ok_or_else(|| null("a category"))?);
        }
        inst.set_debug_logging(logging_on != 0, &names)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`.
    fn fmi2SetupExperiment(tolerance_defined: Fmi2Boolean, tolerance: f64, start_time: f64, stop_time_defined: Fmi2Boolean, stop_time: f64) => SetupExperiment |inst| {
        inst.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`.
    fn fmi2EnterInitializationMode() => EnterInitializationMode |i| {
        i.enter_initialization_mode()
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`.
    fn fmi2ExitInitializationMode() => ExitInitializationMode |i| {
        i.exit_initialization_mode()
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`.
    fn fmi2Terminate() => Terminate |i| i.terminate()
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`.
    fn fmi2Reset() => Reset |i| i.reset()
}

// ----- get and set -----------------------------------------------------------------------------

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `vr` and `value` hold `nvr` elements.
    fn fmi2GetReal(vr: *const u32, nvr: usize, value: *mut f64) => GetReal |i| {
        i.get_real(slice(vr, nvr, "vr[]")?, slice_mut(value, nvr, "value[]")?)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `vr` and `value` hold `nvr` elements.
    fn fmi2GetInteger(vr: *const u32, nvr: usize, value: *mut c_int) => GetInteger |i| {
        i.get_integer(slice(vr, nvr, "vr[]")?, slice_mut(value, nvr, "value[]")?)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `vr` and `value` hold `nvr` elements.
    fn fmi2GetBoolean(vr: *const u32, nvr: usize, value: *mut c_int) => GetBoolean |i| {
        let vr = slice(vr, nvr, "vr[]")?;
        let out = slice_mut(value, nvr, "value[]")?;
        i.get_boolean(vr, out)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `vr` and `value` hold `nvr` elements.
    fn fmi2GetString(vr: *const u32, nvr: usize, value: *mut *const c_char) => GetString |i| {
        let vr = slice(vr, nvr, "vr[]")?;
        let out = slice_mut(value, nvr, "value[]")?;
        i.get_string(vr, out)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `vr` and `value` hold `nvr` elements.
    fn fmi2SetReal(vr: *const u32, nvr: usize, value: *const f64) => SetReal |i| {
        i.set_real(slice(vr, nvr, "vr[]")?, slice(value, nvr, "value[]")?)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `vr` and `value` hold `nvr` elements.
    fn fmi2SetInteger(vr: *const u32, nvr: usize, value: *const c_int) => SetInteger |i| {
        i.set_integer(slice(vr, nvr, "vr[]")?, slice(value, nvr, "value[]")?)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `vr` and `value` hold `nvr` elements.
    fn fmi2SetBoolean(vr: *const u32, nvr: usize, value: *const c_int) => SetBoolean |i| {
        let vr = slice(vr, nvr, "vr[]")?;
        let values = slice(value, nvr, "value[]")?;
        i.set_boolean(vr, values)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `vr` and `value` hold `nvr` elements.
    fn fmi2SetString(vr: *const u32, nvr: usize, value: *const *const c_char) => SetString |i| {
        let vr = slice(vr, nvr, "vr[]")?;
        let ptrs = slice(value, nvr, "value[]")?;
        // At most a few strings per call (the excitation files): no allocation limit
        // concerns here, this is not fmi2DoStep.
        // SAFETY: each non-null entry is a NUL-terminated string (FMI contract).
        let strs: Vec<Option<&str>> = ptrs.iter().map(|&p| opt_str(p)).collect();
        i.set_string(vr, &strs)
    }
}

// ----- FMU state ---------------------------------------------------------------------------------

// FMU states live in the instance's registry; the master's `fmi2FMUstate` is the registry's
// handle (an address that is only compared, never dereferenced).

/// The handle of a non-null state, `None` for a null one.
fn handle(p: Fmi2FmuState) -> Option<usize> {
    (!p.is_null()).then_some(p as usize)
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `state` points to a writable `fmi2FMUstate`.
    fn fmi2GetFMUstate(state: *mut Fmi2FmuState) => GetFmuState |i| {
        let out = slice_mut(state, 1, "FMUstate")?;
        out[0] = i.get_fmu_state(handle(out[0]))? as Fmi2FmuState;
        Ok(Status::Ok)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`.
    fn fmi2SetFMUstate(state: Fmi2FmuState) => SetFmuState |i| {
        i.set_fmu_state(handle(state).ok_or_else(|| null("FMUstate"))?)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `state` points to an `fmi2FMUstate`.
    fn fmi2FreeFMUstate(state: *mut Fmi2FmuState) => FreeFmuState |i| {
        let out = slice_mut(state, 1, "FMUstate")?;
        if let Some(h) = handle(out[0]) {
            i.free_fmu_state(h)?;
            out[0] = std::ptr::null_mut();
        }
        Ok(Status::Ok)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `size` is writable.
    fn fmi2SerializedFMUstateSize(state: Fmi2FmuState, size: *mut usize) => SerializedFmuStateSize |i| {
        let data = i.serialize_fmu_state(handle(state).ok_or_else(|| null("FMUstate"))?)?;
        slice_mut(size, 1, "size")?[0] = data.len();
        Ok(Status::Ok)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `bytes` holds `size` writable bytes.
    fn fmi2SerializeFMUstate(state: Fmi2FmuState, bytes: *mut c_char, size: usize) => SerializeFmuState |i| {
        let data = i.serialize_fmu_state(handle(state).ok_or_else(|| null("FMUstate"))?)?;
        if size < data.len() {
            return Err(crate::instance::error(format!(
                "buffer of {size} bytes is smaller than the serialized state ({} bytes, see fmi2SerializedFMUstateSize)",
                data.len()
            )));
        }
        let out = slice_mut(bytes as *mut u8, data.len(), "serializedState[]")?;
        out.copy_from_slice(&data);
        Ok(Status::Ok)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `bytes` holds `size` bytes; `state` is writable.
    fn fmi2DeSerializeFMUstate(bytes: *const c_char, size: usize, state: *mut Fmi2FmuState) => DeSerializeFmuState |i| {
        let out = slice_mut(state, 1, "FMUstate")?;
        let data = slice(bytes as *const u8, size, "serializedState[]")?;
        out[0] = i.deserialize_fmu_state(data, handle(out[0]))? as Fmi2FmuState;
        Ok(Status::Ok)
    }
}

// ----- derivatives -------------------------------------------------------------------------------

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`.
    fn fmi2GetDirectionalDerivative(_v_unknown: *const u32, _n_unknown: usize, _v_known: *const u32, _n_known: usize, _dv_known: *const f64, _dv_unknown: *mut f64) => GetDirectionalDerivative |i| {
        i.get_directional_derivative()
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; arrays hold `nvr` elements.
    fn fmi2SetRealInputDerivatives(vr: *const u32, nvr: usize, order: *const c_int, value: *const f64) => SetRealInputDerivatives |i| {
        i.set_real_input_derivatives(
            slice(vr, nvr, "vr[]")?,
            slice(order, nvr, "order[]")?,
            slice(value, nvr, "value[]")?,
        )
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; arrays hold `nvr` elements.
    fn fmi2GetRealOutputDerivatives(vr: *const u32, nvr: usize, order: *const c_int, value: *mut f64) => GetRealOutputDerivatives |i| {
        i.get_real_output_derivatives(
            slice(vr, nvr, "vr[]")?,
            slice(order, nvr, "order[]")?,
            slice_mut(value, nvr, "value[]")?,
        )
    }
}

// ----- stepping ------------------------------------------------------------------------------------

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`.
    fn fmi2DoStep(current_communication_point: f64, communication_step_size: f64, _no_set_fmu_state_prior: Fmi2Boolean) => DoStep |i| {
        i.do_step(current_communication_point, communication_step_size)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`.
    fn fmi2CancelStep() => CancelStep |i| i.cancel_step()
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `value` is writable.
    fn fmi2GetStatus(kind: c_int, value: *mut Fmi2Status) => GetStatus |i| {
        let out = slice_mut(value, 1, "value")?;
        out[0] = i.get_status(kind)? as Fmi2Status;
        Ok(Status::Ok)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `value` is writable.
    fn fmi2GetRealStatus(kind: c_int, value: *mut f64) => GetRealStatus |i| {
        let out = slice_mut(value, 1, "value")?;
        out[0] = i.get_real_status(kind)?;
        Ok(Status::Ok)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `value` is writable.
    fn fmi2GetIntegerStatus(kind: c_int, value: *mut c_int) => GetIntegerStatus |i| {
        let out = slice_mut(value, 1, "value")?;
        out[0] = i.get_integer_status(kind)?;
        Ok(Status::Ok)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `value` is writable.
    fn fmi2GetBooleanStatus(kind: c_int, value: *mut Fmi2Boolean) => GetBooleanStatus |i| {
        let out = slice_mut(value, 1, "value")?;
        out[0] = i.get_boolean_status(kind)? as Fmi2Boolean;
        Ok(Status::Ok)
    }
}

export! {
    /// # Safety
    /// FMI contract: `c` from `fmi2Instantiate`; `value` is writable.
    fn fmi2GetStringStatus(kind: c_int, value: *mut *const c_char) => GetStringStatus |i| {
        let out = slice_mut(value, 1, "value")?;
        out[0] = i.get_string_status(kind)?;
        Ok(Status::Ok)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    struct Sink(Arc<Mutex<Vec<(Status, String, String)>>>);
    impl LogSink for Sink {
        fn log(&self, status: Status, category: &str, message: &str) {
            self.0
                .lock()
                .unwrap()
                .push((status, category.into(), message.into()));
        }
    }

    #[test]
    fn a_panic_becomes_fatal_and_only_free_remains() {
        let log = Arc::new(Mutex::new(Vec::new()));
        let m = gearbox_nvh::model::Model::benchmark();
        let guid = crate::description::guid(&m, &crate::VariableTable::new(&m));
        let inst = Instance::new("p", &guid, None, false, Box::new(Sink(log.clone())))
            .map_err(|e| e.1)
            .unwrap();
        let c = Box::into_raw(Box::new(inst)) as Fmi2Component;
        // SAFETY: `c` is a live instance made above and used by this thread only.
        unsafe {
            let s = with_instance(c, Call::EnterInitializationMode, |_| panic!("boom"));
            assert_eq!(s, Status::Fatal as Fmi2Status);
            assert_eq!(fmi2EnterInitializationMode(c), Status::Fatal as Fmi2Status);
            fmi2FreeInstance(c);
        }
        let log = log.lock().unwrap();
        assert!(log.iter().any(|(s, cat, msg)| *s == Status::Fatal
            && cat == "logStatusFatal"
            && msg.contains("fmi2EnterInitializationMode: internal error (panic): boom")));
    }
}
