//! The FMU's transient against the size of a reduced housing (bench/SUPERELEMENT_FMU.md): the
//! benchmark with one nonlinear mesh (backlash 50 um, 300 N, 1 um of TE: contact is lost every
//! mesh period) and its housing as a Craig-Bampton superelement of n DOFs (the wall of
//! `test_support::housing::wall`), run through the exported FMI 2.0 API in-process as a
//! compiled master would: `fmi2DoStep` at h = 1e-4 s, every output read after every step.
//!
//! Per size: instantiation and initialization (loading the model with its checks, the basis),
//! then the seconds of wall-clock time per simulated second, in modal coordinates
//! (`sol_modal_cutoff`, the modes up to three times the highest excitation frequency) and, as
//! the peer in the same run, in the model's own coordinates (`sol_modal_cutoff = 0`, simulated
//! for a shorter span at large n and scaled; not run above 1100 model DOFs, where one step
//! takes many minutes); the modal run's truncation measure and its difference from the
//! physical run (the mesh force over the common span); the growth exponents of both.
//!
//! `cargo run --release -p gearbox-nvh-fmu --example superelement_fmu [MAX_N [MIN_N]]`
//! (`SE_FMU_MODAL_ONLY=1`: without the physical peer; `SE_FMU_STEPS=N`: N modal steps instead of
//! 1000; both for profiling)
#![allow(unsafe_code)]

use gearbox_nvh::model::Model;
use gearbox_nvh_fmu::description::guid;
use gearbox_nvh_fmu::ffi::*;
use gearbox_nvh_fmu::variables::{Causality, VarType};
use gearbox_nvh_fmu::VariableTable;
use serde_json::json;
use std::ffi::CString;
use std::path::Path;
use std::time::Instant;
use test_support::housing::{growth_exponent, sizes_from_args, write_wall_superelement};

const H: f64 = 1e-4;
/// Three times the highest excitation frequency: the mesh frequency at 3000 rpm (1150 Hz)
/// and its harmonics the impacts excite, up to about 2.3 kHz.
const CUTOFF_HZ: f64 = 7000.0;

struct Run {
    c: Fmi2Component,
    vr: Vec<u32>,
    values: Vec<f64>,
    force: usize,
    truncation: usize,
}

/// Instantiate the model in `dir` with `sol_modal_cutoff = cutoff` and initialize it.
fn start(model: &Model, dir: &Path, cutoff: f64) -> Run {
    let t = VariableTable::new(model);
    let g = CString::new(guid(model, &t)).unwrap();
    let uri = CString::new(format!("file://{}", dir.display())).unwrap();
    let cb = Box::leak(Box::new(Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }));
    // SAFETY: a master's calls with valid C strings and callbacks that outlive the instance.
    let c = unsafe { fmi2Instantiate(c"se".as_ptr(), 1, g.as_ptr(), uri.as_ptr(), cb, 0, 0) };
    assert!(!c.is_null(), "instantiation failed");
    let cut = t.by_name("sol_modal_cutoff").unwrap().vr;
    // SAFETY: `c` is a live instance; one value reference and one value.
    unsafe {
        assert_eq!(fmi2SetReal(c, &cut, 1, &cutoff), 0);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
    }
    let reals: Vec<&gearbox_nvh_fmu::variables::Variable> = t
        .vars
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
        .collect();
    let at = |name: &str| reals.iter().position(|v| v.name == name).unwrap();
    Run {
        c,
        force: at("gr_mesh_force"),
        truncation: at("sol_modal_truncation"),
        values: vec![0.0; reals.len()],
        vr: reals.iter().map(|v| v.vr).collect(),
    }
}

impl Run {
    /// `steps` communication steps, every output read after each; the mesh force per step.
    fn steps(&mut self, steps: usize) -> Vec<f64> {
        let mut force = Vec::with_capacity(steps);
        for k in 0..steps {
            // SAFETY: a live instance and buffers of the lengths passed.
            unsafe {
                assert_eq!(fmi2DoStep(self.c, k as f64 * H, H, 1), 0);
                fmi2GetReal(
                    self.c,
                    self.vr.as_ptr(),
                    self.vr.len(),
                    self.values.as_mut_ptr(),
                );
            }
            force.push(self.values[self.force]);
        }
        force
    }
}

impl Drop for Run {
    fn drop(&mut self) {
        // SAFETY: the instance is freed once, here.
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Seconds of wall-clock time for `steps` steps, and the mesh forces.
fn timed(run: &mut Run, steps: usize) -> (f64, Vec<f64>) {
    let t = Instant::now();
    let f = run.steps(steps);
    (t.elapsed().as_secs_f64(), f)
}

fn main() {
    let sizes = sizes_from_args();
    let root = std::env::temp_dir().join("gearbox_nvh_superelement_fmu");
    println!("| DOFs | model DOFs | basis | truncation | init s (modal) | modal: s per simulated s | physical: s per simulated s | physical / modal | mesh force difference |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let (mut ns, mut t_modal, mut t_phys) = (Vec::new(), Vec::new(), Vec::new());
    for &n in &sizes {
        let dir = root.join(n.to_string());
        let mut v = write_wall_superelement(n, &dir);
        v["meshes"][0]["backlash"] = json!(5e-5);
        v["meshes"][0]["transmission_error"]["harmonics"] = json!([{"amp": 1e-6, "phase": 0.0}]);
        v["operating"]["mesh_load"] = json!(300.0);
        std::fs::write(dir.join("model.json"), v.to_string()).unwrap();
        let model = Model::from_json_in(&v.to_string(), "scale", Some(&dir)).unwrap();
        let all = model.structure().dof();
        let t = Instant::now();
        let mut modal = start(&model, &dir, CUTOFF_HZ);
        let init = t.elapsed().as_secs_f64();
        let steps = std::env::var("SE_FMU_STEPS").map_or(1000, |v| v.parse().unwrap());
        let (s_modal, f_modal) = timed(&mut modal, steps);
        let truncation = modal.values[modal.truncation];
        // The peer: every step when cheap, a shorter span scaled when not.
        let modal_only = std::env::var("SE_FMU_MODAL_ONLY").is_ok();
        let phys_steps = match all {
            _ if modal_only => 0,
            0..=200 => steps,
            201..=300 => 100,
            301..=600 => 10,
            601..=1100 => 2,
            _ => 0,
        };
        let reduced = gearbox_nvh::transient::basis::Basis::build(&model, CUTOFF_HZ).unwrap();
        let basis = format!(
            "{} modes + {} corrections",
            reduced.modes, reduced.corrections
        );
        let rate_modal = s_modal / (steps as f64 * H);
        if phys_steps == 0 {
            println!(
                "| {n} | {all} | {basis} | {truncation:.1e} | {init:.3} | {rate_modal:.3} | not run | | |"
            );
            ns.push(all as f64);
            t_modal.push(rate_modal);
            continue;
        }
        let mut phys = start(&model, &dir, 0.0);
        let (s_phys, f_phys) = timed(&mut phys, phys_steps);
        let span = |k: usize| k as f64 * H;
        let rate_phys = s_phys / span(phys_steps);
        let scale = f_phys.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let diff = f_phys
            .iter()
            .zip(&f_modal)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / scale;
        println!(
            "| {n} | {all} | {basis} | {truncation:.1e} | {init:.3} | {rate_modal:.3} | {rate_phys:.3}{} | {:.0} | {diff:.1e} over {:.4} s |",
            if phys_steps < steps {
                format!(" ({:.4} s simulated)", span(phys_steps))
            } else {
                String::new()
            },
            rate_phys / rate_modal,
            span(phys_steps),
        );
        ns.push(all as f64);
        t_modal.push(rate_modal);
        t_phys.push(rate_phys);
    }
    for (label, t) in [("modal", &t_modal), ("physical", &t_phys)] {
        // The physical runs are the smaller sizes, first in `ns`.
        if let Some((e, first, last)) = growth_exponent(&ns, t, 60.0) {
            println!("growth exponent from {first:.0} to {last:.0} DOFs: {label} {e:.2}");
        }
    }
}
