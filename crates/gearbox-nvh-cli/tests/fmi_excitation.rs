//! Excitation sources through the C API (issue 5 item 3): the String parameter
//! `gr_excitation_file` (state-machine rules, relative paths against the resources), a bad
//! descriptor at fmi2ExitInitializationMode (fmi2Error naming the file and the reason; the
//! instance stays fixable), the source selection `gr_excitation_source`, the packaged
//! descriptor, and the FMU state with a descriptor.
#![allow(unsafe_code)]

use fmi_common::*;
use std::ffi::{c_char, c_int, CStr, CString};
use std::path::{Path, PathBuf};
use test_support::fmi as fmi_common;

const SAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/data/spur_23x67_synthetic.json"
);

fn set_str(f: &Fmu, name: &str, value: &str) -> c_int {
    let v = CString::new(value).unwrap();
    let p = [v.as_ptr()];
    unsafe { (f.api.set_string)(f.c, &vr(name), 1, p.as_ptr()) }
}

fn get_str(f: &Fmu, name: &str) -> (c_int, String) {
    let mut p: *const c_char = std::ptr::null();
    let s = unsafe { (f.api.get_string)(f.c, &vr(name), 1, &mut p) };
    let text = if p.is_null() {
        "<null>".into()
    } else {
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    };
    (s, text)
}

fn set_int(f: &Fmu, name: &str, v: c_int) -> c_int {
    unsafe { (f.api.set_integer)(f.c, &vr(name), 1, &v) }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gnvh-exc-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Panel displacement and mesh force after `n` steps of 1e-4 s at 3000 rpm.
fn run(f: &Fmu, n: usize) -> Vec<f64> {
    let h = 1e-4;
    for k in 0..n {
        assert_eq!(f.step(k as f64 * h, h), OK, "{:?}", f.log.take());
    }
    vec![
        f.get1("hsg_panel_u"),
        f.get1("gr_mesh_force"),
        f.get1("gr_dte"),
    ]
}

fn started<'a>(api: &'a Api, prepare: impl Fn(&Fmu)) -> Fmu<'a> {
    let f = Fmu::new(api);
    assert_eq!(f.set1("op_speed", 3000.0), OK);
    prepare(&f);
    f.init();
    f
}

#[test]
fn excitation_file_string_parameter_follows_the_state_machine() {
    let api = Api::load();
    let f = Fmu::new(&api);
    // fmi2GetString is not allowed in Instantiated (FMI 2.0 section 4.2.4)
    assert_eq!(get_str(&f, "gr_excitation_file").0, ERROR);
    assert_eq!(set_str(&f, "gr_excitation_file", SAMPLE), OK);
    assert_eq!(f.setup(0.0), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(get_str(&f, "gr_excitation_file"), (OK, SAMPLE.to_string()));
    // settable in initialization mode
    assert_eq!(set_str(&f, "gr_excitation_file", ""), OK);
    assert_eq!(set_str(&f, "gr_excitation_file", SAMPLE), OK);
    assert_eq!(f.exit(), OK, "{:?}", f.log.take());
    // fixed afterwards: error, no effect, instance usable
    f.log.take();
    assert_eq!(set_str(&f, "gr_excitation_file", "other.json"), ERROR);
    assert!(f
        .log
        .any(|m| m.text.contains("gr_excitation_file") && m.text.contains("fixed")));
    assert_eq!(get_str(&f, "gr_excitation_file"), (OK, SAMPLE.to_string()));
    assert_eq!(f.step(0.0, 1e-4), OK);
    // a null string is refused
    let p: [*const c_char; 1] = [std::ptr::null()];
    let g = Fmu::new(&api);
    assert_eq!(
        unsafe { (api.set_string)(g.c, &vr("gr_excitation_file"), 1, p.as_ptr()) },
        ERROR
    );
    // a String get of a Real variable is a type error
    let mut out: *const c_char = std::ptr::null();
    assert_eq!(
        unsafe { (api.get_string)(g.c, &vr("hsg_panel_u"), 1, &mut out) },
        ERROR
    );
}

#[test]
fn a_bad_descriptor_fails_exit_initialization_and_can_be_fixed() {
    let api = Api::load();
    let dir = tmp("bad");
    // non-monotonic angle in level 0, row 3
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(SAMPLE).unwrap()).unwrap();
    let a = v["levels"][0]["angle"][2].as_f64().unwrap();
    v["levels"][0]["angle"][3] = (a - 1.0).into();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, serde_json::to_string(&v).unwrap()).unwrap();
    let missing = dir.join("missing.json");

    let f = Fmu::new(&api);
    assert_eq!(f.set1("op_speed", 3000.0), OK);
    assert_eq!(f.setup(0.0), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(
        set_str(&f, "gr_excitation_file", missing.to_str().unwrap()),
        OK
    );
    assert_eq!(f.exit(), ERROR);
    let log = f.log.take();
    assert!(
        log.iter()
            .any(|m| m.status == ERROR && m.text.contains("missing.json")),
        "{log:?}"
    );
    // still in initialization mode: fix it with another bad file, then a good one
    assert_eq!(set_str(&f, "gr_excitation_file", bad.to_str().unwrap()), OK);
    assert_eq!(f.exit(), ERROR);
    let log = f.log.take();
    assert!(
        log.iter().any(|m| m.text.contains("bad.json")
            && m.text.contains("levels[0].angle[3]")
            && m.text.contains("increase")),
        "{log:?}"
    );
    assert_eq!(set_str(&f, "gr_excitation_file", SAMPLE), OK);
    assert_eq!(f.exit(), OK, "{:?}", f.log.take());
    let with_table = run(&f, 50);
    let g = started(&api, |g| {
        assert_eq!(set_str(g, "gr_excitation_file", SAMPLE), OK);
    });
    assert_eq!(with_table, run(&g, 50));
}

#[test]
fn excitation_source_selects_fourier_table_or_streamed() {
    let api = Api::load();
    let fourier = run(&started(&api, |_| {}), 60);
    // automatic with a descriptor = table
    let auto = run(
        &started(&api, |f| {
            assert_eq!(set_str(f, "gr_excitation_file", SAMPLE), OK);
        }),
        60,
    );
    let table = run(
        &started(&api, |f| {
            assert_eq!(set_str(f, "gr_excitation_file", SAMPLE), OK);
            assert_eq!(set_int(f, "gr_excitation_source", 1), OK);
        }),
        60,
    );
    assert_eq!(auto, table);
    assert!(
        (auto[1] - fourier[1]).abs() > 1e-3 * fourier[1].abs(),
        "{auto:?} {fourier:?}"
    );
    // Fourier selected although a descriptor is named: the model file's series
    let forced = run(
        &started(&api, |f| {
            assert_eq!(set_str(f, "gr_excitation_file", SAMPLE), OK);
            assert_eq!(set_int(f, "gr_excitation_source", 0), OK);
        }),
        60,
    );
    assert_eq!(forced, fourier);
    // the table without a descriptor: error at exit, fixable
    let f = Fmu::new(&api);
    assert_eq!(set_int(&f, "gr_excitation_source", 1), OK);
    assert_eq!(f.setup(0.0), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.exit(), ERROR);
    assert!(f.log.any(|m| m.text.contains("no descriptor")));
    assert_eq!(set_int(&f, "gr_excitation_source", 0), OK);
    assert_eq!(f.exit(), OK);
    // out of range
    let g = Fmu::new(&api);
    assert_eq!(set_int(&g, "gr_excitation_source", 3), ERROR);
    assert_eq!(g.setup(0.0), OK);
    assert_eq!(g.enter(), OK);
    let (s, v) = g.get_int(&[vr("gr_excitation_source")]);
    assert_eq!((s, v[0]), (OK, -1));
    // fixed after initialization
    let h = started(&api, |_| {});
    assert_eq!(set_int(&h, "gr_excitation_source", 2), ERROR);

    // streamed: e = te_ext only, k_m = km_ext; equals Fourier with zero amplitudes and the
    // same te_ext (km_ext starts at k_bar)
    let zero_fourier = |f: &Fmu| {
        for name in ["gr_te_amp[1]", "gr_km_rel[1]", "gr_force_amp", "gr_te_mean"] {
            assert_eq!(f.set1(name, 0.0), OK, "{name}");
        }
        assert_eq!(f.set1("gr_te_ext", 2e-6), OK);
    };
    let a = run(&started(&api, zero_fourier), 60);
    let b = run(
        &started(&api, |f| {
            zero_fourier(f);
            assert_eq!(set_int(f, "gr_excitation_source", 2), OK);
        }),
        60,
    );
    for k in 0..a.len() {
        assert!(
            (a[k] - b[k]).abs() <= 1e-9 * a[k].abs().max(1e-12),
            "{a:?} {b:?}"
        );
    }
    // in streamed mode km_ext is the stiffness: halving it changes the response
    let c = run(
        &started(&api, |f| {
            zero_fourier(f);
            assert_eq!(set_int(f, "gr_excitation_source", 2), OK);
            let k = gearbox_nvh::model::Model::benchmark().spec().meshes[0].k_mean;
            assert_eq!(f.set1("gr_km_ext", 0.5 * k), OK);
        }),
        60,
    );
    assert!((c[2] - b[2]).abs() > 1e-3 * b[2].abs(), "{b:?} {c:?}");
}

fn percent(s: &str) -> String {
    s.replace('%', "%25").replace(' ', "%20")
}

fn resources_with_descriptor(name: &str) -> PathBuf {
    let res = tmp(name).join("resources");
    std::fs::create_dir_all(&res).unwrap();
    std::fs::write(res.join("model.json"), gearbox_nvh::model::BENCHMARK_JSON).unwrap();
    std::fs::copy(SAMPLE, res.join("excitation.json")).unwrap();
    std::fs::copy(SAMPLE, res.join("copy.json")).unwrap();
    res
}

#[test]
fn packaged_descriptor_is_the_default_and_relative_paths_use_the_resources() {
    let api = Api::load();
    let res = resources_with_descriptor("pkg");
    let loc = format!("file://{}", percent(res.to_str().unwrap()));
    let guid = benchmark_guid();
    let inst = |prepare: &dyn Fn(&Fmu)| {
        let f = Fmu::with(&api, "p", &guid, Some(&loc)).unwrap();
        assert_eq!(f.set1("op_speed", 3000.0), OK);
        prepare(&f);
        f.init();
        run(&f, 60)
    };
    let packaged = inst(&|_| {});
    let named = run(
        &started(&api, |f| {
            assert_eq!(set_str(f, "gr_excitation_file", SAMPLE), OK);
        }),
        60,
    );
    assert_eq!(packaged, named);
    let relative = inst(&|f| {
        assert_eq!(set_str(f, "gr_excitation_file", "copy.json"), OK);
    });
    assert_eq!(relative, named);
    let fourier = inst(&|f| {
        assert_eq!(set_int(f, "gr_excitation_source", 0), OK);
    });
    assert_eq!(fourier, run(&started(&api, |_| {}), 60));
    // a malformed packaged descriptor fails fmi2Instantiate with the reason
    std::fs::write(res.join("excitation.json"), "{\"format\": 1}").unwrap();
    let err = Fmu::with(&api, "p", &guid, Some(&loc))
        .err()
        .expect("refused");
    assert!(
        err.iter()
            .any(|m| m.text.contains("resources/excitation.json")),
        "{err:?}"
    );
}

#[test]
fn fmu_state_with_a_descriptor_round_trips() {
    let api = Api::load();
    let f = started(&api, |f| {
        assert_eq!(set_str(f, "gr_excitation_file", SAMPLE), OK);
    });
    let h = 1e-4;
    for k in 0..20 {
        assert_eq!(f.step(k as f64 * h, h), OK);
    }
    let saved = f.save();
    for k in 20..40 {
        assert_eq!(f.step(k as f64 * h, h), OK);
    }
    let want = f.outputs();
    // restore into a fresh instance that has no descriptor configured
    let g = Fmu::new(&api);
    g.init();
    assert_eq!(g.load_state(&saved), OK, "{:?}", g.log.take());
    assert_eq!(get_str(&g, "gr_excitation_file"), (OK, SAMPLE.to_string()));
    for k in 20..40 {
        assert_eq!(g.step(k as f64 * h, h), OK);
    }
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&g.outputs()), bits(&want));
    let _ = Path::new(SAMPLE);
}

#[test]
fn a_csv_descriptor_is_packaged_as_excitation_csv_and_used() {
    let csv = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/data/spur_23x67_synthetic.csv"
    );
    let model = gearbox_nvh::model::Model::benchmark();
    let (name, bytes) = gearbox_nvh_cli::package::check_excitation(&model, Path::new(csv)).unwrap();
    assert_eq!(name, "excitation.csv");
    let res = tmp("csv").join("resources");
    std::fs::create_dir_all(&res).unwrap();
    std::fs::write(res.join("model.json"), gearbox_nvh::model::BENCHMARK_JSON).unwrap();
    std::fs::write(res.join(name), bytes).unwrap();
    let api = Api::load();
    let loc = format!("file://{}", percent(res.to_str().unwrap()));
    let f = Fmu::with(&api, "c", &benchmark_guid(), Some(&loc)).unwrap();
    assert_eq!(f.set1("op_speed", 3000.0), OK);
    f.init();
    let packaged = run(&f, 40);
    let named = run(
        &started(&api, |g| {
            assert_eq!(set_str(g, "gr_excitation_file", csv), OK);
        }),
        40,
    );
    assert_eq!(packaged, named);
    assert_ne!(packaged, run(&started(&api, |_| {}), 40));
    // the packager refuses a descriptor for another gear pair
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(SAMPLE).unwrap()).unwrap();
    v["gear_teeth"] = 68.into();
    if let Some(t) = v.get_mut("tooth") {
        t["gear_errors"] = serde_json::json!([]);
    }
    let other = tmp("other").join("other.json");
    std::fs::write(&other, serde_json::to_string(&v).unwrap()).unwrap();
    let err = gearbox_nvh_cli::package::check_excitation(&model, &other).unwrap_err();
    assert!(err.contains("23/68"), "{err}");
}
