//! The Rust `fmi` crate (jondo2010/rust-fmi) as an independent importer: it unzips the packaged
//! FMU, parses the modelDescription with its own schema, loads the library and runs it.
//! The results equal the library's own transient on the same communication grid, for an FMU
//! packaged from this build and for the shipped artifact target/fmu/GearboxNVH.fmu
//! (ci/build-fmu.sh; skipped with a message when it is missing, except when `CI=true`).

mod common;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::Simulator;
use gearbox_nvh_fmu::variables::{Binding, VarType};
use gearbox_nvh_fmu::VariableTable;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The benchmark packaged with the cdylib of this build.
fn fmu_path() -> PathBuf {
    let dir = root().join("target/test-fmu/fmi-crate");
    std::fs::create_dir_all(&dir).unwrap();
    common::benchmark_fmu(&dir)
}

/// Run the FMU `fmu` in the `fmi` crate at `rpm`; Real outputs after every step of `h`.
fn run_fmu(fmu: &Path, rpm: f64, h: f64, steps: usize) -> (Vec<String>, Vec<Vec<f64>>) {
    let import: Fmi2Import = fmi::import::from_path(fmu).expect("import the FMU");
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    let table = VariableTable::new(&Model::benchmark());
    assert_eq!(
        md.guid,
        gearbox_nvh_fmu::description::guid(&Model::benchmark(), &table)
    );
    let outs: Vec<_> = table
        .vars
        .iter()
        .filter(|v| matches!(v.binding, Binding::Output(_)) && v.ty == VarType::Real)
        .collect();
    let vrs: Vec<u32> = outs.iter().map(|v| v.vr).collect();
    let mut inst = import
        .instantiate_cs("fmi-crate", false, true)
        .expect("instantiate");
    let speed = table.by_name("op_speed").unwrap().vr;
    inst.set_real(&[speed], &[rpm]).expect("set op_speed");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode().expect("enter");
    inst.exit_initialization_mode().expect("exit");
    let mut rows = Vec::new();
    for n in 0..steps {
        inst.do_step(n as f64 * h, h, true).expect("doStep");
        let mut v = vec![0.0; vrs.len()];
        inst.get_real(&vrs, &mut v).expect("getReal");
        rows.push(v);
    }
    assert!(!inst.terminated().unwrap_or(false));
    inst.terminate().expect("terminate");
    (outs.iter().map(|v| v.name.clone()).collect(), rows)
}

/// The FMU `fmu` gives the library's transient bit for bit.
fn runs_like_the_library_transient(fmu: &Path) {
    let (h, steps) = (1e-4, 300);
    let (names, rows) = run_fmu(fmu, 3000.0, h, steps);
    let model = Model::benchmark();
    let specs = Simulator::output_specs(&model);
    let idx: Vec<usize> = names
        .iter()
        .map(|n| specs.iter().position(|s| &s.name == n).unwrap())
        .collect();
    // the calls the FMU makes at initialization: every input once, in table order, at its
    // start value or the master's value
    let mut sim = common::simulator_as_the_fmu_starts(&model, 3000.0);
    let mut lib_rows = Vec::new();
    for n in 0..rows.len() {
        // the master's arithmetic: doStep(n*h, h) ends at n*h + h
        sim.advance_to(n as f64 * h + h).unwrap();
        lib_rows.push(idx.iter().map(|&i| sim.outputs()[i]).collect::<Vec<f64>>());
    }
    // The same calls give the same numbers, bit for bit.
    for (n, (x, y)) in rows.iter().zip(&lib_rows).enumerate() {
        for (k, name) in names.iter().enumerate() {
            assert_eq!(
                x[k].to_bits(),
                y[k].to_bits(),
                "{name} at step {n}: FMU {} vs library {}",
                x[k],
                y[k]
            );
        }
    }
}

/// The FMU `fmu` settles to the benchmark's panel amplitude at 3000 rpm.
fn reproduces_the_steady_panel_amplitude_at_3000_rpm(fmu: &Path) {
    let h = 1e-5;
    let steps = 30_000;
    let (names, rows) = run_fmu(fmu, 3000.0, h, steps);
    let k = names.iter().position(|n| n == "hsg_panel_u").unwrap();
    let f = 23.0 * 3000.0 / 60.0;
    // least-squares amplitude over the last 100 mesh periods
    let n = (100.0 / f / h).round() as usize;
    let (mut scc, mut sss, mut scs, mut syc, mut sys) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mean: f64 = rows[steps - n..].iter().map(|r| r[k]).sum::<f64>() / n as f64;
    for (j, r) in rows[steps - n..].iter().enumerate() {
        let t = (steps - n + j + 1) as f64 * h;
        let (s, c) = (2.0 * std::f64::consts::PI * f * t).sin_cos();
        let y = r[k] - mean;
        scc += c * c;
        sss += s * s;
        scs += c * s;
        syc += y * c;
        sys += y * s;
    }
    let det = scc * sss - scs * scs;
    let a = (syc * sss - sys * scs) / det;
    let b = (sys * scc - syc * scs) / det;
    let amp = a.hypot(b);
    assert!((amp / 1.3914e-7 - 1.0).abs() < 5e-4, "amplitude {amp:e}");
}

#[test]
fn fmi_crate_runs_the_fmu_like_the_library_transient() {
    runs_like_the_library_transient(&fmu_path());
}

#[test]
fn fmi_crate_reproduces_the_steady_panel_amplitude_at_3000_rpm() {
    reproduces_the_steady_panel_amplitude_at_3000_rpm(&fmu_path());
}

#[test]
fn fmi_crate_runs_the_shipped_fmu_like_the_library_transient() {
    if let Some(fmu) = test_support::cli::shipped_fmu(&root()) {
        runs_like_the_library_transient(&fmu);
    }
}

#[test]
fn fmi_crate_reproduces_the_steady_panel_amplitude_on_the_shipped_fmu() {
    if let Some(fmu) = test_support::cli::shipped_fmu(&root()) {
        reproduces_the_steady_panel_amplitude_at_3000_rpm(&fmu);
    }
}
