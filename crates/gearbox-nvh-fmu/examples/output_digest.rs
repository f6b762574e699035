//! Behaviour check for refactorings: runs the benchmark FMU through its C API in several
//! configurations (linear, backlash with TE, varying mesh stiffness, the three methods, a
//! descriptor table) and prints one SHA-256 per configuration over the bits of every output at
//! every communication point. Two builds that print the same digests produce bit-identical
//! FMU outputs on these cases.
//!
//! `cargo run --release -p gearbox-nvh-fmu --example output_digest [LIBRARY.so]`
//! (default: target/release/libgearbox_nvh_fmu.so).
use sha2::{Digest, Sha256};
use std::ffi::{c_char, CString};
use test_support::fmi::{vr, Api, Fmu, OK};

type Edit = (&'static str, f64);

fn run(api: &Api, name: &str, edits: &[Edit], descriptor: Option<&str>) -> String {
    let f = Fmu::new(api);
    for &(n, v) in edits {
        let r = if n == "sol_method" || n.ends_with("_source") {
            let i = v as i32;
            unsafe { (api.set_integer)(f.c, &vr(n), 1, &i) }
        } else {
            f.set1(n, v)
        };
        assert_eq!(r, OK, "{name}: set {n}");
    }
    if let Some(path) = descriptor {
        let s = CString::new(path).unwrap();
        let p: *const c_char = s.as_ptr();
        let r = unsafe { (api.set_string)(f.c, &vr("gr_excitation_file"), 1, &p) };
        assert_eq!(r, OK, "{name}: set the descriptor");
    }
    f.init();
    let mut hash = Sha256::new();
    let h = 1e-4;
    for n in 0..2000 {
        assert_eq!(
            f.step(n as f64 * h, h),
            OK,
            "{name}: step {n}: {:?}",
            f.log.take()
        );
        for v in f.outputs() {
            hash.update(v.to_bits().to_le_bytes());
        }
    }
    let d = hash.finalize();
    d.iter().map(|b| format!("{b:02x}")).collect()
}

fn main() {
    let lib = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/release/libgearbox_nvh_fmu.so".into());
    let api = Api::load_from(std::path::Path::new(&lib));
    let backlash: &[Edit] = &[
        ("gr_backlash", 5e-5),
        ("op_mesh_load", 300.0),
        ("gr_te_amp[1]", 1e-6),
        ("gr_force_amp", 0.0),
    ];
    let km: &[Edit] = &[
        ("op_mesh_load", 1000.0),
        ("gr_km_rel[1]", 0.1),
        ("gr_te_amp[1]", 1e-6),
    ];
    let descriptor = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/data/spur_23x67_synthetic.json"
    );
    let cases: Vec<(&str, Vec<Edit>, Option<&str>)> = vec![
        ("benchmark", vec![], None),
        ("benchmark implicit", vec![("sol_method", 1.0)], None),
        (
            "benchmark exponential",
            vec![("sol_method", 2.0), ("sol_max_step", 1e-4)],
            None,
        ),
        ("backlash", backlash.to_vec(), None),
        (
            "backlash implicit",
            [backlash, &[("sol_method", 1.0)]].concat(),
            None,
        ),
        ("k_m(phi) + TE", km.to_vec(), None),
        (
            "descriptor table",
            vec![("op_mesh_load", 1000.0), ("op_speed", 300.0)],
            Some(descriptor),
        ),
    ];
    for (name, edits, desc) in &cases {
        println!("{:<24} {}", name, run(&api, name, edits, *desc));
    }
}
