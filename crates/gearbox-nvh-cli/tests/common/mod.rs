//! Helpers shared by the CLI crate's FMU tests: packaging a model with the cdylib of this test
//! build, and the library's transient set up the way the FMU sets it up.
#![allow(dead_code)]

use gearbox_nvh::model::{Model, BENCHMARK_JSON};
use gearbox_nvh::transient::{Input, Simulator};
use gearbox_nvh_cli::package::{write_fmu, FmuContents};
use std::path::{Path, PathBuf};

/// Package `model` (its file text `model_json`, shipped in resources/) with the cdylib cargo
/// built for this test run as `dir/file`, with an optional excitation descriptor
/// (`(name, bytes)` as [`gearbox_nvh_cli::package::check_excitation`] returns it) and no
/// licence files.
pub fn package(
    dir: &Path,
    file: &str,
    model: &Model,
    model_json: &str,
    excitation: Option<(&str, &[u8])>,
) -> PathBuf {
    let out = dir.join(file);
    write_fmu(
        &FmuContents {
            model,
            model_json,
            model_dir: None,
            library: &test_support::fmi::library_path(),
            licenses: None,
            excitation,
        },
        &out,
    )
    .unwrap();
    out
}

/// The benchmark packaged as `dir/GearboxNVH.fmu`.
pub fn benchmark_fmu(dir: &Path) -> PathBuf {
    package(
        dir,
        "GearboxNVH.fmu",
        &Model::benchmark(),
        BENCHMARK_JSON,
        None,
    )
}

/// The library's transient of `model` at t = 0 after the calls the FMU makes at
/// initialization: the FMU's solver options, every input once in table order at its start
/// value, the speed at `rpm` (the master's value).
pub fn simulator_as_the_fmu_starts(model: &Model, rpm: f64) -> Simulator {
    let mut sim = Simulator::new(model, &gearbox_nvh_fmu::instance::solver_options(model)).unwrap();
    sim.set_time(0.0);
    for s in Simulator::input_specs(model) {
        let v = if s.input == Input::Speed {
            rpm
        } else {
            s.start
        };
        sim.set_input(s.input, v);
    }
    sim
}
