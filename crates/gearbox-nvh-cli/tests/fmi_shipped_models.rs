//! Every shipped model (`models/*.json`) packages into an FMU that three independent tools
//! accept and run: the Rust `fmi` crate (its own modelDescription schema, the library loaded and
//! stepped), fmpy's validation and fmutool's check, and fmpy's simulation with the drive input
//! ramped (op_speed under a speed drive, op_drive_torque under a torque drive).
//!
//! The Python part runs when the virtual environment of ci/setup-python.sh is at `.venv/`
//! (required when `CI=true`).

use test_support::fmi as fmi_common;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use gearbox_nvh::model::format::Drive;
use gearbox_nvh::model::Model;
use gearbox_nvh_cli::package::{write_fmu, FmuContents};
use gearbox_nvh_fmu::variables::{Binding, VarType};
use gearbox_nvh_fmu::VariableTable;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn shipped() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(files.len() >= 2, "models/ holds the shipped models");
    files
}

/// Package into a directory of the test's own (`tag`): the tests run in parallel.
fn package(path: &Path, tag: &str) -> (Model, PathBuf) {
    let model = Model::load(path).unwrap_or_else(|e| panic!("{e}"));
    let json = std::fs::read_to_string(path).unwrap();
    let dir = root().join("target/test-fmu/shipped").join(tag);
    std::fs::create_dir_all(&dir).unwrap();
    let fmu = dir.join(format!("{}.fmu", model.spec().name));
    let contents = FmuContents {
        model: &model,
        model_json: &json,
        model_dir: path.parent(),
        library: &fmi_common::library_path(),
        licenses: None,
        excitation: None,
    };
    write_fmu(&contents, &fmu).unwrap();
    (model, fmu)
}

/// The drive input a master ramps and its start value.
fn drive_input(model: &Model) -> (&'static str, f64) {
    let op = &model.spec().operating;
    match op.drive {
        Drive::Speed => ("op_speed", op.speed_rpm),
        Drive::Torque => ("op_drive_torque", op.drive_torque),
    }
}

#[test]
fn the_fmi_crate_imports_and_runs_every_shipped_model() {
    for path in shipped() {
        let (model, fmu) = package(&path, "fmi_crate");
        let import: Fmi2Import = fmi::import::from_path(&fmu).expect("import the FMU");
        let table = VariableTable::new(&model);
        assert_eq!(
            import.model_description().guid,
            gearbox_nvh_fmu::description::guid(&model, &table)
        );
        let outs: Vec<u32> = table
            .vars
            .iter()
            .filter(|v| matches!(v.binding, Binding::Output(_)) && v.ty == VarType::Real)
            .map(|v| v.vr)
            .collect();
        let mut inst = import.instantiate_cs("shipped", false, true).unwrap();
        let (input, start) = drive_input(&model);
        let vr = table.by_name(input).unwrap().vr;
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        let h = 1e-4;
        for n in 0..50 {
            // A ramp of 10 % over the run.
            inst.set_real(&[vr], &[start * (1.0 + 0.002 * n as f64)])
                .unwrap();
            inst.do_step(n as f64 * h, h, true)
                .unwrap_or_else(|e| panic!("{}: doStep {n}: {e:?}", path.display()));
        }
        let mut v = vec![0.0; outs.len()];
        inst.get_real(&outs, &mut v).unwrap();
        assert!(
            v.iter().all(|x| x.is_finite()),
            "{}: outputs finite",
            path.display()
        );
        inst.terminate().unwrap();
    }
}

const PY: &str = r#"
import subprocess, sys, pathlib
import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
fmu, name, start = sys.argv[1], sys.argv[2], float(sys.argv[3])
problems = validate_fmu(fmu)
assert problems == [], problems
exe = pathlib.Path(sys.executable).with_name("fmutool")
p = subprocess.run([str(exe), "-input", fmu, "-check"], capture_output=True, text=True)
assert "No semantic error" in p.stdout + p.stderr, p.stdout + p.stderr
t_end = 0.02
signal = np.array([(0.0, start), (t_end, 1.2 * start)], dtype=[("time", np.float64), (name, np.float64)])
r = simulate_fmu(fmu, stop_time=t_end, output_interval=1e-4, input=signal)
assert len(r) == 201, len(r)
for field in r.dtype.names:
    assert np.all(np.isfinite(r[field])), field
print("ok", fmu)
"#;

#[test]
fn fmpy_and_fmutool_accept_and_run_every_shipped_model() {
    let Some(py) = test_support::cli::venv_python(&root()) else {
        return;
    };
    for path in shipped() {
        let (model, fmu) = package(&path, "fmpy");
        let (input, start) = drive_input(&model);
        let out = Command::new(&py)
            .args(["-c", PY])
            .arg(&fmu)
            .arg(input)
            .arg(start.to_string())
            .output()
            .expect("run python");
        assert!(
            out.status.success(),
            "{}: {}{}",
            path.display(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

const PY_SERIES: &str = r#"
import sys
import numpy as np
from fmpy import simulate_fmu
fmu, out, names = sys.argv[1], sys.argv[2], sys.argv[3].split(",")
start = dict((k, float(v)) for k, v in (a.split("=") for a in sys.argv[4:]))
r = simulate_fmu(fmu, stop_time=0.02, output_interval=1e-4, output=names, start_values=start)
np.savetxt(out, np.column_stack([r[n] for n in ["time"] + names]), delimiter=",")
"#;

/// A superelement model's FMU holds its matrix files in resources/ and, run by fmpy, gives the
/// library's transient (the same solver on the same grid: to rounding); the DMIG one in modal
/// coordinates (`sol_modal_cutoff`, a truncated basis), like the library's modal run; the one
/// with acoustic transfer vectors ships their table and its FIR receiver's outputs match too.
#[test]
fn superelement_fmus_ship_their_matrices_and_fmpy_matches_the_library() {
    let common = ["hsg_panel_u", "hsg_seat_a", "hsg_wall_v", "ac_p", "ac_erp"];
    for (file, cutoff, extra) in [
        ("benchmark_superelement.json", 0.0, &[][..]),
        ("benchmark_superelement_dmig.json", 1000.0, &[][..]),
        (
            "benchmark_superelement_atv.json",
            0.0,
            &["ac_bem_p", "ac_bem_spl_fast", "ac_bem_fir_error"][..],
        ),
    ] {
        let names: Vec<&str> = common.iter().chain(extra).copied().collect();
        let path = root().join("models").join(file);
        let (model, fmu) = package(&path, "superelement");
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
        let files: Vec<String> = zip.file_names().map(String::from).collect();
        let spec: gearbox_nvh::model::ModelFile =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let atv = spec.acoustics.iter().flat_map(|a| &a.transfer_vectors);
        let tables: Vec<String> = atv.map(|tv| tv.file.clone()).collect();
        for f in gearbox_nvh::superelement::attach::files(&spec.superelements[0])
            .into_iter()
            .map(String::from)
            .chain(tables)
        {
            let name = format!("resources/{f}");
            assert!(files.contains(&name), "{file}: {name} not in {files:?}");
            let mut shipped = Vec::new();
            std::io::Read::read_to_end(&mut zip.by_name(&name).unwrap(), &mut shipped).unwrap();
            assert_eq!(
                shipped,
                std::fs::read(root().join("models").join(&f)).unwrap()
            );
        }
        let Some(py) = test_support::cli::venv_python(&root()) else {
            continue;
        };
        let csv = fmu.with_extension("csv");
        let out = Command::new(&py)
            .args(["-c", PY_SERIES])
            .arg(&fmu)
            .arg(&csv)
            .arg(names.join(","))
            .arg(format!("sol_modal_cutoff={cutoff}"))
            .output()
            .expect("run python");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rows: Vec<Vec<f64>> = std::fs::read_to_string(&csv)
            .unwrap()
            .lines()
            .map(|l| l.split(',').map(|x| x.trim().parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 201);
        let options = gearbox_nvh::transient::SolverOptions {
            modal_cutoff: cutoff,
            ..gearbox_nvh::transient::SolverOptions::from_model(&model)
        };
        let mut sim = gearbox_nvh::transient::Simulator::new(&model, &options).unwrap();
        if cutoff > 0.0 {
            let b = sim.basis().unwrap();
            assert!(
                b.len() < b.dof() && b.corrections > 0,
                "{file}: a truncated basis"
            );
        }
        let specs = gearbox_nvh::transient::Simulator::output_specs(&model);
        let idx: Vec<usize> = names
            .iter()
            .map(|n| specs.iter().position(|s| s.name == *n).unwrap())
            .collect();
        let mut worst = vec![0.0f64; names.len()];
        let mut scale = vec![0.0f64; names.len()];
        for row in rows.iter().skip(1) {
            sim.advance_to(row[0]).unwrap();
            for (j, &i) in idx.iter().enumerate() {
                let lib = sim.outputs()[i];
                worst[j] = worst[j].max((lib - row[j + 1]).abs());
                scale[j] = scale[j].max(lib.abs());
            }
        }
        for j in 0..names.len() {
            assert!(scale[j] > 0.0, "{file}: {} stays zero", names[j]);
            assert!(
                worst[j] <= 1e-9 * scale[j],
                "{file}: {}: fmpy and the library differ by {:e} (largest value {:e})",
                names[j],
                worst[j],
                scale[j]
            );
        }
    }
}
