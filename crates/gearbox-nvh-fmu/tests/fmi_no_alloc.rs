//! fmi2DoStep and the getters/setters of a running simulation allocate nothing (counting
//! global allocator; the exported functions are called in-process from the rlib). Only the
//! test's own thread is counted: the test harness's threads allocate at their own pace.
#![allow(unsafe_code)]

use gearbox_nvh::model::Model;
use gearbox_nvh_fmu::description::guid;
use gearbox_nvh_fmu::ffi::*;
use gearbox_nvh_fmu::VariableTable;
use std::ffi::CString;
use test_support::alloc::{allocations, Counting};

#[global_allocator]
static A: Counting = Counting;

#[test]
fn do_step_and_get_set_allocate_nothing() {
    let m = Model::benchmark();
    let t = VariableTable::new(&m);
    let g = CString::new(guid(&m, &t)).unwrap();
    let cb = Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let vrs: Vec<u32> = t
        .vars
        .iter()
        .filter(|v| v.ty == gearbox_nvh_fmu::variables::VarType::Real)
        .map(|v| v.vr)
        .collect();
    let speed = t.by_name("op_speed").unwrap().vr;
    let mut out = vec![0.0; vrs.len()];
    unsafe {
        let c = fmi2Instantiate(c"na".as_ptr(), 1, g.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        let h = 1e-4;
        assert_eq!(fmi2DoStep(c, 0.0, h, 1), 0);
        let before = allocations();
        for n in 1..200 {
            let v = 3000.0 + n as f64;
            assert_eq!(fmi2SetReal(c, &speed, 1, &v), 0);
            assert_eq!(fmi2SetRealInputDerivatives(c, &speed, 1, &1, &1.0), 0);
            assert_eq!(fmi2DoStep(c, n as f64 * h, h, 1), 0);
            assert_eq!(fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()), 0);
        }
        let after = allocations();
        fmi2FreeInstance(c);
        assert_eq!(after - before, 0, "allocations on the hot path");
    }
}
