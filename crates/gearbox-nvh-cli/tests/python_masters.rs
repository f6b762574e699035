//! Runs the Python master tests (tests/python, pytest) against a freshly packaged FMU: fmpy
//! (validate, simulate with inputs, agreement with the library's transient), libcosimpy and
//! fmu-manipulation-toolbox's `fmutool -check`; and the fmpy, libcosim and fmutool tests again
//! on the shipped artifact target/fmu/GearboxNVH.fmu (ci/build-fmu.sh).
//!
//! Needs the virtual environment of ci/setup-python.sh at `.venv/` (and the shipped FMU for the
//! last test). Without them the tests are skipped with a message, except when `CI=true`, where
//! they fail.

mod common;

use test_support::fmi as fmi_common;

use gearbox_nvh::model::{Model, BENCHMARK_JSON};
use gearbox_nvh::transient::Simulator;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn python() -> Option<PathBuf> {
    test_support::cli::venv_python(&root())
}

/// The library's own transient at 3000 rpm on a 1e-4 s grid: the reference for fmpy.
fn reference_csv(dir: &Path) -> PathBuf {
    let model = Model::benchmark();
    let specs = Simulator::output_specs(&model);
    // the calls the FMU makes at initialization (fmpy sets op_speed as a start value)
    let mut sim = common::simulator_as_the_fmu_starts(&model, 3000.0);
    let h = 1e-4;
    let mut text = String::from("time");
    for s in &specs {
        text.push(',');
        text.push_str(&s.name);
    }
    text.push('\n');
    let mut row = |t: f64, y: &[f64]| {
        text.push_str(&format!("{t:e}"));
        for v in y {
            text.push_str(&format!(",{v:e}"));
        }
        text.push('\n');
    };
    row(0.0, sim.outputs());
    for n in 0..500 {
        // fmpy's arithmetic: doStep(n*h, (n+1)*h - n*h)
        let (tc, t_next) = (n as f64 * h, (n + 1) as f64 * h);
        sim.advance_to(tc + (t_next - tc)).unwrap();
        row(t_next, sim.outputs());
    }
    let path = dir.join("ref_3000rpm.csv");
    std::fs::write(&path, text).unwrap();
    path
}

/// A structurally different model: a Hertzian bearing with clearance, a damper, three TE and
/// two stiffness harmonics, a second receiver.
fn variant_fmu(dir: &Path) -> PathBuf {
    let mut v: serde_json::Value = serde_json::from_str(BENCHMARK_JSON).unwrap();
    v["name"] = "GearboxVariant".into();
    v["bearings"] = serde_json::json!([{ "name": "brg_seat", "from": "hsg_seat", "to": "ground",
        "stiffness": 1e9, "damping": 50.0, "clearance": 1e-6, "exponent": 1.5 }]);
    v["dampers"] = serde_json::json!([{ "name": "hsg_d", "from": "hsg_seat", "to": "hsg_panel", "damping": 100.0 }]);
    v["meshes"][0]["transmission_error"]["harmonics"] = serde_json::json!([
        { "amp": 1e-7, "phase": 0.0 }, { "amp": 3e-8, "phase": 0.5 }, { "amp": 1e-8, "phase": 1.0 }]);
    v["meshes"][0]["stiffness_variation"]["harmonics"] =
        serde_json::json!([{ "amp": 0.1, "phase": 0.0 }, { "amp": 0.02, "phase": 0.3 }]);
    v["acoustics"]["receivers"] = serde_json::json!([{ "name": "ac_mic", "distance": 1.0 }, { "name": "ac_far", "distance": 3.0 }]);
    let text = serde_json::to_string_pretty(&v).unwrap();
    let model = Model::from_json(&text, "variant").unwrap_or_else(|e| panic!("{e}"));
    common::package(dir, "GearboxVariant.fmu", &model, &text, None)
}

const SAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/data/spur_23x67_synthetic.json"
);

/// The benchmark with the synthetic 23/67 descriptor packaged in resources/ (the default source).
fn ltca_fmu(dir: &Path) -> PathBuf {
    let model = Model::benchmark();
    let (name, bytes) =
        gearbox_nvh_cli::package::check_excitation(&model, Path::new(SAMPLE)).unwrap();
    common::package(
        dir,
        "GearboxNVH_ltca.fmu",
        &model,
        BENCHMARK_JSON,
        Some((name, &bytes)),
    )
}

/// The descriptor's mesh functions along the rigid kinematics at 300 rpm and a mesh load of
/// 5 kN, every 6.25 us over 0.025 s: `time, gr_te_ext, gr_km_ext, d_te, d_km` (TE including the
/// tooth-indexed errors and runout, stiffness, and their exact time derivatives), what an
/// external LTCA co-simulation would stream.
fn ltca_stream_csv(dir: &Path) -> PathBuf {
    use gearbox_nvh::excitation::{Descriptor, Excitation, MeshArg};
    let model = Model::benchmark();
    let mesh = &model.spec().meshes[0];
    let d = Descriptor::load(Path::new(SAMPLE)).unwrap();
    let ex = Excitation::from_descriptor(mesh, &d).unwrap();
    let omega = 300.0 * std::f64::consts::PI / 30.0;
    let mut text = String::from("time,gr_te_ext,gr_km_ext,d_te,d_km\n");
    for n in 0..=4000 {
        let t = n as f64 * 6.25e-6;
        let a = MeshArg::kinematic(
            t,
            omega * t,
            omega,
            mesh.pinion.teeth,
            mesh.gear.teeth,
            5000.0,
        );
        let s = ex.sample(&a);
        text.push_str(&format!(
            "{t:e},{:e},{:e},{:e},{:e}\n",
            s.e, s.k, s.e_dot, s.k_dot
        ));
    }
    let path = dir.join("ltca_stream.csv");
    std::fs::write(&path, text).unwrap();
    path
}

/// Run pytest with `args` on `fmu` (GNVH_FMU) and the library reference (GNVH_REF_CSV), with
/// the other inputs in `env`.
fn run_pytest(fmu: &Path, dir: &Path, args: &[&str], env: &[(&str, &std::ffi::OsStr)]) -> bool {
    let Some(py) = python() else { return true };
    let csv = reference_csv(dir);
    Command::new(py)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .args(args)
        .env("GNVH_FMU", fmu)
        .env("GNVH_REF_CSV", &csv)
        .env("GNVH_CLI", env!("CARGO_BIN_EXE_gearbox-nvh"))
        .env("GNVH_LIBRARY", fmi_common::library_path())
        .envs(env.iter().copied())
        .status()
        .expect("run pytest")
        .success()
}

fn pytest(marker: &str) {
    if python().is_none() {
        return;
    }
    let dir = root()
        .join("target/test-fmu")
        .join(marker.replace(' ', "_"));
    std::fs::create_dir_all(&dir).unwrap();
    // the benchmark from the cdylib of this build
    let fmu = common::benchmark_fmu(&dir);
    let variant = variant_fmu(&dir);
    let ltca = ltca_fmu(&dir);
    let stream = ltca_stream_csv(&dir);
    let cc = dir.join("cross-check");
    let _ = std::fs::remove_dir_all(&cc);
    gearbox_nvh_cli::crosscheck::export(&cc, &fmi_common::library_path()).unwrap();
    let tests = root().join("tests/python");
    let env = [
        ("GNVH_CROSS_CHECK", cc.as_os_str()),
        ("GNVH_VARIANT_FMU", variant.as_os_str()),
        ("GNVH_LTCA_FMU", ltca.as_os_str()),
        ("GNVH_LTCA_STREAM_CSV", stream.as_os_str()),
        ("GNVH_SAMPLE_DESCRIPTOR", SAMPLE.as_ref()),
    ];
    let ok = run_pytest(&fmu, &dir, &["-m", marker, tests.to_str().unwrap()], &env);
    assert!(ok, "pytest -m '{marker}' failed");
}

#[test]
fn python_masters_fmpy_libcosim_fmutool() {
    pytest("not solver");
}

#[test]
fn python_masters_reproduce_the_steady_panel_amplitude() {
    pytest("solver");
}

/// The same fmpy, libcosim and fmutool tests, with the same expected numbers, on the artifact
/// CI ships (target/fmu/GearboxNVH.fmu, the glibc-2.17 build) instead of a host-built package.
#[test]
fn python_masters_run_the_shipped_fmu() {
    let Some(fmu) = test_support::cli::shipped_fmu(&root()) else {
        return;
    };
    if python().is_none() {
        return;
    }
    let dir = root().join("target/test-fmu/shipped");
    std::fs::create_dir_all(&dir).unwrap();
    let files: Vec<String> = ["test_fmpy.py", "test_libcosim.py", "test_fmutool.py"]
        .iter()
        .map(|f| root().join("tests/python").join(f).display().to_string())
        .collect();
    let args: Vec<&str> = files.iter().map(String::as_str).collect();
    assert!(
        run_pytest(&fmu, &dir, &args, &[]),
        "pytest on the shipped {} failed",
        fmu.display()
    );
}
