//! Shared helpers of the FMI tests: the cdylib loaded through libloading, the exported API as
//! function pointers, a logger that records every message, and a small instance wrapper.
#![allow(dead_code, unsafe_code, clippy::missing_safety_doc)]

use libloading::Library;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::Mutex;

pub type Comp = *mut c_void;
pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;
pub const FATAL: c_int = 4;

/// The variadic fmi2CallbackLogger type.
pub type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

#[repr(C)]
pub struct Callbacks {
    pub logger: Option<Logger>,
    pub allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub env: *mut c_void,
}

#[derive(Debug, Clone)]
pub struct Message {
    pub instance: String,
    pub status: c_int,
    pub category: String,
    pub format: String,
    pub text: String,
}

/// Where the logger of one instance writes (its address is the componentEnvironment).
#[derive(Default)]
pub struct Collector {
    pub messages: Mutex<Vec<Message>>,
}

impl Collector {
    pub fn take(&self) -> Vec<Message> {
        std::mem::take(&mut *self.messages.lock().unwrap())
    }
    pub fn any(&self, f: impl Fn(&Message) -> bool) -> bool {
        self.messages.lock().unwrap().iter().any(f)
    }
}

/// A non-variadic stand-in for the variadic logger: on x86-64 System V the first six integer
/// arguments travel in registers whether the callee is variadic or not, and the FMU always
/// passes exactly one argument after the format ("%s", message).
unsafe extern "C" fn record(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    let s = |p: *const c_char| {
        if p.is_null() {
            "<NULL>".to_string()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let fmt = s(format);
    let text = if fmt == "%s" { s(arg) } else { fmt.clone() };
    let m = Message {
        instance: s(name),
        status,
        category: s(category),
        format: fmt,
        text,
    };
    if std::env::var_os("FMI_TEST_VERBOSE").is_some() {
        eprintln!("[{}] {} {}: {}", m.instance, m.status, m.category, m.text);
    }
    if !env.is_null() {
        let c = unsafe { &*(env as *const Collector) };
        c.messages.lock().unwrap().push(m);
    }
}

pub fn logger() -> Logger {
    // SAFETY: see `record`; both are extern "C" with the same leading parameters.
    unsafe { std::mem::transmute::<*const (), Logger>(record as *const ()) }
}

/// Path of the cdylib cargo built for this test run: `target/<profile>/deps/libgearbox_nvh_fmu.so`
/// (rebuilt as a dependency of the tests; the copy in `target/<profile>/` is only refreshed by
/// `cargo build`, so it may be stale).
pub fn library_path() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let p = deps.join("libgearbox_nvh_fmu.so");
    assert!(p.is_file(), "{} missing", p.display());
    p
}

macro_rules! api {
    ($($field:ident : $sym:literal => $ty:ty,)*) => {
        pub struct Api {
            pub lib: Library,
            $(pub $field: $ty,)*
        }
        impl Api {
            pub fn load_from(path: &std::path::Path) -> Api {
                unsafe {
                    let lib = Library::new(path).expect("load the FMU library");
                    $(let $field: $ty = *lib.get::<$ty>(concat!($sym, "\0").as_bytes()).expect($sym);)*
                    Api { lib, $($field,)* }
                }
            }
        }
        pub const EXPORTED: &[&str] = &[$($sym,)*];
    };
}

type Vr = *const u32;
api! {
    get_types_platform: "fmi2GetTypesPlatform" => unsafe extern "C" fn() -> *const c_char,
    get_version: "fmi2GetVersion" => unsafe extern "C" fn() -> *const c_char,
    set_debug_logging: "fmi2SetDebugLogging" => unsafe extern "C" fn(Comp, c_int, usize, *const *const c_char) -> c_int,
    instantiate: "fmi2Instantiate" => unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Comp,
    free_instance: "fmi2FreeInstance" => unsafe extern "C" fn(Comp),
    setup_experiment: "fmi2SetupExperiment" => unsafe extern "C" fn(Comp, c_int, f64, f64, c_int, f64) -> c_int,
    enter_init: "fmi2EnterInitializationMode" => unsafe extern "C" fn(Comp) -> c_int,
    exit_init: "fmi2ExitInitializationMode" => unsafe extern "C" fn(Comp) -> c_int,
    terminate: "fmi2Terminate" => unsafe extern "C" fn(Comp) -> c_int,
    reset: "fmi2Reset" => unsafe extern "C" fn(Comp) -> c_int,
    get_real: "fmi2GetReal" => unsafe extern "C" fn(Comp, Vr, usize, *mut f64) -> c_int,
    get_integer: "fmi2GetInteger" => unsafe extern "C" fn(Comp, Vr, usize, *mut c_int) -> c_int,
    get_boolean: "fmi2GetBoolean" => unsafe extern "C" fn(Comp, Vr, usize, *mut c_int) -> c_int,
    get_string: "fmi2GetString" => unsafe extern "C" fn(Comp, Vr, usize, *mut *const c_char) -> c_int,
    set_real: "fmi2SetReal" => unsafe extern "C" fn(Comp, Vr, usize, *const f64) -> c_int,
    set_integer: "fmi2SetInteger" => unsafe extern "C" fn(Comp, Vr, usize, *const c_int) -> c_int,
    set_boolean: "fmi2SetBoolean" => unsafe extern "C" fn(Comp, Vr, usize, *const c_int) -> c_int,
    set_string: "fmi2SetString" => unsafe extern "C" fn(Comp, Vr, usize, *const *const c_char) -> c_int,
    get_fmu_state: "fmi2GetFMUstate" => unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int,
    set_fmu_state: "fmi2SetFMUstate" => unsafe extern "C" fn(Comp, *mut c_void) -> c_int,
    free_fmu_state: "fmi2FreeFMUstate" => unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int,
    serialized_size: "fmi2SerializedFMUstateSize" => unsafe extern "C" fn(Comp, *mut c_void, *mut usize) -> c_int,
    serialize: "fmi2SerializeFMUstate" => unsafe extern "C" fn(Comp, *mut c_void, *mut c_char, usize) -> c_int,
    deserialize: "fmi2DeSerializeFMUstate" => unsafe extern "C" fn(Comp, *const c_char, usize, *mut *mut c_void) -> c_int,
    get_directional_derivative: "fmi2GetDirectionalDerivative" => unsafe extern "C" fn(Comp, Vr, usize, Vr, usize, *const f64, *mut f64) -> c_int,
    set_input_derivatives: "fmi2SetRealInputDerivatives" => unsafe extern "C" fn(Comp, Vr, usize, *const c_int, *const f64) -> c_int,
    get_output_derivatives: "fmi2GetRealOutputDerivatives" => unsafe extern "C" fn(Comp, Vr, usize, *const c_int, *mut f64) -> c_int,
    do_step: "fmi2DoStep" => unsafe extern "C" fn(Comp, f64, f64, c_int) -> c_int,
    cancel_step: "fmi2CancelStep" => unsafe extern "C" fn(Comp) -> c_int,
    get_status: "fmi2GetStatus" => unsafe extern "C" fn(Comp, c_int, *mut c_int) -> c_int,
    get_real_status: "fmi2GetRealStatus" => unsafe extern "C" fn(Comp, c_int, *mut f64) -> c_int,
    get_integer_status: "fmi2GetIntegerStatus" => unsafe extern "C" fn(Comp, c_int, *mut c_int) -> c_int,
    get_boolean_status: "fmi2GetBooleanStatus" => unsafe extern "C" fn(Comp, c_int, *mut c_int) -> c_int,
    get_string_status: "fmi2GetStringStatus" => unsafe extern "C" fn(Comp, c_int, *mut *const c_char) -> c_int,
}

impl Api {
    pub fn load() -> Api {
        Api::load_from(&library_path())
    }
}

/// GUID of the built-in benchmark's FMU.
pub fn benchmark_guid() -> String {
    let m = gearbox_nvh::model::Model::benchmark();
    let t = gearbox_nvh_fmu::VariableTable::new(&m);
    gearbox_nvh_fmu::description::guid(&m, &t)
}

/// Value reference of a variable of the benchmark FMU.
pub fn vr(name: &str) -> u32 {
    let t = gearbox_nvh_fmu::VariableTable::new(&gearbox_nvh::model::Model::benchmark());
    t.by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

/// One instance with its own log collector.
pub struct Fmu<'a> {
    pub api: &'a Api,
    pub c: Comp,
    pub log: Box<Collector>,
    callbacks: Box<Callbacks>,
}

impl<'a> Fmu<'a> {
    /// Instantiate the built-in benchmark (null resource location).
    pub fn new(api: &'a Api) -> Fmu<'a> {
        Fmu::with(api, "inst", &benchmark_guid(), None).expect("instantiate")
    }

    pub fn with(
        api: &'a Api,
        name: &str,
        guid: &str,
        resources: Option<&str>,
    ) -> Result<Fmu<'a>, Vec<Message>> {
        let log = Box::<Collector>::default();
        let callbacks = Box::new(Callbacks {
            logger: Some(logger()),
            allocate: None,
            free: None,
            step_finished: None,
            env: &*log as *const Collector as *mut c_void,
        });
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let res = resources.map(|r| CString::new(r).unwrap());
        let c = unsafe {
            (api.instantiate)(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            return Err(log.take());
        }
        Ok(Fmu {
            api,
            c,
            log,
            callbacks,
        })
    }

    pub fn setup(&self, start: f64) -> c_int {
        unsafe { (self.api.setup_experiment)(self.c, 0, 0.0, start, 0, 0.0) }
    }
    pub fn enter(&self) -> c_int {
        unsafe { (self.api.enter_init)(self.c) }
    }
    pub fn exit(&self) -> c_int {
        unsafe { (self.api.exit_init)(self.c) }
    }
    /// Setup, enter and exit initialization at time 0.
    pub fn init(&self) {
        assert_eq!(self.setup(0.0), OK);
        assert_eq!(self.enter(), OK);
        assert_eq!(self.exit(), OK);
    }
    /// The benchmark at `speed` rpm, initialized.
    pub fn started(api: &'a Api, speed: f64) -> Fmu<'a> {
        let f = Fmu::new(api);
        assert_eq!(f.set1("op_speed", speed), OK);
        f.init();
        f
    }
    /// Steps of length `h` from `steps.start * h`, each returning fmi2OK.
    pub fn run(&self, steps: std::ops::Range<usize>, h: f64) {
        for n in steps {
            assert_eq!(self.step(n as f64 * h, h), OK, "step {n}");
        }
    }
    pub fn step(&self, t: f64, h: f64) -> c_int {
        unsafe { (self.api.do_step)(self.c, t, h, 0) }
    }
    pub fn get(&self, vrs: &[u32]) -> (c_int, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn get1(&self, name: &str) -> f64 {
        let (s, v) = self.get(&[vr(name)]);
        assert_eq!(s, OK, "get {name}: {:?}", self.log.take());
        v[0]
    }
    pub fn set(&self, vrs: &[u32], values: &[f64]) -> c_int {
        unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn set1(&self, name: &str, v: f64) -> c_int {
        self.set(&[vr(name)], &[v])
    }
    pub fn get_int(&self, vrs: &[u32]) -> (c_int, Vec<c_int>) {
        let mut v = vec![0; vrs.len()];
        let s = unsafe { (self.api.get_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    /// Every Real and Integer output (Integers as f64), in value-reference order.
    pub fn outputs(&self) -> Vec<f64> {
        let t = gearbox_nvh_fmu::VariableTable::new(&gearbox_nvh::model::Model::benchmark());
        let mut out = Vec::new();
        for v in t
            .vars
            .iter()
            .filter(|v| v.causality == gearbox_nvh_fmu::variables::Causality::Output)
        {
            match v.ty {
                gearbox_nvh_fmu::variables::VarType::Real => out.push(self.get(&[v.vr]).1[0]),
                gearbox_nvh_fmu::variables::VarType::Integer => {
                    out.push(f64::from(self.get_int(&[v.vr]).1[0]))
                }
                _ => {}
            }
        }
        out
    }
    /// Take the state as serialized bytes.
    pub fn save(&self) -> Vec<u8> {
        unsafe {
            let mut st: *mut c_void = std::ptr::null_mut();
            assert_eq!((self.api.get_fmu_state)(self.c, &mut st), OK);
            let mut n = 0usize;
            assert_eq!((self.api.serialized_size)(self.c, st, &mut n), OK);
            let mut buf = vec![0u8; n];
            assert_eq!(
                (self.api.serialize)(self.c, st, buf.as_mut_ptr() as *mut c_char, n),
                OK
            );
            assert_eq!((self.api.free_fmu_state)(self.c, &mut st), OK);
            assert!(st.is_null());
            buf
        }
    }
    /// Restore serialized bytes.
    pub fn load_state(&self, bytes: &[u8]) -> c_int {
        unsafe {
            let mut st: *mut c_void = std::ptr::null_mut();
            let s = (self.api.deserialize)(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut st,
            );
            if s != OK {
                return s;
            }
            let r = (self.api.set_fmu_state)(self.c, st);
            assert_eq!((self.api.free_fmu_state)(self.c, &mut st), OK);
            r
        }
    }
}

impl Drop for Fmu<'_> {
    fn drop(&mut self) {
        unsafe { (self.api.free_instance)(self.c) };
        let _ = &self.callbacks;
    }
}

/// Resident set size of this process, bytes.
pub fn rss_bytes() -> usize {
    let s = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: usize = s
        .split_whitespace()
        .nth(1)
        .and_then(|x| x.parse().ok())
        .unwrap_or(0);
    pages * 4096
}
