//! The exported FMI 2.0 Co-Simulation C API driven through the cdylib (libloading): exports,
//! state machine, bad arguments, logging, FMU state, reset, resource URIs, step sizes.
#![allow(unsafe_code)]

use fmi_common::*;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use test_support::fmi as fmi_common;

/// A benchmark instance at `speed` rpm, initialized.
fn started(api: &Api, speed: f64) -> Fmu<'_> {
    Fmu::started(api, speed)
}

/// Steps `steps` of length `h` from `steps.start * h`, each returning fmi2OK.
fn run(f: &Fmu, steps: std::ops::Range<usize>, h: f64) {
    f.run(steps, h);
}

#[test]
fn exports_exactly_the_fmi2_cosimulation_functions() {
    let api = Api::load();
    assert_eq!(EXPORTED.len(), 34);
    unsafe {
        assert_eq!(CStr::from_ptr((api.get_version)()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr((api.get_types_platform)()).to_str().unwrap(),
            "default"
        );
    }
    // Nothing else is exported (when binutils' nm is available).
    let Ok(out) = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(library_path())
        .output()
    else {
        eprintln!("nm not available: export list not checked");
        return;
    };
    let text = String::from_utf8_lossy(&out.stdout);
    let mut names: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2))
        .filter(|n| !n.is_empty())
        .collect();
    names.sort();
    let mut want: Vec<&str> = EXPORTED.to_vec();
    want.sort();
    assert_eq!(names, want);
}

#[test]
fn runs_the_benchmark_through_the_c_api() {
    let api = Api::load();
    let f = started(&api, 3000.0);
    let h = 1e-4;
    run(&f, 0..100, h);
    let u = f.get1("hsg_panel_u");
    assert!(u.is_finite());
    assert_eq!(f.get1("op_speed"), 3000.0);
    assert_eq!(unsafe { (api.terminate)(f.c) }, OK);
}

/// Every state the test can reach, and how to get there.
#[derive(Debug, Clone, Copy, PartialEq)]
enum St {
    Instantiated,
    Init,
    StepComplete,
    Terminated,
}

fn reach(api: &Api, s: St) -> Fmu<'_> {
    let f = Fmu::new(api);
    if s != St::Instantiated {
        assert_eq!(f.setup(0.0), OK);
        assert_eq!(f.enter(), OK);
    }
    if matches!(s, St::StepComplete | St::Terminated) {
        assert_eq!(f.exit(), OK);
        assert_eq!(f.step(0.0, 1e-4), OK);
    }
    if s == St::Terminated {
        assert_eq!(unsafe { (api.terminate)(f.c) }, OK);
    }
    f
}

/// Call one function with valid arguments; returns its status.
fn call(f: &Fmu, name: &str) -> c_int {
    let api = f.api;
    let c = f.c;
    let speed = vr("op_speed");
    let u = vr("hsg_panel_u");
    let mut real = [0.0f64; 1];
    let mut int = [0 as c_int; 1];
    let mut st: *mut c_void = null_mut();
    let order = [1 as c_int];
    unsafe {
        match name {
            "fmi2SetDebugLogging" => (api.set_debug_logging)(c, 0, 0, null()),
            "fmi2SetupExperiment" => (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2EnterInitializationMode" => (api.enter_init)(c),
            "fmi2ExitInitializationMode" => (api.exit_init)(c),
            "fmi2Terminate" => (api.terminate)(c),
            "fmi2Reset" => (api.reset)(c),
            "fmi2GetReal" => (api.get_real)(c, &speed, 1, real.as_mut_ptr()),
            "fmi2GetInteger" => (api.get_integer)(c, &vr("gr_contact"), 1, int.as_mut_ptr()),
            "fmi2GetBoolean" => (api.get_boolean)(c, null(), 0, null_mut()),
            "fmi2GetString" => (api.get_string)(c, null(), 0, null_mut()),
            "fmi2SetReal" => (api.set_real)(c, &speed, 1, [3000.0].as_ptr()),
            "fmi2SetInteger" => (api.set_integer)(c, null(), 0, null()),
            "fmi2SetBoolean" => (api.set_boolean)(c, null(), 0, null()),
            "fmi2SetString" => (api.set_string)(c, null(), 0, null()),
            "fmi2GetFMUstate" => {
                let s = (api.get_fmu_state)(c, &mut st);
                if s == OK {
                    (api.free_fmu_state)(c, &mut st);
                }
                s
            }
            "fmi2SetFMUstate"
            | "fmi2SerializedFMUstateSize"
            | "fmi2SerializeFMUstate"
            | "fmi2FreeFMUstate" => {
                // a state taken in a state where that is legal is not available here: use a
                // null state, which is an error for every state-taking call except Free
                match name {
                    "fmi2SetFMUstate" => (api.set_fmu_state)(c, null_mut()),
                    "fmi2SerializedFMUstateSize" => {
                        let mut n = 0usize;
                        (api.serialized_size)(c, null_mut(), &mut n)
                    }
                    "fmi2SerializeFMUstate" => (api.serialize)(c, null_mut(), null_mut(), 0),
                    _ => (api.free_fmu_state)(c, &mut st),
                }
            }
            "fmi2DeSerializeFMUstate" => (api.deserialize)(c, null(), 0, &mut st),
            "fmi2GetDirectionalDerivative" => {
                (api.get_directional_derivative)(c, null(), 0, null(), 0, null(), null_mut())
            }
            "fmi2SetRealInputDerivatives" => {
                (api.set_input_derivatives)(c, &speed, 1, order.as_ptr(), [0.0].as_ptr())
            }
            "fmi2GetRealOutputDerivatives" => {
                (api.get_output_derivatives)(c, &u, 1, order.as_ptr(), real.as_mut_ptr())
            }
            "fmi2DoStep" => (api.do_step)(c, 1e-4, 1e-4, 0),
            "fmi2CancelStep" => (api.cancel_step)(c),
            "fmi2GetStatus" => (api.get_status)(c, 0, int.as_mut_ptr()),
            "fmi2GetRealStatus" => (api.get_real_status)(c, 2, real.as_mut_ptr()),
            "fmi2GetIntegerStatus" => (api.get_integer_status)(c, 0, int.as_mut_ptr()),
            "fmi2GetBooleanStatus" => (api.get_boolean_status)(c, 3, int.as_mut_ptr()),
            "fmi2GetStringStatus" => {
                let mut p: *const c_char = null();
                (api.get_string_status)(c, 1, &mut p)
            }
            other => panic!("no call for {other}"),
        }
    }
}

/// The allowed states of FMI 2.0.4 section 4.2.4 (Co-Simulation), written out independently
/// of the implementation's table: I = instantiated, N = initialization mode, C = step complete,
/// T = terminated.
const STANDARD: &[(&str, &str)] = &[
    ("fmi2SetDebugLogging", "INCT"),
    ("fmi2SetupExperiment", "I"),
    ("fmi2EnterInitializationMode", "I"),
    ("fmi2ExitInitializationMode", "N"),
    ("fmi2Terminate", "C"),
    ("fmi2Reset", "INCT"),
    ("fmi2GetReal", "NCT"),
    ("fmi2GetInteger", "NCT"),
    ("fmi2GetBoolean", "NCT"),
    ("fmi2GetString", "NCT"),
    ("fmi2SetReal", "INC"),
    ("fmi2SetInteger", "INC"),
    ("fmi2SetBoolean", "INC"),
    ("fmi2SetString", "INC"),
    ("fmi2GetFMUstate", "INCT"),
    ("fmi2SetFMUstate", "INCT"),
    ("fmi2FreeFMUstate", "INCT"),
    ("fmi2SerializedFMUstateSize", "INCT"),
    ("fmi2SerializeFMUstate", "INCT"),
    ("fmi2DeSerializeFMUstate", "INCT"),
    ("fmi2GetDirectionalDerivative", "NCT"),
    ("fmi2SetRealInputDerivatives", "INC"),
    ("fmi2GetRealOutputDerivatives", "CT"),
    ("fmi2DoStep", "C"),
    ("fmi2CancelStep", ""),
    ("fmi2GetStatus", "CT"),
    ("fmi2GetRealStatus", "CT"),
    ("fmi2GetIntegerStatus", "CT"),
    ("fmi2GetBooleanStatus", "CT"),
    ("fmi2GetStringStatus", "CT"),
];

/// Calls that fail for a reason other than the state even where they are legal (null FMU
/// state, not provided) and the status they then return.
fn legal_status(name: &str) -> &'static [c_int] {
    match name {
        "fmi2SetFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate"
        | "fmi2GetDirectionalDerivative" => &[ERROR],
        "fmi2GetIntegerStatus" | "fmi2GetStringStatus" => &[DISCARD],
        _ => &[OK],
    }
}

#[test]
fn illegal_call_matrix_every_function_in_every_state() {
    let api = Api::load();
    let states = [
        (St::Instantiated, 'I'),
        (St::Init, 'N'),
        (St::StepComplete, 'C'),
        (St::Terminated, 'T'),
    ];
    let mut checked = 0;
    for (name, allowed) in STANDARD {
        for (st, code) in states {
            let f = reach(&api, st);
            f.log.take();
            let s = call(&f, name);
            if allowed.contains(code) {
                assert!(
                    legal_status(name).contains(&s),
                    "{name} in {st:?}: status {s}, log {:?}",
                    f.log.take()
                );
                if s == OK {
                    assert!(
                        !f.log.any(|m| m.status >= ERROR),
                        "{name} in {st:?} logged an error"
                    );
                }
            } else {
                assert_eq!(s, ERROR, "{name} must be refused in {st:?}");
                let log = f.log.take();
                assert!(
                    log.iter().any(|m| m.text.starts_with(name)
                        && m.text.contains("not allowed in state")
                        && m.category == "logStatusError"
                        && m.status == ERROR),
                    "{name} in {st:?}: no message naming the call and the state: {log:?}"
                );
                // The instance stays usable: a call legal in this state still works.
                let probe = match st {
                    St::Instantiated => call(&f, "fmi2SetReal"),
                    St::Init | St::StepComplete | St::Terminated => call(&f, "fmi2GetReal"),
                };
                assert_eq!(probe, OK, "{name} in {st:?} left the instance unusable");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, STANDARD.len() * 4);
    // FreeInstance in every state.
    for (st, _) in states {
        drop(reach(&api, st));
    }
}

#[test]
fn null_pointers_are_refused() {
    let api = Api::load();
    unsafe {
        // null instance
        assert_eq!((api.do_step)(null_mut(), 0.0, 1e-3, 0), ERROR);
        assert_eq!((api.get_real)(null_mut(), null(), 0, null_mut()), ERROR);
        assert_eq!((api.enter_init)(null_mut()), ERROR);
        (api.free_instance)(null_mut());
        // instantiate with null arguments
        let guid = CString::new(benchmark_guid()).unwrap();
        assert!((api.instantiate)(c"x".as_ptr(), 1, guid.as_ptr(), null(), null(), 0, 0).is_null());
        let log = Box::<Collector>::default();
        let cb = Callbacks {
            logger: Some(logger()),
            allocate: None,
            free: None,
            step_finished: None,
            env: &*log as *const Collector as *mut c_void,
        };
        assert!((api.instantiate)(null(), 1, guid.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(log.any(|m| m.text.contains("instanceName")));
        assert!((api.instantiate)(c"x".as_ptr(), 1, null(), null(), &cb, 0, 0).is_null());
        assert!(log.any(|m| m.text.contains("fmuGUID is null")));
        assert!((api.instantiate)(c"x".as_ptr(), 0, guid.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(log.any(|m| m.text.contains("Co-Simulation")));
        // a null logger is tolerated
        let quiet = Callbacks {
            logger: None,
            allocate: None,
            free: None,
            step_finished: None,
            env: null_mut(),
        };
        let c = (api.instantiate)(c"q".as_ptr(), 1, guid.as_ptr(), null(), &quiet, 0, 1);
        assert!(!c.is_null());
        assert_eq!((api.get_real)(c, null(), 1, null_mut()), ERROR);
        (api.free_instance)(c);
    }
    let f = Fmu::new(&api);
    f.init();
    let speed = vr("op_speed");
    let mut v = [0.0];
    unsafe {
        assert_eq!((api.get_real)(f.c, null(), 1, v.as_mut_ptr()), ERROR);
        assert_eq!((api.get_real)(f.c, &speed, 1, null_mut()), ERROR);
        assert_eq!((api.set_real)(f.c, &speed, 1, null()), ERROR);
        assert_eq!((api.get_integer)(f.c, null(), 2, null_mut()), ERROR);
        assert_eq!((api.get_fmu_state)(f.c, null_mut()), ERROR);
        assert_eq!((api.free_fmu_state)(f.c, null_mut()), ERROR);
        assert_eq!((api.set_fmu_state)(f.c, null_mut()), ERROR);
        let mut bogus = 0x1234usize as *mut c_void;
        assert_eq!((api.set_fmu_state)(f.c, bogus), ERROR);
        assert_eq!((api.free_fmu_state)(f.c, &mut bogus), ERROR);
        assert_eq!((api.get_status)(f.c, 0, null_mut()), ERROR);
        assert_eq!((api.get_real_status)(f.c, 2, null_mut()), ERROR);
        assert_eq!((api.set_debug_logging)(f.c, 1, 2, null()), ERROR);
        assert_eq!(
            (api.set_input_derivatives)(f.c, &speed, 1, null(), [1.0].as_ptr()),
            ERROR
        );
    }
    let log = f.log.take();
    assert!(
        log.iter()
            .any(|m| m.text == "fmi2GetReal: vr[] is a null pointer"),
        "{log:?}"
    );
    // still usable
    assert_eq!(f.step(0.0, 1e-4), OK);
}

#[test]
fn bad_values_unknown_references_and_fixed_parameters() {
    let api = Api::load();
    let f = Fmu::new(&api);
    // parameters and inputs before fmi2SetupExperiment (the compliance checker does this)
    assert_eq!(f.set1("hsg_k4", 1.5e8), OK);
    assert_eq!(f.set1("op_speed", 2000.0), OK);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(f.set1("op_speed", bad), ERROR);
        assert_eq!(f.set1("gr_backlash", bad), ERROR);
    }
    assert!(f
        .log
        .any(|m| m.text.contains("op_speed") && m.text.contains("not finite")));
    // a partly invalid set writes nothing
    assert_eq!(
        f.set(&[vr("op_speed"), vr("op_mesh_load")], &[2500.0, f64::NAN]),
        ERROR
    );
    f.init();
    assert_eq!(f.get1("op_speed"), 2000.0);
    // unknown value references
    assert_eq!(f.get(&[999_999]).0, ERROR);
    assert_eq!(f.get(&[0]).0, ERROR);
    assert!(f
        .log
        .any(|m| m.text.contains("unknown value reference 999999")));
    assert_eq!(f.set(&[999_999], &[1.0]), ERROR);
    // wrong type
    assert_eq!(f.get(&[vr("gr_contact")]).0, ERROR);
    assert_eq!(f.get_int(&[vr("op_speed")]).0, ERROR);
    assert!(f.log.any(|m| m.text.contains("is Integer, not Real")));
    // Boolean and String: this FMU has none
    unsafe {
        let mut b = [0 as c_int];
        assert_eq!(
            (api.get_boolean)(f.c, &vr("op_speed"), 1, b.as_mut_ptr()),
            ERROR
        );
        let s = [c"x".as_ptr()];
        assert_eq!((api.set_string)(f.c, &vr("op_speed"), 1, s.as_ptr()), ERROR);
    }
    // fixed parameters after initialization, outputs never
    f.log.take();
    assert_eq!(f.set1("hsg_k4", 1.6e8), ERROR);
    assert!(f
        .log
        .any(|m| m.text.contains("hsg_k4") && m.text.contains("fixed parameter")));
    assert_eq!(f.get1("hsg_k4"), 1.5e8);
    assert_eq!(f.set1("hsg_panel_u", 1.0), ERROR);
    let sm = vr("sol_method");
    assert_eq!(
        unsafe { (api.set_integer)(f.c, &sm, 1, [1].as_ptr()) },
        ERROR
    );
    // inputs can still be changed
    assert_eq!(f.set1("op_speed", 3000.0), OK);
    assert_eq!(f.step(0.0, 1e-4), OK);
    // bad step arguments
    for (t, h) in [
        (1e-4, 0.0),
        (1e-4, -1e-4),
        (1e-4, f64::NAN),
        (f64::NAN, 1e-4),
        (1e-4, f64::INFINITY),
    ] {
        assert_eq!(f.step(t, h), ERROR, "step({t}, {h})");
    }
    assert_eq!(f.step(1e-4, 1e-4), OK);
}

#[test]
fn invalid_parameters_are_reported_at_initialization_and_can_be_fixed() {
    let api = Api::load();
    let f = Fmu::new(&api);
    assert_eq!(f.set1("gr_pinion_mass", -1.0), OK);
    assert_eq!(f.setup(0.0), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), ERROR);
    assert!(
        f.log
            .any(|m| m.text.contains("fmi2ExitInitializationMode") && m.text.contains("mass")),
        "{:?}",
        f.log.take()
    );
    assert_eq!(f.set1("gr_pinion_mass", 1.8), OK);
    assert_eq!(f.exit(), OK);
    let sm = vr("sol_method");
    let f2 = Fmu::new(&api);
    assert_eq!(
        unsafe { (api.set_integer)(f2.c, &sm, 1, [7].as_ptr()) },
        ERROR
    );
    assert_eq!(unsafe { (api.set_integer)(f2.c, &sm, 1, [1].as_ptr()) }, OK);
    assert_eq!(f2.get_int(&[sm]).0, ERROR); // not readable before initialization mode
    assert_eq!(f2.set1("sol_rtol", 0.0), ERROR);
}

#[test]
fn guid_mismatch_is_refused_with_a_message() {
    let api = Api::load();
    let err = Fmu::with(&api, "g", "{00000000-0000-0000-0000-000000000000}", None)
        .err()
        .expect("refused");
    assert!(
        err.iter()
            .any(|m| m.text.contains("GUID mismatch") && m.status == ERROR),
        "{err:?}"
    );
    // braces and case do not matter
    let g = benchmark_guid()
        .trim_matches(|c| c == '{' || c == '}')
        .to_ascii_uppercase();
    assert!(Fmu::with(&api, "g", &g, None).is_ok());
}

#[test]
fn logging_categories_format_environment_and_instance_name() {
    let api = Api::load();
    let f = Fmu::with(&api, &String::from("my instance"), &benchmark_guid(), None).unwrap();
    // the name passed to fmi2Instantiate was a temporary: the FMU keeps a copy
    unsafe {
        let cats = [c"logCalls".as_ptr()];
        assert_eq!((api.set_debug_logging)(f.c, 1, 1, cats.as_ptr()), OK);
        let bad = [c"logNonsense".as_ptr()];
        assert_eq!((api.set_debug_logging)(f.c, 1, 1, bad.as_ptr()), ERROR);
    }
    f.init();
    let log = f.log.take();
    assert!(log
        .iter()
        .any(|m| m.category == "logCalls" && m.text == "fmi2ExitInitializationMode() -> fmi2OK"));
    assert!(log
        .iter()
        .any(|m| m.text.contains("unknown log category \"logNonsense\"")));
    for m in &log {
        assert_eq!(m.instance, "my instance");
        assert_eq!(m.format, "%s");
        assert!(
            gearbox_nvh_fmu::description::LOG_CATEGORIES
                .iter()
                .any(|c| c.0 == m.category),
            "{m:?}"
        );
    }
    // switched off: calls are no longer logged, errors still are
    unsafe { assert_eq!((api.set_debug_logging)(f.c, 0, 0, null()), OK) };
    f.log.take();
    assert_eq!(f.step(0.0, 1e-4), OK);
    assert_eq!(f.step(5.0, 1e-4), ERROR);
    let log = f.log.take();
    assert_eq!(log.len(), 1, "{log:?}");
    assert!(log[0].text.contains("does not match the FMU time"));
    // messages with % and # are passed through "%s" unchanged
    assert_eq!(f.get(&[4_000_000]).0, ERROR);
}

#[test]
fn fmu_state_get_set_serialize_deserialize() {
    let api = Api::load();
    let f = Fmu::new(&api);
    f.init();
    let h = 1e-4;
    run(&f, 0..10, h);
    let mut st: *mut c_void = null_mut();
    unsafe { assert_eq!((api.get_fmu_state)(f.c, &mut st), OK) };
    let saved = f.save();
    run(&f, 10..30, h);
    let reference = f.outputs();
    // set state: continue from step 10 again
    unsafe { assert_eq!((api.set_fmu_state)(f.c, st), OK) };
    assert_eq!(f.step(30.0 * h, h), ERROR); // time is back at 10 h
    run(&f, 10..30, h);
    assert_eq!(bits(&f.outputs()), bits(&reference));
    // overwrite an existing state in place, then free it
    unsafe {
        assert_eq!((api.get_fmu_state)(f.c, &mut st), OK);
        assert_eq!((api.free_fmu_state)(f.c, &mut st), OK);
        assert!(st.is_null());
    }
    // deserialize into a fresh instance
    let g = Fmu::new(&api);
    assert_eq!(g.load_state(&saved), OK);
    run(&g, 10..30, h);
    assert_eq!(bits(&g.outputs()), bits(&reference));
    // corrupted or foreign bytes are refused
    let mut bad = saved.clone();
    bad[0] ^= 0xff;
    assert_eq!(g.load_state(&bad), ERROR);
    assert_eq!(g.load_state(&saved[..saved.len() - 3]), ERROR);
    assert!(g
        .log
        .any(|m| m.text.contains("serialized FMU state rejected")));
    // a too-small buffer
    unsafe {
        let mut s2: *mut c_void = null_mut();
        assert_eq!((api.get_fmu_state)(g.c, &mut s2), OK);
        let mut buf = [0 as c_char; 4];
        assert_eq!((api.serialize)(g.c, s2, buf.as_mut_ptr(), 4), ERROR);
        (api.free_fmu_state)(g.c, &mut s2);
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

const CHILD_ENV: &str = "GNVH_FMI_CHILD_STATE";

/// The second half of `state_restored_in_another_process_continues_bit_identically`: runs only
/// when the parent sets the environment variable.
#[test]
fn child_process_continues_a_serialized_state() {
    let Some(path) = std::env::var_os(CHILD_ENV) else {
        return;
    };
    let bytes = std::fs::read(&path).unwrap();
    let api = Api::load();
    let g = Fmu::new(&api);
    assert_eq!(g.load_state(&bytes), OK);
    let h = 1e-4;
    run(&g, 10..40, h);
    let out: Vec<String> = bits(&g.outputs()).iter().map(|b| b.to_string()).collect();
    std::fs::write(format!("{}.out", path.to_string_lossy()), out.join(",")).unwrap();
}

#[test]
fn state_restored_in_another_process_continues_bit_identically() {
    let api = Api::load();
    let f = started(&api, 2500.0);
    let h = 1e-4;
    run(&f, 0..10, h);
    let dir = std::env::temp_dir().join(format!("gnvh-state-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.bin");
    std::fs::write(&path, f.save()).unwrap();
    run(&f, 10..40, h);
    let want: Vec<String> = bits(&f.outputs()).iter().map(|b| b.to_string()).collect();
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "child_process_continues_a_serialized_state",
            "--nocapture",
        ])
        .env(CHILD_ENV, &path)
        .status()
        .unwrap();
    assert!(status.success());
    let got = std::fs::read_to_string(dir.join("state.bin.out")).unwrap();
    assert_eq!(got, want.join(","));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reset_returns_to_the_defaults() {
    let api = Api::load();
    let f = Fmu::new(&api);
    assert_eq!(f.set1("hsg_k4", 1.7e8), OK);
    assert_eq!(f.set1("op_speed", 1234.0), OK);
    f.init();
    assert_eq!(f.step(0.0, 1e-3), OK);
    let fresh = Fmu::new(&api);
    fresh.init();
    assert_eq!(fresh.step(0.0, 1e-3), OK);
    let want = fresh.outputs();
    assert_eq!(unsafe { (api.reset)(f.c) }, OK);
    assert_eq!(f.get(&[vr("op_speed")]).0, ERROR); // Instantiated: not readable
    f.init();
    assert_eq!(f.get1("hsg_k4"), 1.5e8);
    assert_eq!(f.get1("op_speed"), 3000.0);
    assert_eq!(f.step(0.0, 1e-3), OK);
    assert_eq!(bits(&f.outputs()), bits(&want));
}

fn percent(s: &str) -> String {
    s.replace('%', "%25").replace(' ', "%20")
}

#[test]
fn resource_location_uri_forms() {
    let api = Api::load();
    let root = std::env::temp_dir().join(format!("gnvh fmu {} dir", std::process::id()));
    let res = root.join("resources");
    std::fs::create_dir_all(&res).unwrap();
    std::fs::write(res.join("model.json"), gearbox_nvh::model::BENCHMARK_JSON).unwrap();
    let p = res.to_str().unwrap().to_string();
    let guid = benchmark_guid();
    for loc in [
        format!("file://{}", percent(&p)),
        format!("file:{}", percent(&p)),
        format!("file://localhost{}", percent(&p)),
        format!("file://{}/", percent(&p)),
        format!("file://{p}"),
        String::new(),
    ] {
        let f = Fmu::with(&api, "r", &guid, Some(&loc)).unwrap_or_else(|e| panic!("{loc}: {e:?}"));
        f.init();
        assert_eq!(f.step(0.0, 1e-4), OK);
    }
    // a different model in the resources has a different GUID
    let m = gearbox_nvh::model::Model::benchmark()
        .with_parameter("hsg_k4", 1.6e8)
        .unwrap();
    let text = serde_json::to_string_pretty(m.spec()).unwrap();
    let res2 = root.join("other").join("resources");
    std::fs::create_dir_all(&res2).unwrap();
    std::fs::write(res2.join("model.json"), text).unwrap();
    let loc = format!("file://{}", percent(res2.to_str().unwrap()));
    let err = Fmu::with(&api, "r", &guid, Some(&loc))
        .err()
        .expect("GUID differs");
    assert!(err.iter().any(|m| m.text.contains("GUID mismatch")));
    let g2 = gearbox_nvh_fmu::description::guid(&m, &gearbox_nvh_fmu::VariableTable::new(&m));
    let f = Fmu::with(&api, "r", &g2, Some(&loc)).unwrap();
    f.init();
    assert_eq!(f.get1("hsg_k4"), 1.6e8);
    // missing resources and foreign URIs
    let err = Fmu::with(&api, "r", &guid, Some("file:///nonexistent/resources"))
        .err()
        .unwrap();
    assert!(err.iter().any(|m| m.text.contains("cannot load the model")));
    assert!(Fmu::with(&api, "r", &guid, Some("http://example.com/resources")).is_err());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn communication_steps_from_1e_7_s_to_the_whole_run_with_resynchronisation() {
    let api = Api::load();
    // tiny steps
    let f = Fmu::new(&api);
    f.init();
    let h = 1e-7;
    run(&f, 0..1000, h);
    // accumulated master time (t += h) drifts from n*h: accepted and re-synchronised
    let g = Fmu::new(&api);
    g.init();
    let mut t = 0.0;
    let h = 0.1 / 3.0 * 1e-3;
    for _ in 0..3000 {
        assert_eq!(g.step(t, h), OK);
        t += h;
    }
    // the whole run in one step, and variable steps
    let w = Fmu::new(&api);
    assert_eq!(
        unsafe { (api.setup_experiment)(w.c, 1, 1e-6, 0.0, 1, 0.2) },
        OK
    );
    assert_eq!(w.enter(), OK);
    assert_eq!(w.exit(), OK);
    assert_eq!(w.step(0.0, 0.1), OK);
    assert_eq!(w.step(0.1, 0.05), OK);
    assert_eq!(w.step(0.15, 0.05), OK);
    assert_eq!(w.step(0.2, 0.05), ERROR); // beyond the stop time
    assert!(w.log.any(|m| m.text.contains("stopTime")));
    assert_eq!(w.get1("sol_rtol"), 1e-6);
    // a communication point far from the FMU time is refused
    assert_eq!(w.step(0.1, 0.05), ERROR);
    // status functions
    let mut t_last = 0.0;
    let mut b: c_int = 7;
    let mut s: c_int = 7;
    unsafe {
        assert_eq!((api.get_real_status)(w.c, 2, &mut t_last), OK);
        assert_eq!((api.get_boolean_status)(w.c, 3, &mut b), OK);
        assert_eq!((api.get_status)(w.c, 0, &mut s), OK);
    }
    assert!((t_last - 0.2).abs() < 1e-12);
    assert_eq!((b, s), (0, OK));
}

#[test]
fn input_and_output_derivatives() {
    let api = Api::load();
    let f = Fmu::new(&api);
    let speed = vr("op_speed");
    unsafe {
        assert_eq!(
            (api.set_input_derivatives)(f.c, &speed, 1, [1].as_ptr(), [100.0].as_ptr()),
            OK
        );
        assert_eq!(
            (api.set_input_derivatives)(f.c, &speed, 1, [3].as_ptr(), [1.0].as_ptr()),
            ERROR
        );
        let u = vr("hsg_panel_u");
        assert_eq!(
            (api.set_input_derivatives)(f.c, &u, 1, [1].as_ptr(), [1.0].as_ptr()),
            ERROR
        );
    }
    f.init();
    assert_eq!(f.step(0.0, 1e-4), OK);
    assert_eq!(f.step(1e-4, 1e-4), OK);
    let vrs = [vr("hsg_panel_u"), vr("hsg_panel_v"), vr("ac_p")];
    let mut d = [f64::NAN; 3];
    unsafe {
        assert_eq!(
            (api.get_output_derivatives)(f.c, vrs.as_ptr(), 3, [1, 1, 1].as_ptr(), d.as_mut_ptr()),
            OK
        );
        let mut d2 = [0.0];
        assert_eq!(
            (api.get_output_derivatives)(f.c, vrs.as_ptr(), 1, [2].as_ptr(), d2.as_mut_ptr()),
            ERROR
        );
        assert_eq!(
            (api.get_output_derivatives)(f.c, &speed, 1, [1].as_ptr(), d2.as_mut_ptr()),
            ERROR
        );
    }
    assert_eq!(d[0].to_bits(), f.get1("hsg_panel_v").to_bits());
    assert_eq!(d[1].to_bits(), f.get1("hsg_panel_a").to_bits());
    assert!(d[2].is_finite());
}

#[test]
fn omsimulator_habits_parameters_in_initialization_mode_state_every_step_input_derivatives() {
    let api = Api::load();
    // reference: plain stepping with a ramped speed given as value + derivative per step
    let run = |save_restore: bool| {
        let f = Fmu::new(&api);
        assert_eq!(f.setup(0.0), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.set1("hsg_k4", 1.5e8), OK); // parameters only in initialization mode
        assert_eq!(f.exit(), OK);
        let h = 1e-4;
        let speed = vr("op_speed");
        let mut out = Vec::new();
        for n in 0..50 {
            let t = n as f64 * h;
            assert_eq!(f.set1("op_speed", 3000.0 + 1e4 * t), OK);
            unsafe {
                assert_eq!(
                    (api.set_input_derivatives)(f.c, &speed, 1, [1].as_ptr(), [1e4].as_ptr()),
                    OK
                );
            }
            if save_restore {
                // adaptive masters save the state, try a step, restore and redo it
                let mut st: *mut c_void = null_mut();
                unsafe { assert_eq!((api.get_fmu_state)(f.c, &mut st), OK) };
                assert_eq!(f.step(t, h), OK);
                unsafe {
                    assert_eq!((api.set_fmu_state)(f.c, st), OK);
                    assert_eq!((api.free_fmu_state)(f.c, &mut st), OK);
                }
            }
            assert_eq!(f.step(t, h), OK);
            out.push(bits(&f.outputs()));
        }
        out
    };
    assert_eq!(run(true), run(false));
}

#[test]
fn solver_failure_in_do_step_returns_discard_with_last_successful_time() {
    let api = Api::load();
    let f = Fmu::new(&api);
    // tolerances no step can meet: the solver stops with a step-size underflow
    assert_eq!(f.set1("sol_rtol", 1e-300), OK);
    assert_eq!(f.set1("sol_atol", 1e-300), OK);
    f.init();
    let s = f.step(0.0, 1e-3);
    assert_eq!(s, DISCARD, "{:?}", f.log.take());
    let mut t_last = f64::NAN;
    let mut terminated: c_int = 0;
    unsafe {
        assert_eq!((api.get_real_status)(f.c, 2, &mut t_last), OK);
        assert_eq!((api.get_boolean_status)(f.c, 3, &mut terminated), OK);
    }
    assert!((0.0..1e-3).contains(&t_last), "{t_last}");
    assert_eq!(terminated, 1);
    assert_eq!(f.step(t_last, 1e-3), ERROR); // StepFailed: no further steps
    assert!(f.get1("hsg_panel_u").is_finite());
    assert_eq!(unsafe { (api.terminate)(f.c) }, OK);
}

/// `sol_method = 2` (exponential) through the C API: the same panel response as the library's
/// DOP853 to 1e-8 of its amplitude, and a clear refusal when a parameter makes the model
/// nonlinear (the instance stays usable once the method is changed back).
#[test]
fn exponential_method_runs_linear_models_and_refuses_backlash() {
    use gearbox_nvh::transient::{Simulator, SolverOptions};
    let api = Api::load();
    let sm = vr("sol_method");
    let f = Fmu::new(&api);
    assert_eq!(unsafe { (api.set_integer)(f.c, &sm, 1, [2].as_ptr()) }, OK);
    assert_eq!(f.set1("sol_max_step", 1e-4), OK);
    f.init();
    assert_eq!(f.get_int(&[sm]), (OK, vec![2]));
    let model = gearbox_nvh::model::Model::benchmark();
    let mut lib = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let panel = Simulator::output_specs(&model)
        .iter()
        .position(|v| v.name == "hsg_panel_u")
        .unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..500 {
        let t = k as f64 * 1e-4;
        assert_eq!(f.step(t, 1e-4), OK);
        lib.advance_to(t + 1e-4).unwrap();
        worst = worst.max((f.get1("hsg_panel_u") - lib.outputs()[panel]).abs());
    }
    assert!(worst < 1e-8 * 1.3914e-7, "worst difference {worst:e} m");

    let g = Fmu::new(&api);
    assert_eq!(unsafe { (api.set_integer)(g.c, &sm, 1, [2].as_ptr()) }, OK);
    assert_eq!(g.set1("gr_backlash", 1e-5), OK);
    assert_eq!(g.setup(0.0), OK);
    assert_eq!(g.enter(), OK);
    assert_eq!(g.exit(), ERROR);
    assert!(
        g.log
            .any(|m| m.text.contains("exponential method") && m.text.contains("backlash")),
        "{:?}",
        g.log.take()
    );
    assert_eq!(unsafe { (api.set_integer)(g.c, &sm, 1, [0].as_ptr()) }, OK);
    assert_eq!(g.exit(), OK);
    assert_eq!(g.step(0.0, 1e-4), OK);
}

/// A mesh load set in initialization mode defines the static start state, as the same load
/// in the model file does for the library.
#[test]
fn initialization_mode_inputs_define_the_static_start_state() {
    use gearbox_nvh::transient::{Simulator, SolverOptions};
    let api = Api::load();
    let f = Fmu::new(&api);
    assert_eq!(f.setup(0.0), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.set1("op_mesh_load", 2000.0), OK);
    assert_eq!(f.exit(), OK);
    let model = gearbox_nvh::model::Model::benchmark();
    let mut spec = model.spec().clone();
    spec.operating.mesh_load = 2000.0;
    let loaded = gearbox_nvh::model::Model::new(spec, "loaded").unwrap();
    let mut lib = Simulator::new(&loaded, &SolverOptions::default()).unwrap();
    let names: Vec<String> = Simulator::output_specs(&loaded)
        .iter()
        .map(|v| v.name.clone())
        .collect();
    let ix = |n: &str| names.iter().position(|m| m == n).unwrap();
    let dte = lib.outputs()[ix("gr_dte")];
    assert!(dte.abs() > 1e-7, "a static deflection: {dte:e}");
    for k in 0..=20 {
        if k > 0 {
            let t = (k - 1) as f64 * 1e-4;
            assert_eq!(f.step(t, 1e-4), OK);
            lib.advance_to(t + 1e-4).unwrap();
        }
        for n in [
            "gr_dte",
            "hsg_panel_u",
            "gr_mesh_force",
            "sol_energy_residual",
        ] {
            let (a, b) = (f.get1(n), lib.outputs()[ix(n)]);
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1e-12),
                "{n} at step {k}: {a:e} vs {b:e}"
            );
        }
    }
}
