//! FMU benchmarks (not tests): `cargo bench --bench fmi`.
//!
//! A compiled master (this program) drives the exported C API in-process:
//! 1. `fmi2DoStep` on the default model at 3000 rpm with a communication step of 1e-4 s:
//!    simulated seconds per wall-clock second (target: at least 50, i.e. 50x faster than real
//!    time), with every output read after every step as masters do;
//! 2. the fixed cost of an `fmi2DoStep` that does almost no work (a 1e-12 s step), as a ratio
//!    to the time of one right-hand-side evaluation of the transient model.
#![allow(unsafe_code)]

use gearbox_nvh::fmi::description::guid;
use gearbox_nvh::fmi::ffi::*;
use gearbox_nvh::fmi::variables::{Causality, VarType};
use gearbox_nvh::fmi::VariableTable;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use std::ffi::CString;
use std::time::Instant;

struct Inst {
    c: Fmi2Component,
    real_out: Vec<u32>,
    int_out: Vec<u32>,
    r: Vec<f64>,
    i: Vec<i32>,
}

fn instantiate() -> Inst {
    instantiate_with(&[])
}

/// Instantiate the default model with some Real parameters set before initialization.
fn instantiate_with(params: &[(&str, f64)]) -> Inst {
    let m = Model::benchmark();
    let t = VariableTable::new(&m);
    let g = CString::new(guid(&m, &t)).unwrap();
    let cb = Box::leak(Box::new(Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }));
    let c =
        unsafe { fmi2Instantiate(c"bench".as_ptr(), 1, g.as_ptr(), std::ptr::null(), cb, 0, 0) };
    assert!(!c.is_null());
    for (name, v) in params {
        let vr = t.by_name(name).unwrap().vr;
        assert_eq!(unsafe { fmi2SetReal(c, &vr, 1, v) }, 0, "{name}");
    }
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
    }
    let outs = |ty| -> Vec<u32> {
        t.vars
            .iter()
            .filter(|v| v.causality == Causality::Output && v.ty == ty)
            .map(|v| v.vr)
            .collect()
    };
    let real_out = outs(VarType::Real);
    let int_out = outs(VarType::Integer);
    Inst {
        c,
        r: vec![0.0; real_out.len()],
        i: vec![0; int_out.len()],
        real_out,
        int_out,
    }
}

impl Inst {
    fn step(&mut self, t: f64, h: f64) {
        unsafe {
            assert_eq!(fmi2DoStep(self.c, t, h, 1), 0);
            fmi2GetReal(
                self.c,
                self.real_out.as_ptr(),
                self.real_out.len(),
                self.r.as_mut_ptr(),
            );
            fmi2GetInteger(
                self.c,
                self.int_out.as_ptr(),
                self.int_out.len(),
                self.i.as_mut_ptr(),
            );
        }
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Time of one right-hand-side evaluation of the default model at its static state, ns.
fn rhs_ns() -> Option<f64> {
    use gearbox_nvh::transient::system::System;
    let m = Model::benchmark();
    let o = gearbox_nvh::fmi::instance::solver_options(&m, &SolverOptions::default());
    let sys = System::new(&m, o.rtol, o.atol);
    let mut y = vec![0.0; sys.layout.len];
    sys.static_state(&mut y);
    let mut dy = vec![0.0; sys.layout.len];
    let n = 2_000_000;
    let t = Instant::now();
    let mut acc = 0.0;
    for k in 0..n {
        sys.rhs(k as f64 * 1e-9, &y, &mut dy);
        acc += dy[0];
    }
    assert!(acc.is_finite());
    Some(t.elapsed().as_secs_f64() / n as f64 * 1e9)
}

fn real_time_factor(params: &[(&str, f64)], label: &str) {
    let mut f = instantiate_with(params);
    let h = 1e-4;
    let n = 10_000; // 1 s of simulated time
    let t0 = Instant::now();
    for k in 0..n {
        f.step(k as f64 * h, h);
    }
    let wall = t0.elapsed().as_secs_f64();
    let simulated = n as f64 * h;
    let rtf = simulated / wall;
    println!(
        "fmi2DoStep, default model, 3000 rpm, h = 1e-4 s, {label}: {simulated} s simulated in {wall:.3} s wall = {rtf:.1}x faster than real time ({}; target >= 50x)",
        if rtf >= 50.0 { "meets" } else { "BELOW" },
    );
}

fn main() {
    // 1. real-time factor, at the model's solver defaults and with looser controls
    real_time_factor(&[], "solver defaults");
    real_time_factor(
        &[("sol_max_step", 1e-4), ("sol_rtol", 1e-6)],
        "sol_max_step = 1e-4, sol_rtol = 1e-6",
    );

    // 2. fixed cost of a step that does almost no work, through the FMU and directly
    let mut f = instantiate();
    let h = 1e-12;
    let n = 200_000;
    for k in 0..1000 {
        f.step(k as f64 * h, h);
    }
    let t0 = Instant::now();
    for k in 1000..1000 + n {
        f.step(k as f64 * h, h);
    }
    let per_call = t0.elapsed().as_secs_f64() / n as f64 * 1e9;
    drop(f);
    let m = Model::benchmark();
    let o = gearbox_nvh::fmi::instance::solver_options(&m, &SolverOptions::default());
    let mut sim = Simulator::new(&m, &o).unwrap();
    sim.set_time(0.0);
    for k in 1..1000 {
        sim.advance_to(k as f64 * h).unwrap();
    }
    let t0 = Instant::now();
    for k in 1000..1000 + n {
        sim.advance_to(k as f64 * h).unwrap();
    }
    let direct = t0.elapsed().as_secs_f64() / n as f64 * 1e9;
    let overhead = per_call - direct;
    match rhs_ns() {
        Some(r) => println!(
            "near-empty step (1e-12 s): fmi2DoStep + fmi2GetReal/Integer of all outputs {per_call:.0} ns = {:.1} RHS evaluations ({r:.0} ns each); Simulator::advance_to alone {direct:.0} ns; FMU overhead {overhead:.0} ns = {:.1} RHS",
            per_call / r,
            overhead / r
        ),
        None => println!(
            "near-empty step (1e-12 s): fmi2DoStep + fmi2GetReal/Integer of all outputs {per_call:.0} ns; Simulator::advance_to alone {direct:.0} ns; FMU overhead {overhead:.0} ns (ratio to one RHS evaluation: needs the transient solver's System::rhs)"
        ),
    }
}
