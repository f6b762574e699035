//! A serialized FMU state continues bit-identically in another process for every solver
//! method (`sol_method` 0 DOP853, 1 TR-BDF2, 2 exponential): the saved instance and a fresh
//! process that restores the bytes give the same bits of every output after 1000 more steps.
//! TR-BDF2 keeps a Jacobian across steps; it is part of the state, so the restored solver uses
//! the Newton matrix the saved one had (it drifted by ~2e-10 when it was not).

use std::os::raw::c_int;
use test_support::fmi::{vr, Api, Fmu, OK};

const CHILD_ENV: &str = "GNVH_FMI_METHOD_CHILD";
const H: f64 = 1e-4;
const BEFORE: usize = 10;
const AFTER: usize = 1000;

fn set_method(f: &Fmu, method: c_int) {
    let v = [vr("sol_method")];
    // SAFETY: one value reference and one value, both arrays live for the call.
    let s = unsafe { (f.api.set_integer)(f.c, v.as_ptr(), 1, [method].as_ptr()) };
    assert_eq!(s, OK);
}

/// An instance with the method, a TE at 2800 rpm and (but for the exponential method, which
/// needs a constant stiffness) a mesh stiffness variation, so TR-BDF2's Jacobian is kept only
/// approximately; initialized.
fn started(api: &Api, method: c_int) -> Fmu<'_> {
    let f = Fmu::new(api);
    set_method(&f, method);
    assert_eq!(f.set1("op_speed", 2800.0), OK);
    if method != 2 {
        assert_eq!(f.set1("gr_km_rel[1]", 0.15), OK);
    }
    assert_eq!(f.set1("gr_te_amp[1]", 2e-7), OK);
    f.init();
    f
}

fn run(f: &Fmu, steps: std::ops::Range<usize>) {
    f.run(steps, H);
}

fn bits(f: &Fmu) -> String {
    let b: Vec<String> = f
        .outputs()
        .iter()
        .map(|x| x.to_bits().to_string())
        .collect();
    b.join(",")
}

/// The second half of the test: runs only when the parent sets the environment variable
/// (`<state file>:<method>`).
#[test]
fn child_continues_a_serialized_state() {
    let Some(arg) = std::env::var_os(CHILD_ENV) else {
        return;
    };
    let arg = arg.to_string_lossy().to_string();
    let (path, method) = arg.rsplit_once(':').unwrap();
    let bytes = std::fs::read(path).unwrap();
    let api = Api::load();
    // A fresh instance with another history: its own caches must not leak into the restore.
    let f = started(&api, method.parse().unwrap());
    run(&f, 0..3);
    assert_eq!(f.load_state(&bytes), OK);
    run(&f, BEFORE..BEFORE + AFTER);
    std::fs::write(format!("{path}.out"), bits(&f)).unwrap();
}

#[test]
fn every_method_restores_bit_identically_in_another_process() {
    let api = Api::load();
    let dir = std::env::temp_dir().join(format!("gnvh-methods-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for method in [0, 1, 2] {
        let f = started(&api, method);
        run(&f, 0..BEFORE);
        let path = dir.join(format!("state{method}.bin"));
        std::fs::write(&path, f.save()).unwrap();
        run(&f, BEFORE..BEFORE + AFTER);
        let want = bits(&f);
        let status = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "child_continues_a_serialized_state",
                "--nocapture",
            ])
            .env(CHILD_ENV, format!("{}:{method}", path.display()))
            .status()
            .unwrap();
        assert!(status.success(), "method {method}: child failed");
        let got = std::fs::read_to_string(dir.join(format!("state{method}.bin.out"))).unwrap();
        assert!(got == want, "method {method}: the restored run differs");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
