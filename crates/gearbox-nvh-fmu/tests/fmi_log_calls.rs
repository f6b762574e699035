//! The logCalls category through the C API: every call is logged once, after it ran, with its
//! arguments (value references and values of get/set calls, the communication point and step
//! of fmi2DoStep, the experiment of fmi2SetupExperiment, the sizes of the state calls) and the
//! status it returns; with the category off nothing is logged.
#![allow(unsafe_code)]

use fmi_common::*;
use std::ffi::{c_char, c_int, c_void};
use std::ptr::null_mut;
use test_support::fmi as fmi_common;

/// The logCalls messages logged since the last take.
fn calls(f: &Fmu) -> Vec<String> {
    f.log
        .take()
        .into_iter()
        .filter(|m| m.category == "logCalls")
        .map(|m| m.text)
        .collect()
}

fn log_calls_on(f: &Fmu) {
    let cats = [c"logCalls".as_ptr()];
    assert_eq!(
        unsafe { (f.api.set_debug_logging)(f.c, 1, 1, cats.as_ptr()) },
        OK
    );
    f.log.take();
}

#[test]
fn setup_set_and_step_calls_show_their_arguments() {
    let api = Api::load();
    let f = Fmu::new(&api);
    log_calls_on(&f);
    let (speed, method, file) = (vr("op_speed"), vr("sol_method"), vr("gr_excitation_file"));
    unsafe {
        assert_eq!((api.setup_experiment)(f.c, 1, 1e-6, 0.0, 1, 0.5), OK);
        assert_eq!(f.set(&[speed], &[3000.0]), OK);
        assert_eq!((api.set_integer)(f.c, &method, 1, &0), OK);
        let empty = [c"".as_ptr()];
        assert_eq!((api.set_string)(f.c, &file, 1, empty.as_ptr()), OK);
        assert_eq!(
            (api.set_boolean)(f.c, std::ptr::null(), 0, std::ptr::null()),
            OK
        );
    }
    assert_eq!(
        calls(&f),
        [
            "fmi2SetupExperiment(toleranceDefined=1, tolerance=1e-6, startTime=0.0, stopTimeDefined=1, stopTime=0.5) -> fmi2OK".to_string(),
            format!("fmi2SetReal(nvr=1, vr=[{speed}], value=[3000.0]) -> fmi2OK"),
            format!("fmi2SetInteger(nvr=1, vr=[{method}], value=[0]) -> fmi2OK"),
            format!("fmi2SetString(nvr=1, vr=[{file}], value=[\"\"]) -> fmi2OK"),
            "fmi2SetBoolean(nvr=0, vr=[], value=[]) -> fmi2OK".to_string(),
        ]
    );
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), OK);
    assert_eq!(
        calls(&f),
        [
            "fmi2EnterInitializationMode() -> fmi2OK",
            "fmi2ExitInitializationMode() -> fmi2OK"
        ]
    );
    assert_eq!(unsafe { (api.do_step)(f.c, 0.0, 1e-4, 1) }, OK);
    assert_eq!(
        calls(&f),
        ["fmi2DoStep(currentCommunicationPoint=0.0, communicationStepSize=0.0001, noSetFMUStatePriorToCurrentPoint=1) -> fmi2OK"]
    );
    // a refused step names its arguments and the error status
    assert_eq!(unsafe { (api.do_step)(f.c, 0.5, -1.0, 0) }, ERROR);
    assert_eq!(
        calls(&f),
        ["fmi2DoStep(currentCommunicationPoint=0.5, communicationStepSize=-1.0, noSetFMUStatePriorToCurrentPoint=0) -> fmi2Error"]
    );
}

#[test]
fn get_calls_show_the_values_they_returned() {
    let api = Api::load();
    let f = Fmu::new(&api);
    assert_eq!(f.set1("op_speed", 2500.0), OK);
    f.init();
    assert_eq!(f.step(0.0, 1e-4), OK);
    log_calls_on(&f);
    let vrs = [vr("op_speed"), vr("hsg_panel_u")];
    let (s, v) = f.get(&vrs);
    assert_eq!(s, OK);
    let contact = vr("gr_contact");
    let (s, c) = f.get_int(&[contact]);
    assert_eq!(s, OK);
    let file = vr("gr_excitation_file");
    let mut text: *const c_char = std::ptr::null();
    assert_eq!(unsafe { (api.get_string)(f.c, &file, 1, &mut text) }, OK);
    let mut t = 0.0;
    assert_eq!(unsafe { (api.get_real_status)(f.c, 2, &mut t) }, OK);
    assert_eq!(
        calls(&f),
        [
            format!(
                "fmi2GetReal(nvr=2, vr=[{}, {}], value=[2500.0, {:?}]) -> fmi2OK",
                vrs[0], vrs[1], v[1]
            ),
            format!(
                "fmi2GetInteger(nvr=1, vr=[{contact}], value=[{}]) -> fmi2OK",
                c[0]
            ),
            format!("fmi2GetString(nvr=1, vr=[{file}], value=[\"\"]) -> fmi2OK"),
            format!("fmi2GetRealStatus(s=2, value=[{t:?}]) -> fmi2OK"),
        ]
    );
    // a failed get shows what was asked for and that nothing was written
    let (s, _) = f.get(&[999_999]);
    assert_eq!(s, ERROR);
    assert_eq!(
        calls(&f),
        ["fmi2GetReal(nvr=1, vr=[999999], value=-) -> fmi2Error"]
    );
}

#[test]
fn state_calls_show_handles_and_sizes() {
    let api = Api::load();
    let f = Fmu::new(&api);
    f.init();
    log_calls_on(&f);
    unsafe {
        let mut st: *mut c_void = null_mut();
        assert_eq!((api.get_fmu_state)(f.c, &mut st), OK);
        let mut n = 0usize;
        assert_eq!((api.serialized_size)(f.c, st, &mut n), OK);
        let mut buf = vec![0u8; n];
        let p = buf.as_mut_ptr() as *mut c_char;
        assert_eq!((api.serialize)(f.c, st, p, n), OK);
        let mut back: *mut c_void = null_mut();
        assert_eq!((api.deserialize)(f.c, p, n, &mut back), OK);
        assert_eq!((api.set_fmu_state)(f.c, back), OK);
        let (st0, back0) = (st, back);
        assert_eq!((api.free_fmu_state)(f.c, &mut st), OK);
        assert_eq!((api.free_fmu_state)(f.c, &mut back), OK);
        // a buffer that is too small: refused, the sizes say why
        assert_eq!((api.serialize)(f.c, back0, p, 3), ERROR);
        assert_eq!(
            calls(&f),
            [
                format!("fmi2GetFMUstate(FMUstate=[{st0:?}]) -> fmi2OK"),
                format!("fmi2SerializedFMUstateSize(FMUstate={st0:?}, size=[{n}]) -> fmi2OK"),
                format!("fmi2SerializeFMUstate(FMUstate={st0:?}, serializedState={p:?}, size={n}) -> fmi2OK"),
                format!("fmi2DeSerializeFMUstate(serializedState={p:?}, size={n}, FMUstate=[{back0:?}]) -> fmi2OK"),
                format!("fmi2SetFMUstate(FMUstate={back0:?}) -> fmi2OK"),
                format!("fmi2FreeFMUstate(FMUstate=[{st0:?}]) -> fmi2OK"),
                format!("fmi2FreeFMUstate(FMUstate=[{back0:?}]) -> fmi2OK"),
                format!("fmi2SerializeFMUstate(FMUstate={back0:?}, serializedState={p:?}, size=3) -> fmi2Error"),
            ]
        );
    }
}

#[test]
fn input_derivatives_and_instantiation_with_logging_on() {
    let api = Api::load();
    let log = Box::<Collector>::default();
    let cb = Callbacks {
        logger: Some(logger()),
        allocate: None,
        free: None,
        step_finished: None,
        env: &*log as *const Collector as *mut c_void,
    };
    let guid = std::ffi::CString::new(benchmark_guid()).unwrap();
    let c = unsafe {
        (api.instantiate)(
            c"logged".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            1,
        )
    };
    assert!(!c.is_null());
    let first: Vec<String> = log.take().into_iter().map(|m| m.text).collect();
    assert_eq!(
        first,
        [format!(
            "fmi2Instantiate(instanceName=\"logged\", fmuType=1, fmuGUID={:?}, fmuResourceLocation=NULL, loggingOn=1) -> fmi2OK",
            benchmark_guid()
        )]
    );
    let speed = vr("op_speed");
    let order: c_int = 1;
    unsafe {
        assert_eq!(
            (api.set_input_derivatives)(c, &speed, 1, &order, &250.0),
            OK
        );
        assert_eq!((api.reset)(c), OK);
        (api.free_instance)(c);
    }
    let texts: Vec<String> = log.take().into_iter().map(|m| m.text).collect();
    assert_eq!(
        texts,
        [
            format!("fmi2SetRealInputDerivatives(nvr=1, vr=[{speed}], order=[1], value=[250.0]) -> fmi2OK"),
            "fmi2Reset() -> fmi2OK".to_string(),
            "fmi2FreeInstance() -> fmi2OK".to_string(),
        ]
    );
}

#[test]
fn with_the_category_off_no_call_is_logged() {
    let api = Api::load();
    let f = Fmu::new(&api);
    f.init();
    assert_eq!(f.step(0.0, 1e-4), OK);
    let _ = f.get(&[vr("hsg_panel_u")]);
    let _ = f.save();
    let msgs = f.log.take();
    assert!(msgs.is_empty(), "{msgs:?}");
    // and logAll switches it on with the rest
    let all = [c"logAll".as_ptr()];
    assert_eq!(
        unsafe { (api.set_debug_logging)(f.c, 1, 1, all.as_ptr()) },
        OK
    );
    assert_eq!(f.step(1e-4, 1e-4), OK);
    let texts: Vec<String> = calls(&f);
    assert!(
        texts
            .iter()
            .any(|t| t.starts_with("fmi2DoStep(currentCommunicationPoint=0.0001")),
        "{texts:?}"
    );
}
