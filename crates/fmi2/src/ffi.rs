//! The C boundary of FMI 2.0 Co-Simulation, generic over a [`Slave`]: the C types, the master's
//! logger, pointer conversions, fmi2Instantiate and fmi2FreeInstance, and [`export_fmi2!`]
//! (crate::export_fmi2), which emits every `#[no_mangle] extern "C" fn fmi2...` of an FMU.
//! The only module of the crate with `unsafe`.
//!
//! Every function: null checks (a null pointer is refused with a message), `catch_unwind`,
//! converts pointers to slices and `&str`, calls ONE safe [`Slave`] method through
//! [`crate::run`] (state check, panic barrier: a panic becomes `fmi2Fatal`, status mapping and
//! logging). Soundness rests on the FMI contract that the master passes pointers that are valid
//! for the stated lengths and an `fmi2Component` returned by `fmi2Instantiate` and not yet
//! freed, and does not call one instance from two threads at the same time.
//!
//! No globals, no `thread_local!`, no background threads: the library can be unloaded and
//! loaded again.
#![allow(unsafe_code)]

use crate::logging::{CallLog, LogCategory, LogSink};
use crate::slave::Slave;
use crate::state::Call;
use crate::status::{error, FmiError, FmiResult, Status};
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

/// Run one call on an instance through [`crate::run`] (state check, panic barrier, status
/// mapping, logging; `args` writes the call's arguments when logCalls is on); a null instance
/// is refused.
///
/// # Safety
/// `c` is null or an instance of `S` returned by [`instantiate`] that is not freed and not used
/// by another thread during the call.
pub unsafe fn with_instance<S: Slave>(
    c: Fmi2Component,
    call: Call,
    args: impl FnOnce(&mut CallLog),
    f: impl FnOnce(&mut S) -> FmiResult,
) -> Fmi2Status {
    if c.is_null() {
        return Status::Error as Fmi2Status;
    }
    // SAFETY: see the function's contract; the reference does not outlive this call.
    let inst = unsafe { &mut *(c as *mut S) };
    crate::slave::run(inst, call, args, f) as Fmi2Status
}

/// The strings of an output array the FMU wrote (fmi2GetString), for the call's message.
///
/// # Safety
/// As [`strs`], after a successful fmi2GetString.
pub unsafe fn out_strs<'a>(p: *mut *const c_char, n: usize) -> FmiResult<Vec<Option<&'a str>>> {
    // SAFETY: the caller's contract.
    unsafe { strs(p as *const *const c_char, n) }
}

/// The error of a null pointer.
pub fn null(what: &str) -> FmiError {
    error(format!("{what} is a null pointer"))
}

/// A slice from a master's array; `n == 0` accepts a null pointer.
///
/// # Safety
/// Non-null `p` points to `n` valid, aligned `T` that are not written during the call.
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> FmiResult<&'a [T]> {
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
/// As [`slice`], and nothing else accesses the array during the call.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> FmiResult<&'a mut [T]> {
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
pub unsafe fn opt_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: FMI strings are NUL-terminated; the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// The strings of a master's array of `n` strings (`None` for a null or non-UTF-8 one).
///
/// # Safety
/// As [`slice`]; each non-null entry is a NUL-terminated string.
pub unsafe fn strs<'a>(p: *const *const c_char, n: usize) -> FmiResult<Vec<Option<&'a str>>> {
    // SAFETY: the caller's contract.
    let ptrs = unsafe { slice(p, n, "value[]") }?;
    // SAFETY: each non-null entry is a NUL-terminated string (the caller's contract).
    Ok(ptrs.iter().map(|&s| unsafe { opt_str(s) }).collect())
}

/// FMU states live in the instance's registry; the master's `fmi2FMUstate` is the registry's
/// handle (an address that is only compared, never dereferenced). The handle of a non-null
/// state, `None` for a null one.
pub fn handle(p: Fmi2FmuState) -> Option<usize> {
    (!p.is_null()).then_some(p as usize)
}

/// fmi2Instantiate of `S`: refuses a null callback struct, an empty or blank name, another type than
/// Co-Simulation and a null GUID, with a message to the master's logger.
///
/// # Safety
/// FMI 2.0 contract: strings are NUL-terminated or null; `functions` is null or points to a
/// valid `fmi2CallbackFunctions` whose logger stays valid for the instance's lifetime.
pub unsafe fn instantiate<S: Slave>(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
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
                LogCategory::StatusError.name(),
                &format!("fmi2Instantiate: {msg}"),
            );
            std::ptr::null_mut()
        };
        // A name of blanks names nothing either: refused like an empty one.
        let Some(name) = name.filter(|n| !n.trim().is_empty()) else {
            return fail(&sink, "instanceName is null, empty or only blanks");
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
        match S::instantiate(name, guid, location, logging_on != 0, Box::new(sink)) {
            Ok(inst) => {
                inst.logger().log_call("fmi2Instantiate", Status::Ok, |l| {
                    l.string("instanceName", Some(name))
                        .arg("fmuType", fmu_type)
                        .string("fmuGUID", Some(guid))
                        .string("fmuResourceLocation", location)
                        .arg("loggingOn", logging_on);
                });
                Box::into_raw(Box::new(inst)) as Fmi2Component
            }
            Err((sink, msg)) => fail(sink.as_ref(), &msg),
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance of `S` (the FMU states it still holds are freed with it).
///
/// # Safety
/// `c` is null or an instance of `S` from [`instantiate`]; it must not be used afterwards.
pub unsafe fn free_instance<S: Slave>(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: function contract.
    let status = unsafe { with_instance::<S>(c, Call::FreeInstance, |_| {}, |_| Ok(Status::Ok)) };
    if status != Status::Ok as Fmi2Status {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` came from Box::into_raw in `instantiate` and is freed exactly once here.
        drop(unsafe { Box::from_raw(c as *mut S) });
    }));
}

/// The serialized form of the state `h` that fits a buffer of `size` bytes.
pub fn serialized<S: Slave>(s: &S, state: Fmi2FmuState, size: usize) -> FmiResult<Vec<u8>> {
    let data = s.serialize_fmu_state(handle(state).ok_or_else(|| null("FMUstate"))?)?;
    if size < data.len() {
        return Err(error(format!(
            "buffer of {size} bytes is smaller than the serialized state ({} bytes, see fmi2SerializedFMUstateSize)",
            data.len()
        )));
    }
    Ok(data)
}

/// One exported function of an instance (used by [`export_fmi2!`](crate::export_fmi2)):
/// `#[no_mangle]`, the instance `c` first, then the listed C arguments; the body runs through
/// [`with_instance`] with the instance bound to the given name. `log` is evaluated before the
/// call and gives the closure that writes the arguments into the logCalls message (run after
/// the call, only when the category is on).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_export_fn {
    ($slave:ty; fn $name:ident($($arg:ident: $argty:ty),* $(,)?) => $call:ident |$i:ident| $body:expr) => {
        $crate::__fmi2_export_fn! { $slave; fn $name($($arg: $argty),*) => $call log |_| {}; |$i| $body }
    };
    ($slave:ty; fn $name:ident($($arg:ident: $argty:ty),* $(,)?) => $call:ident log $log:expr; |$i:ident| $body:expr) => {
        /// # Safety
        /// FMI 2.0 contract: `c` from `fmi2Instantiate`, used by one thread; pointers are valid
        /// for the lengths passed with them.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: $crate::ffi::Fmi2Component, $($arg: $argty),*) -> $crate::ffi::Fmi2Status {
            // SAFETY: the FMI contract stated on this function: `c` is a live instance used by
            // one thread, pointers are valid for the lengths passed with them, and the body
            // null-checks every pointer (`slice`, `slice_mut`, `opt_str`) before use.
            unsafe {
                $crate::ffi::with_instance::<$slave>(
                    c,
                    $crate::Call::$call,
                    $log,
                    |$i: &mut $slave| $body,
                )
            }
        }
    };
}

/// Emit the complete FMI 2.0 Co-Simulation C API of an FMU whose instances are `$slave`
/// (a [`Slave`]): every `#[no_mangle] extern "C" fn fmi2...`. Invoke it once, in a module of
/// the cdylib that allows `unsafe_code`.
#[macro_export]
macro_rules! export_fmi2 {
    ($slave:ty) => {
        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
            c"default".as_ptr()
        }

        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
            c"2.0".as_ptr()
        }

        /// # Safety
        /// FMI 2.0 contract: strings are NUL-terminated or null; `functions` is null or points
        /// to a valid `fmi2CallbackFunctions` whose logger stays valid for the instance's
        /// lifetime.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: *const ::std::ffi::c_char,
            fmu_type: ::std::ffi::c_int,
            guid: *const ::std::ffi::c_char,
            resource_location: *const ::std::ffi::c_char,
            functions: *const $crate::ffi::Fmi2CallbackFunctions,
            _visible: $crate::ffi::Fmi2Boolean,
            logging_on: $crate::ffi::Fmi2Boolean,
        ) -> $crate::ffi::Fmi2Component {
            // SAFETY: the function's contract is `instantiate`'s.
            unsafe {
                $crate::ffi::instantiate::<$slave>(
                    instance_name,
                    fmu_type,
                    guid,
                    resource_location,
                    functions,
                    logging_on,
                )
            }
        }

        /// # Safety
        /// `c` is null or an instance from `fmi2Instantiate`; it must not be used afterwards.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeInstance(c: $crate::ffi::Fmi2Component) {
            // SAFETY: the function's contract is `free_instance`'s.
            unsafe { $crate::ffi::free_instance::<$slave>(c) }
        }

        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SetDebugLogging(logging_on: $crate::ffi::Fmi2Boolean, n: usize, categories: *const *const ::std::ffi::c_char) => SetDebugLogging
            log |l| {
                l.arg("loggingOn", logging_on).arg("nCategories", n)
                    .strings("categories", $crate::ffi::strs(categories, n).as_deref());
            };
            |i| {
                let cats = $crate::ffi::slice(categories, n, "categories[]")?;
                let mut names = Vec::with_capacity(n);
                for &p in cats {
                    names.push($crate::ffi::opt_str(p).ok_or_else(|| $crate::ffi::null("a category"))?);
                }
                $crate::Slave::set_debug_logging(i, logging_on != 0, &names)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SetupExperiment(tolerance_defined: $crate::ffi::Fmi2Boolean, tolerance: f64, start_time: f64, stop_time_defined: $crate::ffi::Fmi2Boolean, stop_time: f64) => SetupExperiment
            log |l| {
                l.arg("toleranceDefined", tolerance_defined).arg("tolerance", tolerance)
                    .arg("startTime", start_time).arg("stopTimeDefined", stop_time_defined)
                    .arg("stopTime", stop_time);
            };
            |i| {
                $crate::Slave::setup_experiment(
                    i,
                    (tolerance_defined != 0).then_some(tolerance),
                    start_time,
                    (stop_time_defined != 0).then_some(stop_time),
                )
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2EnterInitializationMode() => EnterInitializationMode |i| $crate::Slave::enter_initialization_mode(i)
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2ExitInitializationMode() => ExitInitializationMode |i| $crate::Slave::exit_initialization_mode(i)
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2Terminate() => Terminate |i| $crate::Slave::terminate(i)
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2Reset() => Reset |i| $crate::Slave::reset(i)
        }

        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetReal(vr: *const u32, nvr: usize, value: *mut f64) => GetReal
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""))
                    .outputs("value", || $crate::ffi::slice(value, nvr, ""));
            };
            |i| {
                $crate::Slave::get_real(i, $crate::ffi::slice(vr, nvr, "vr[]")?, $crate::ffi::slice_mut(value, nvr, "value[]")?)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetInteger(vr: *const u32, nvr: usize, value: *mut ::std::ffi::c_int) => GetInteger
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""))
                    .outputs("value", || $crate::ffi::slice(value, nvr, ""));
            };
            |i| {
                $crate::Slave::get_integer(i, $crate::ffi::slice(vr, nvr, "vr[]")?, $crate::ffi::slice_mut(value, nvr, "value[]")?)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetBoolean(vr: *const u32, nvr: usize, value: *mut ::std::ffi::c_int) => GetBoolean
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""))
                    .outputs("value", || $crate::ffi::slice(value, nvr, ""));
            };
            |i| {
                $crate::Slave::get_boolean(i, $crate::ffi::slice(vr, nvr, "vr[]")?, $crate::ffi::slice_mut(value, nvr, "value[]")?)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetString(vr: *const u32, nvr: usize, value: *mut *const ::std::ffi::c_char) => GetString
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""));
                if l.succeeded() {
                    l.strings("value", $crate::ffi::out_strs(value, nvr).as_deref());
                } else {
                    l.unwritten("value");
                }
            };
            |i| {
                $crate::Slave::get_string(i, $crate::ffi::slice(vr, nvr, "vr[]")?, $crate::ffi::slice_mut(value, nvr, "value[]")?)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SetReal(vr: *const u32, nvr: usize, value: *const f64) => SetReal
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""))
                    .values("value", $crate::ffi::slice(value, nvr, ""));
            };
            |i| {
                $crate::Slave::set_real(i, $crate::ffi::slice(vr, nvr, "vr[]")?, $crate::ffi::slice(value, nvr, "value[]")?)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SetInteger(vr: *const u32, nvr: usize, value: *const ::std::ffi::c_int) => SetInteger
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""))
                    .values("value", $crate::ffi::slice(value, nvr, ""));
            };
            |i| {
                $crate::Slave::set_integer(i, $crate::ffi::slice(vr, nvr, "vr[]")?, $crate::ffi::slice(value, nvr, "value[]")?)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SetBoolean(vr: *const u32, nvr: usize, value: *const ::std::ffi::c_int) => SetBoolean
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""))
                    .values("value", $crate::ffi::slice(value, nvr, ""));
            };
            |i| {
                $crate::Slave::set_boolean(i, $crate::ffi::slice(vr, nvr, "vr[]")?, $crate::ffi::slice(value, nvr, "value[]")?)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SetString(vr: *const u32, nvr: usize, value: *const *const ::std::ffi::c_char) => SetString
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""))
                    .strings("value", $crate::ffi::strs(value, nvr).as_deref());
            };
            |i| {
                let vr = $crate::ffi::slice(vr, nvr, "vr[]")?;
                // At most a few strings per call: this is not fmi2DoStep.
                $crate::Slave::set_string(i, vr, &$crate::ffi::strs(value, nvr)?)
            }
        }

        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetFMUstate(state: *mut $crate::ffi::Fmi2FmuState) => GetFmuState
            log |l| {
                l.outputs("FMUstate", || $crate::ffi::slice(state, 1, ""));
            };
            |i| {
                let out = $crate::ffi::slice_mut(state, 1, "FMUstate")?;
                out[0] = $crate::Slave::get_fmu_state(i, $crate::ffi::handle(out[0]))? as $crate::ffi::Fmi2FmuState;
                Ok($crate::Status::Ok)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SetFMUstate(state: $crate::ffi::Fmi2FmuState) => SetFmuState
            log |l| {
                l.arg("FMUstate", state);
            };
            |i| {
                $crate::Slave::set_fmu_state(i, $crate::ffi::handle(state).ok_or_else(|| $crate::ffi::null("FMUstate"))?)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2FreeFMUstate(state: *mut $crate::ffi::Fmi2FmuState) => FreeFmuState
            // the handle as passed: the call sets it to NULL
            log {
                let passed = $crate::ffi::slice(state, 1, "").map(|s| s[0]);
                move |l| {
                    l.values("FMUstate", passed.as_ref().map(::std::slice::from_ref));
                }
            };
            |i| {
                let out = $crate::ffi::slice_mut(state, 1, "FMUstate")?;
                if let Some(h) = $crate::ffi::handle(out[0]) {
                    $crate::Slave::free_fmu_state(i, h)?;
                    out[0] = ::std::ptr::null_mut();
                }
                Ok($crate::Status::Ok)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SerializedFMUstateSize(state: $crate::ffi::Fmi2FmuState, size: *mut usize) => SerializedFmuStateSize
            log |l| {
                l.arg("FMUstate", state).outputs("size", || $crate::ffi::slice(size, 1, ""));
            };
            |i| {
                let data = $crate::ffi::serialized(i, state, usize::MAX)?;
                $crate::ffi::slice_mut(size, 1, "size")?[0] = data.len();
                Ok($crate::Status::Ok)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SerializeFMUstate(state: $crate::ffi::Fmi2FmuState, bytes: *mut ::std::ffi::c_char, size: usize) => SerializeFmuState
            log |l| {
                l.arg("FMUstate", state).arg("serializedState", bytes).arg("size", size);
            };
            |i| {
                let data = $crate::ffi::serialized(i, state, size)?;
                let out = $crate::ffi::slice_mut(bytes as *mut u8, data.len(), "serializedState[]")?;
                out.copy_from_slice(&data);
                Ok($crate::Status::Ok)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2DeSerializeFMUstate(bytes: *const ::std::ffi::c_char, size: usize, state: *mut $crate::ffi::Fmi2FmuState) => DeSerializeFmuState
            log |l| {
                l.arg("serializedState", bytes).arg("size", size)
                    .outputs("FMUstate", || $crate::ffi::slice(state, 1, ""));
            };
            |i| {
                let out = $crate::ffi::slice_mut(state, 1, "FMUstate")?;
                let data = $crate::ffi::slice(bytes as *const u8, size, "serializedState[]")?;
                out[0] = $crate::Slave::deserialize_fmu_state(i, data, $crate::ffi::handle(out[0]))? as $crate::ffi::Fmi2FmuState;
                Ok($crate::Status::Ok)
            }
        }

        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetDirectionalDerivative(_v_unknown: *const u32, n_unknown: usize, _v_known: *const u32, n_known: usize, _dv_known: *const f64, _dv_unknown: *mut f64) => GetDirectionalDerivative
            log |l| {
                l.arg("nUnknown", n_unknown).arg("nKnown", n_known);
            };
            |i| {
                $crate::Slave::get_directional_derivative(i)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2SetRealInputDerivatives(vr: *const u32, nvr: usize, order: *const ::std::ffi::c_int, value: *const f64) => SetRealInputDerivatives
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""))
                    .values("order", $crate::ffi::slice(order, nvr, ""))
                    .values("value", $crate::ffi::slice(value, nvr, ""));
            };
            |i| {
                $crate::Slave::set_real_input_derivatives(
                    i,
                    $crate::ffi::slice(vr, nvr, "vr[]")?,
                    $crate::ffi::slice(order, nvr, "order[]")?,
                    $crate::ffi::slice(value, nvr, "value[]")?,
                )
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetRealOutputDerivatives(vr: *const u32, nvr: usize, order: *const ::std::ffi::c_int, value: *mut f64) => GetRealOutputDerivatives
            log |l| {
                l.arg("nvr", nvr).values("vr", $crate::ffi::slice(vr, nvr, ""))
                    .values("order", $crate::ffi::slice(order, nvr, ""))
                    .outputs("value", || $crate::ffi::slice(value, nvr, ""));
            };
            |i| {
                $crate::Slave::get_real_output_derivatives(
                    i,
                    $crate::ffi::slice(vr, nvr, "vr[]")?,
                    $crate::ffi::slice(order, nvr, "order[]")?,
                    $crate::ffi::slice_mut(value, nvr, "value[]")?,
                )
            }
        }

        $crate::__fmi2_export_fn! { $slave;
            fn fmi2DoStep(current_communication_point: f64, communication_step_size: f64, no_set_fmu_state_prior: $crate::ffi::Fmi2Boolean) => DoStep
            log |l| {
                l.arg("currentCommunicationPoint", current_communication_point)
                    .arg("communicationStepSize", communication_step_size)
                    .arg("noSetFMUStatePriorToCurrentPoint", no_set_fmu_state_prior);
            };
            |i| {
                $crate::Slave::do_step(i, current_communication_point, communication_step_size)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2CancelStep() => CancelStep |i| $crate::Slave::cancel_step(i)
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetStatus(kind: ::std::ffi::c_int, value: *mut $crate::ffi::Fmi2Status) => GetStatus
            log |l| {
                l.arg("s", kind).outputs("value", || $crate::ffi::slice(value, 1, ""));
            };
            |i| {
                let out = $crate::ffi::slice_mut(value, 1, "value")?;
                out[0] = $crate::Slave::get_status(i, kind)? as $crate::ffi::Fmi2Status;
                Ok($crate::Status::Ok)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetRealStatus(kind: ::std::ffi::c_int, value: *mut f64) => GetRealStatus
            log |l| {
                l.arg("s", kind).outputs("value", || $crate::ffi::slice(value, 1, ""));
            };
            |i| {
                let out = $crate::ffi::slice_mut(value, 1, "value")?;
                out[0] = $crate::Slave::get_real_status(i, kind)?;
                Ok($crate::Status::Ok)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetIntegerStatus(kind: ::std::ffi::c_int, value: *mut ::std::ffi::c_int) => GetIntegerStatus
            log |l| {
                l.arg("s", kind).outputs("value", || $crate::ffi::slice(value, 1, ""));
            };
            |i| {
                let out = $crate::ffi::slice_mut(value, 1, "value")?;
                out[0] = $crate::Slave::get_integer_status(i, kind)?;
                Ok($crate::Status::Ok)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetBooleanStatus(kind: ::std::ffi::c_int, value: *mut $crate::ffi::Fmi2Boolean) => GetBooleanStatus
            log |l| {
                l.arg("s", kind).outputs("value", || $crate::ffi::slice(value, 1, ""));
            };
            |i| {
                let out = $crate::ffi::slice_mut(value, 1, "value")?;
                out[0] = $crate::Slave::get_boolean_status(i, kind)? as $crate::ffi::Fmi2Boolean;
                Ok($crate::Status::Ok)
            }
        }
        $crate::__fmi2_export_fn! { $slave;
            fn fmi2GetStringStatus(kind: ::std::ffi::c_int, value: *mut *const ::std::ffi::c_char) => GetStringStatus
            log |l| {
                l.arg("s", kind);
            };
            |i| {
                let out = $crate::ffi::slice_mut(value, 1, "value")?;
                out[0] = $crate::Slave::get_string_status(i, kind)?;
                Ok($crate::Status::Ok)
            }
        }
    };
}
