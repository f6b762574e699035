//! Regression: the FMU of a torque-driven model (`models/torsional_rattle.json`) declares every
//! variable once. `op_drive_torque` and `op_load_torque` used to be declared both as inputs and
//! as parameters, which FMI 2.0 forbids (fmpy's validation refused the FMU).
//!
//! The fmpy validation runs when the virtual environment of ci/setup-python.sh is at `.venv/`
//! (required when `CI=true`).

use test_support::fmi as fmi_common;

use gearbox_nvh::model::Model;
use gearbox_nvh_cli::package::{write_fmu, FmuContents};
use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn model_path() -> PathBuf {
    root().join("models/torsional_rattle.json")
}

#[test]
fn torque_model_description_declares_each_name_once() {
    let model = Model::load(&model_path()).unwrap();
    let xml = gearbox_nvh_fmu::model_description(&model);
    let mut names: Vec<&str> = xml
        .lines()
        .filter(|l| l.trim_start().starts_with("<ScalarVariable "))
        .filter_map(|l| l.split("name=\"").nth(1)?.split('"').next())
        .collect();
    assert!(names.contains(&"op_drive_torque") && names.contains(&"op_load_torque"));
    let n = names.len();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), n, "a name is declared twice");
    for name in ["op_drive_torque", "op_load_torque"] {
        let line = xml
            .lines()
            .find(|l| l.contains(&format!("name=\"{name}\"")))
            .unwrap();
        assert!(line.contains("causality=\"input\""), "{line}");
    }
}

#[test]
fn torque_model_fmu_passes_fmpy_validation() {
    let Some(py) = test_support::cli::venv_python(&root()) else {
        return;
    };
    let model = Model::load(&model_path()).unwrap();
    let json = std::fs::read_to_string(model_path()).unwrap();
    let dir = root().join("target/test-fmu/torque_model");
    std::fs::create_dir_all(&dir).unwrap();
    let fmu = dir.join("TorsionalRattle.fmu");
    write_fmu(
        &FmuContents {
            model: &model,
            model_json: &json,
            model_dir: None,
            library: &fmi_common::library_path(),
            licenses: None,
            excitation: None,
        },
        &fmu,
    )
    .unwrap();
    let out = Command::new(py)
        .args([
            "-c",
            "import sys\nfrom fmpy.validation import validate_fmu\np = validate_fmu(sys.argv[1])\nprint('\\n'.join(p))\nsys.exit(1 if p else 0)",
        ])
        .arg(&fmu)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "fmpy validate_fmu: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
