//! Process-level properties of the FMU library: independent instances in parallel threads,
//! no memory growth over many instantiate/free cycles, unload and reload in one process.
#![allow(unsafe_code)]

use fmi_common::*;
use test_support::fmi as fmi_common;

/// Run an instance at `rpm` for `steps` steps and return every output's bits after each step.
fn run(api: &Api, rpm: f64, steps: usize) -> Vec<u64> {
    let f = Fmu::new(api);
    assert_eq!(f.set1("op_speed", rpm), OK);
    f.init();
    let h = 1e-4;
    let mut out = Vec::new();
    for n in 0..steps {
        assert_eq!(f.step(n as f64 * h, h), OK);
        out.extend(f.outputs().iter().map(|x| x.to_bits()));
    }
    out
}

#[test]
fn eight_instances_in_eight_threads_equal_sequential_runs() {
    let api = Api::load();
    let speeds: Vec<f64> = (0..8).map(|i| 1000.0 + 625.0 * i as f64).collect();
    let sequential: Vec<Vec<u64>> = speeds.iter().map(|&s| run(&api, s, 200)).collect();
    let parallel: Vec<Vec<u64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = speeds
            .iter()
            .map(|&s| {
                let api = &api;
                scope.spawn(move || run(api, s, 200))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(parallel, sequential);
}

#[test]
fn thousand_instantiate_free_cycles_without_memory_growth() {
    let api = Api::load();
    let cycle = || {
        let f = Fmu::new(&api);
        f.init();
        assert_eq!(f.step(0.0, 1e-4), OK);
        let _ = f.save();
        let mut st = std::ptr::null_mut();
        // a state that the master forgets to free is freed with the instance
        unsafe { assert_eq!((api.get_fmu_state)(f.c, &mut st), OK) };
    };
    for _ in 0..100 {
        cycle();
    }
    let before = rss_bytes();
    for _ in 0..1000 {
        cycle();
    }
    let after = rss_bytes();
    let growth = after.saturating_sub(before);
    assert!(
        growth < 2 << 20,
        "RSS grew by {growth} bytes over 1000 cycles ({before} -> {after})"
    );
}

fn mapped(path: &std::path::Path) -> bool {
    let maps = std::fs::read_to_string("/proc/self/maps").unwrap_or_default();
    let name = path.canonicalize().unwrap();
    maps.contains(name.to_str().unwrap())
}

#[test]
fn load_use_free_unload_reload_twice() {
    // A private copy, so no other test of this process keeps the library loaded.
    let dir = std::env::temp_dir().join(format!("gnvh-reload-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let copy = dir.join("GearboxNVH.so");
    std::fs::copy(library_path(), &copy).unwrap();
    let mut results = Vec::new();
    for round in 0..3 {
        let api = Api::load_from(&copy);
        results.push(run(&api, 3000.0, 20));
        // a thread that uses the library and ends before unloading
        std::thread::scope(|s| {
            s.spawn(|| run(&api, 2000.0, 5));
        });
        drop(api);
        assert!(
            !mapped(&copy),
            "round {round}: the library stayed mapped after dlclose"
        );
    }
    assert!(results.windows(2).all(|w| w[0] == w[1]));
    let _ = std::fs::remove_dir_all(&dir);
}
