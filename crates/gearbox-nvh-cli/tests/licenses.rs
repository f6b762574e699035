//! The FMU ships the licences of exactly the crates linked into its binary: the FMU crate's
//! normal dependencies, not the command line's (clap, plotters, zip, indicatif) nor the
//! procedural macros that only run in the compiler.
use gearbox_nvh_cli::package::collect_licenses;
use std::path::Path;

#[test]
fn licences_are_those_of_the_fmu_crate_dependencies() {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let entries = collect_licenses(root).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
    for linked in ["nalgebra", "serde_json", "quick-xml", "sha2", "gearbox-nvh"] {
        assert!(names.contains(&linked), "{linked} missing from {names:?}");
    }
    for tool in [
        "clap",
        "plotters",
        "zip",
        "indicatif",
        "dejavu",
        "serde_derive",
        "libloading",
        "fmi",
    ] {
        assert!(
            !names.contains(&tool),
            "{tool} is not linked into the FMU: {names:?}"
        );
    }
}
