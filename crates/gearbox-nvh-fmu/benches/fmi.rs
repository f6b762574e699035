//! FMU benchmarks (not tests): `cargo bench --bench fmi`.
//!
//! A compiled master (this program) drives the exported C API in-process:
//! 1. `fmi2DoStep` on the default model at 3000 rpm with a communication step of 1e-4 s:
//!    simulated seconds per wall-clock second (target: at least 50, i.e. 50x faster than real
//!    time), with every output read after every step as masters do;
//! 2. the fixed cost of an `fmi2DoStep` that does almost no work (a 1e-12 s step), as a ratio
//!    to the time of one right-hand-side evaluation of the transient model.
//!
//! Each configuration of 1. reports its accuracy against DOP853 at rtol 1e-11 (the exponential
//! method, `sol_method = 2`, reaches the target at the accuracy of DOP853's defaults). Writes
//! `bench/FMI_REPORT.md`.
#![allow(unsafe_code)]

use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use gearbox_nvh_fmu::description::guid;
use gearbox_nvh_fmu::ffi::*;
use gearbox_nvh_fmu::variables::{Causality, VarType};
use gearbox_nvh_fmu::VariableTable;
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

/// Instantiate the default model with some parameters set before initialization.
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
        let var = t.by_name(name).unwrap();
        let status = if var.ty == VarType::Integer {
            unsafe { fmi2SetInteger(c, &var.vr, 1, &(*v as i32)) }
        } else {
            unsafe { fmi2SetReal(c, &var.vr, 1, v) }
        };
        assert_eq!(status, 0, "{name}");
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
fn rhs_ns() -> f64 {
    use gearbox_nvh::transient::system::System;
    let m = Model::benchmark();
    let o = gearbox_nvh_fmu::instance::solver_options(&m);
    let sys = System::new(&m, o.rtol, o.atol);
    let mut y = vec![0.0; sys.layout.len];
    sys.static_state(0.0, &mut y);
    let mut dy = vec![0.0; sys.layout.len];
    let n = 2_000_000;
    let t = Instant::now();
    let mut acc = 0.0;
    for k in 0..n {
        sys.rhs(k as f64 * 1e-9, &y, &mut dy);
        acc += dy[0];
    }
    assert!(acc.is_finite());
    t.elapsed().as_secs_f64() / n as f64 * 1e9
}

/// Displacements of the four coordinates at every 1e-4 s over `n` steps, from the library
/// with the given options (the accuracy reference).
fn library_run(o: &SolverOptions, n: usize) -> Vec<[f64; 4]> {
    let m = Model::benchmark();
    let mut sim = Simulator::new(&m, o).unwrap();
    (1..=n)
        .map(|k| {
            sim.advance_to(k as f64 * 1e-4).unwrap();
            let y = sim.state();
            [y[0], y[1], y[2], y[3]]
        })
        .collect()
}

/// Worst displacement difference over the run, as a fraction of each coordinate's peak.
fn worst_error(run: &[[f64; 4]], reference: &[[f64; 4]]) -> f64 {
    let mut worst: f64 = 0.0;
    for c in 0..4 {
        let peak = reference.iter().map(|x| x[c].abs()).fold(0.0, f64::max);
        for (a, b) in run.iter().zip(reference) {
            worst = worst.max((a[c] - b[c]).abs() / peak);
        }
    }
    worst
}

/// Real-time factor of `fmi2DoStep` with every output read after each step, and the accuracy
/// of the displacements it produced against `reference`.
fn real_time_factor(params: &[(&str, f64)], label: &str, reference: &[[f64; 4]]) -> f64 {
    let mut f = instantiate_with(params);
    let h = 1e-4;
    let n = reference.len();
    let t = VariableTable::new(&Model::benchmark());
    let ix: Vec<usize> = ["gr_pinion_u", "gr_gear_u", "hsg_seat_u", "hsg_panel_u"]
        .iter()
        .map(|name| {
            let vr = t.by_name(name).unwrap().vr;
            f.real_out.iter().position(|&v| v == vr).unwrap()
        })
        .collect();
    let mut u = vec![[0.0; 4]; n];
    let t0 = Instant::now();
    for (k, uk) in u.iter_mut().enumerate() {
        f.step(k as f64 * h, h);
        *uk = [f.r[ix[0]], f.r[ix[1]], f.r[ix[2]], f.r[ix[3]]];
    }
    let wall = t0.elapsed().as_secs_f64();
    let simulated = n as f64 * h;
    let rtf = simulated / wall;
    report(format!(
        "fmi2DoStep, default model, 3000 rpm, h = 1e-4 s, {label}: {simulated} s simulated in {wall:.3} s wall = {rtf:.1}x faster than real time ({}; target >= 50x); worst displacement error {:.1e} of the peak",
        if rtf >= 50.0 { "meets" } else { "BELOW" },
        worst_error(&u, reference),
    ));
    rtf
}

/// Lines of the report: printed, and written to `bench/FMI_REPORT.md` at the end.
static REPORT: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

fn report(line: String) {
    println!("{line}");
    REPORT.lock().unwrap().push(line);
}

fn main() {
    // 1. real-time factor and accuracy against DOP853 at rtol 1e-11 (1 s simulated)
    let n = 10_000;
    let tight = SolverOptions {
        rtol: 1e-11,
        atol: 1e-18,
        max_step: 5e-6,
        ..SolverOptions::default()
    };
    let reference = library_run(&tight, n);
    let explicit = real_time_factor(
        &[],
        "solver defaults (DOP853, rtol 1e-8, max step 1e-5 s)",
        &reference,
    );
    real_time_factor(
        &[("sol_max_step", 1e-4), ("sol_rtol", 1e-6)],
        "DOP853, sol_max_step = 1e-4, sol_rtol = 1e-6",
        &reference,
    );
    for max_step in [2.5e-5, 5e-5, 1e-4] {
        let rtf = real_time_factor(
            &[("sol_method", 2.0), ("sol_max_step", max_step)],
            &format!("exponential (sol_method = 2), sol_max_step = {max_step:e}"),
            &reference,
        );
        report(format!(
            "  ratio to DOP853 at the defaults in the same run: {:.1}",
            rtf / explicit
        ));
    }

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
    let o = gearbox_nvh_fmu::instance::solver_options(&m);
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
    let r = rhs_ns();
    report(format!(
        "near-empty step (1e-12 s, DOP853 defaults): fmi2DoStep + fmi2GetReal/Integer of all outputs {per_call:.0} ns = {:.1} RHS evaluations ({r:.0} ns each); Simulator::advance_to alone {direct:.0} ns; FMU overhead {overhead:.0} ns = {:.1} RHS",
        per_call / r,
        overhead / r
    ));
    varying_steps();
    write_report();
}

/// The exponential method rebuilds its propagators when the step length changes: the cost per
/// call when every communication step differs (an adaptive master), next to DOP853.
fn varying_steps() {
    for (params, label) in [
        (
            &[("sol_method", 2.0), ("sol_max_step", 1e-3)][..],
            "exponential",
        ),
        (&[][..], "DOP853 defaults"),
    ] {
        let mut f = instantiate_with(params);
        let (mut t, n) = (0.0, 2000);
        let t0 = Instant::now();
        for k in 0..n {
            let h = 1e-4 * (1.0 + 0.37 * (k % 7) as f64);
            f.step(t, h);
            t += h;
        }
        let per_call = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
        report(format!(
            "communication step changing at every call (seven lengths 1e-4 to 3.2e-4 s in turn), {label}: {per_call:.1} us per fmi2DoStep, {:.1}x faster than real time",
            t / (per_call * 1e-6 * n as f64)
        ));
    }
}

fn write_report() {
    let lines = REPORT.lock().unwrap();
    let mut text = String::from(
        "# FMU benchmark (`cargo bench --bench fmi`)\n\n\
         A compiled master (the bench) drives the exported C API in-process: `fmi2DoStep` on the \
         default model at 3000 rpm, communication step 1e-4 s, every output read after every \
         step, 1 s simulated. Error: worst displacement difference over the run against the \
         library's DOP853 at rtol 1e-11, relative to each coordinate's peak. Machine: 2 logical \
         CPUs shared with other jobs (timings vary by some 30 % between runs).\n\n",
    );
    for l in lines.iter() {
        text.push_str(&format!("- {}\n", l.trim_start()));
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../bench/FMI_REPORT.md");
    if let Err(e) = std::fs::write(path, text) {
        eprintln!("cannot write {path}: {e}");
    }
}
