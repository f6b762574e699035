//! `advance_to` (and the per-communication-step calls around it) allocate nothing after
//! warm-up: a counting global allocator in its own test binary proves it.
//!
//! The allocator is `test_support::alloc::Counting` (it forwards to the system allocator and
//! counts the test's own thread).

mod common;

use common::benchmark_with;
use gearbox_nvh::excitation::{Descriptor, Excitation};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Input, Method, Simulator, SolverOptions};
use test_support::alloc::{count as count_allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Communication steps of 1e-4 s with input changes in between; returns allocations counted
/// after a warm-up of 0.01 s.
fn count(model: &Model, method: Method, exc: Option<&Excitation>) -> u64 {
    let opts = SolverOptions {
        method,
        rtol: 1e-7,
        ..SolverOptions::default()
    };
    let mut sim = Simulator::new(model, &opts).unwrap();
    if let Some(e) = exc {
        sim.set_mesh_excitation(0, e).unwrap();
    }
    sim.advance_to(0.01).unwrap();
    let mut sink = 0.0;
    let ((), used) = count_allocations(|| {
        for k in 1..=200 {
            let t = 0.01 + k as f64 * 1e-4;
            sim.set_input(Input::Speed, 3000.0 + k as f64);
            sim.set_input_derivative(Input::Speed, 1, 1000.0);
            sim.set_input(Input::TeExt(0), 1e-9 * (k as f64).sin());
            sim.advance_to(t).unwrap();
            sink += sim.outputs().iter().sum::<f64>();
            sink += sim.output_derivative(0, 1).unwrap_or(0.0);
        }
    });
    assert!(sink.is_finite());
    assert!(sim.stats().steps > 200);
    used
}

#[test]
fn advance_to_allocates_nothing() {
    // The counter sees allocations (so a zero below means something).
    let (probe, n) = count_allocations(|| Vec::<u8>::with_capacity(16));
    assert!(n > 0 && probe.capacity() >= 16);
    let linear = Model::benchmark();
    let backlash = benchmark_with(|v| {
        v["meshes"][0]["backlash"] = 1e-7.into();
        v["meshes"][0]["excitation"]["force_amp"] = 300.0.into();
        v["meshes"][0]["stiffness_variation"]["harmonics"][0]["amp"] = 0.1.into();
        v["operating"]["mesh_load"] = 100.0.into();
        v["bearings"] = serde_json::json!([{ "name": "brg_seat", "from": "hsg_seat", "to": "ground",
            "stiffness": 1e7, "clearance": 1e-8, "exponent": 1.5 }]);
    });
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/data/spur_23x67_synthetic.json"
    );
    let d = Descriptor::load(std::path::Path::new(path)).unwrap();
    let table = Excitation::from_descriptor(&linear.spec().meshes[0], &d).unwrap();
    let cases = [
        ("linear", &linear, None),
        ("backlash", &backlash, None),
        ("descriptor", &backlash, Some(&table)),
    ];
    for (name, model, exc) in cases {
        for method in [Method::Explicit, Method::Implicit] {
            let n = count(model, method, exc);
            assert_eq!(
                n, 0,
                "{name} {method:?}: {n} allocations inside the stepping loop"
            );
        }
    }
    // The exponential method (linear models): its propagators are built in the warm-up.
    let n = count(&linear, Method::Exponential, None);
    assert_eq!(
        n, 0,
        "linear Exponential: {n} allocations inside the stepping loop"
    );
    // A superelement housing with ERP patches and a transfer-vector receiver (its FIR).
    let atv = Model::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/benchmark_superelement_atv.json"
    )))
    .unwrap();
    for method in [Method::Explicit, Method::Exponential] {
        let n = count(&atv, method, None);
        assert_eq!(n, 0, "transfer vectors {method:?}: {n} allocations");
    }
}
