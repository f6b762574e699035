//! The shared library in the packaged FMU (target/fmu/GearboxNVH.fmu, built by ci/build-fmu.sh
//! with cargo-zigbuild for x86_64-unknown-linux-gnu.2.17) needs no glibc symbol version newer
//! than 2.17, so it loads on older Linux distributions.
//!
//! Skipped with a message when the FMU has not been built, except when `CI=true`.

#![allow(unsafe_code)]

use std::io::Read;
use std::path::PathBuf;
use std::process::Command;

fn version(v: &str) -> Vec<u32> {
    v.split('.').filter_map(|x| x.parse().ok()).collect()
}

#[test]
fn packaged_library_needs_at_most_glibc_2_17() {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let Some(fmu) = test_support::cli::shipped_fmu(&root) else {
        return;
    };
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut so = Vec::new();
    zip.by_name("binaries/linux64/GearboxNVH.so")
        .unwrap()
        .read_to_end(&mut so)
        .unwrap();
    let tmp = std::env::temp_dir().join(format!("gnvh-glibc-{}.so", std::process::id()));
    std::fs::write(&tmp, &so).unwrap();
    let out = Command::new("objdump")
        .arg("-T")
        .arg(&tmp)
        .output()
        .expect("objdump (binutils) is needed");
    let _ = std::fs::remove_file(&tmp);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let mut versions: Vec<Vec<u32>> = text
        .split(|c: char| c.is_whitespace() || c == '(' || c == ')')
        .filter_map(|w| w.strip_prefix("GLIBC_"))
        .map(version)
        .collect();
    versions.sort();
    let max = versions.last().cloned().unwrap_or_default();
    assert!(!versions.is_empty(), "no GLIBC symbol versions found");
    assert!(
        max <= vec![2, 17],
        "the FMU library needs GLIBC_{max:?} (> 2.17): package it with ci/build-fmu.sh (cargo zigbuild for x86_64-unknown-linux-gnu.2.17)"
    );
}
