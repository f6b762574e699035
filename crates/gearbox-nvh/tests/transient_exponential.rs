//! The exponential method (`Method::Exponential`) against independent results: the
//! frequency-domain solution, DOP853 at a much tighter tolerance on a run-up, the energy
//! balance, and its refusal of models that are not linear.

mod common;

use common::*;
use gearbox_nvh::analysis::harmonic::{direct, mesh_order_load};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Input, Method, Simulator, SolverOptions};
use std::f64::consts::PI;

fn exponential(max_step: f64) -> SolverOptions {
    SolverOptions {
        method: Method::Exponential,
        max_step,
        ..SolverOptions::default()
    }
}

/// Column `c` of a run against the reference run: the worst difference and the reference's
/// peak.
fn worst_and_peak<R: AsRef<[f64]>>(run: &[R], reference: &[R], c: usize) -> (f64, f64) {
    let peak = reference
        .iter()
        .map(|x| x.as_ref()[c].abs())
        .fold(0.0, f64::max);
    let worst = run
        .iter()
        .zip(reference)
        .map(|(a, b)| (a.as_ref()[c] - b.as_ref()[c]).abs())
        .fold(0.0, f64::max);
    (worst, peak)
}

/// Column `c` of `run` is within `rel` of the peak of `reference` everywhere (and the peak is
/// not zero).
fn assert_within<R: AsRef<[f64]>>(what: &str, run: &[R], reference: &[R], c: usize, rel: f64) {
    let (worst, peak) = worst_and_peak(run, reference, c);
    println!(
        "{what}: worst difference {:e} of the peak {peak:e}",
        worst / peak
    );
    assert!(
        peak > 0.0 && worst < rel * peak,
        "{what}: {worst:e} vs {peak:e}"
    );
}

fn reference() -> SolverOptions {
    SolverOptions {
        rtol: 1e-11,
        atol: 1e-18,
        max_step: 5e-6,
        ..SolverOptions::default()
    }
}

#[test]
fn steady_panel_amplitude_matches_frequency_domain() {
    let rpm = 3000.0;
    for (label, model) in [
        ("force", Model::benchmark()),
        (
            "TE",
            benchmark_with(|v| {
                let m = &mut v["meshes"][0];
                m["excitation"]["force_amp"] = 0.0.into();
                m["transmission_error"]["harmonics"][0]["amp"] = (100.0 / 1.2e9).into();
            }),
        ),
    ] {
        let s = model.structure();
        let omega = 2.0 * PI * 23.0 * rpm / 60.0;
        let f = mesh_order_load(model.spec(), &s, 1, omega);
        let fd = direct(&s, omega, &f)[s.index_of("hsg_panel").unwrap()].norm();
        let mut sim = Simulator::new(&model, &exponential(5e-5)).unwrap();
        sim.advance_to(0.25).unwrap();
        let idx = output_index(&model, "hsg_panel_u");
        let td = harmonic_amplitude(&mut sim, idx, omega, 20, 32).unwrap();
        let rel = (td - fd) / fd;
        println!("{label}: fd {fd:e} td {td:e} rel {rel:e}");
        // The remaining start transient (415 Hz mode, zeta 0.02, after 0.25 s) is ~1e-6.
        assert!(rel.abs() < 1e-5, "{label}: transient {td:e} vs {fd:e}");
    }
    let model = Model::benchmark();
    let mut sim = Simulator::new(&model, &exponential(1e-4)).unwrap();
    sim.advance_to(0.25).unwrap();
    let omega = 2.0 * PI * 23.0 * rpm / 60.0;
    let idx = output_index(&model, "hsg_panel_u");
    let td = harmonic_amplitude(&mut sim, idx, omega, 20, 32).unwrap();
    assert!(((td - 1.3914e-7) / 1.3914e-7).abs() < 5e-4, "{td:e}");
}

/// Run-up 1000 -> 6000 rpm in 0.2 s through the speed input's derivative, with TE harmonics:
/// every coordinate's displacement against DOP853 at rtol 1e-11.
#[test]
fn run_up_agrees_with_a_tight_explicit_reference() {
    let model = benchmark_with(|v| {
        let m = &mut v["meshes"][0];
        m["transmission_error"]["harmonics"] = serde_json::json!([
            {"amp": 2e-7, "phase": 0.3}, {"amp": 5e-8, "phase": -1.0}
        ]);
        v["operating"]["mesh_load"] = 2000.0.into();
        v["operating"]["speed_rpm"] = 1000.0.into();
    });
    let run = |o: &SolverOptions| {
        let mut sim = Simulator::new(&model, o).unwrap();
        sim.set_input_derivative(Input::Speed, 1, 5000.0 / 0.2);
        let mut u = Vec::new();
        for k in 1..=2000 {
            sim.advance_to(k as f64 * 1e-4).unwrap();
            u.push(sim.outputs()[..12].to_vec());
        }
        (u, sim)
    };
    let (r, _) = run(&reference());
    let error = |e: &[Vec<f64>]| {
        [0, 3, 6, 9]
            .map(|c| {
                let (worst, peak) = worst_and_peak(e, &r, c);
                worst / peak
            })
            .into_iter()
            .fold(0.0, f64::max)
    };
    let explicit = error(&run(&SolverOptions::default()).0);
    println!("DOP853 at the defaults: worst displacement error {explicit:e} of the peak");
    // High order: from 1e-4 to 5e-5 the error drops to the reference's own level (~3e-11,
    // as DOP853 at its defaults).
    let mut errors = Vec::new();
    for h in [1e-4, 5e-5, 2.5e-5] {
        let (e, sim) = run(&exponential(h));
        let worst = error(&e);
        println!("max step {h:e}: worst displacement error {worst:e} of the peak");
        errors.push(worst);
        assert_eq!(sim.stats().rejected, 0);
        assert_eq!(sim.stats().steps, (0.2 / h).round() as u64);
    }
    assert!(errors[0] < 1e-6, "{errors:?}");
    assert!(errors[1] < 1e-10 && errors[2] < 1e-10, "{errors:?}");
    assert!(
        errors[1] < 4.0 * explicit.max(1e-12),
        "{errors:?} vs {explicit:e}"
    );
    assert!(errors[0] / errors[1] > 100.0, "order: {errors:?}");
}

#[test]
fn energy_balances_in_an_undamped_case() {
    let model = benchmark_with(|v| {
        v["rayleigh"] = serde_json::json!({"alpha": 0.0, "beta": 0.0});
        v["meshes"][0]["transmission_error"]["harmonics"][0]["amp"] = 1e-7.into();
    });
    let get = |sim: &Simulator, name: &str| sim.outputs()[output_index(&model, name)];
    let mut sim = Simulator::new(&model, &exponential(5e-5)).unwrap();
    let (mut peak, mut worst): (f64, f64) = (0.0, 0.0);
    for k in 1..=1000 {
        sim.advance_to(k as f64 * 1e-4).unwrap();
        peak = peak.max(get(&sim, "sol_energy").abs());
        worst = worst.max(get(&sim, "sol_energy_residual").abs());
    }
    println!("residual {worst:e} of peak energy {peak:e}");
    assert!(peak > 0.0 && worst < 1e-6 * peak, "{worst:e} vs {peak:e}");
    assert_eq!(get(&sim, "sol_diss_struct"), 0.0);
}

/// Energy terms, receiver pressure and levels against DOP853 at rtol 1e-11 over 0.1 s.
#[test]
fn damped_energy_and_acoustic_outputs_agree_with_the_explicit_method() {
    let model = Model::benchmark();
    let names = [
        "sol_energy",
        "sol_work_ext",
        "sol_diss_struct",
        "sol_diss_mesh",
        "ac_p",
        "ac_spl_fast",
    ];
    let run = |o: &SolverOptions| {
        let mut sim = Simulator::new(&model, o).unwrap();
        (1..=1000)
            .map(|k| {
                sim.advance_to(k as f64 * 1e-4).unwrap();
                names.map(|n| sim.outputs()[output_index(&model, n)])
            })
            .collect::<Vec<_>>()
    };
    let (e, r) = (run(&exponential(5e-5)), run(&reference()));
    for (c, n) in names.iter().enumerate() {
        assert_within(n, &e, &r, c, 1e-5);
    }
}

#[test]
fn one_call_equals_many_calls() {
    let model = Model::benchmark();
    let mut one = Simulator::new(&model, &exponential(5e-5)).unwrap();
    one.advance_to(0.05).unwrap();
    let mut many = Simulator::new(&model, &exponential(5e-5)).unwrap();
    for k in 1..=1000 {
        many.advance_to(k as f64 * 5e-5).unwrap();
    }
    let (a, b) = (&one.state()[..8], &many.state()[..8]);
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= 1e-9 * y.abs().max(1e-12), "{x:e} vs {y:e}");
    }
}

#[test]
fn nonlinear_models_are_refused_with_the_reason() {
    for (edit, what) in [
        (
            Box::new(|v: &mut serde_json::Value| v["meshes"][0]["backlash"] = 1e-5.into())
                as Box<dyn Fn(&mut serde_json::Value)>,
            "mesh 'gr' has backlash",
        ),
        (
            Box::new(|v: &mut serde_json::Value| {
                v["meshes"][0]["stiffness_variation"]["harmonics"][0]["amp"] = 0.1.into()
            }),
            "mesh 'gr' has a time-varying stiffness",
        ),
    ] {
        let model = benchmark_with(edit);
        let err = Simulator::new(&model, &exponential(5e-5)).unwrap_err();
        assert!(err.reason.contains(what), "{}", err.reason);
        assert!(err.reason.contains("exponential method"), "{}", err.reason);
    }
}

/// The cached propagator length travels with the state: a state restored into a fresh
/// simulator (whose first step would see a rounded length) continues bit-identically.
#[test]
fn serialized_state_continues_bit_identically() {
    let model = Model::benchmark();
    let o = exponential(5e-5);
    let mut a = Simulator::new(&model, &o).unwrap();
    let mut t = 0.0;
    for _ in 0..130 {
        t += 1e-4;
        a.advance_to(t).unwrap();
    }
    a.set_input(Input::Speed, 3100.0);
    a.set_input_derivative(Input::Speed, 1, 500.0);
    let bytes = a.to_bytes();
    let mut b = Simulator::new(&model, &o).unwrap();
    b.restore_bytes(&bytes).unwrap();
    for _ in 0..50 {
        t += 1e-4;
        for s in [&mut a, &mut b] {
            s.advance_to(t).unwrap();
        }
        let bits = |s: &Simulator| s.outputs().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "restored state diverged at {t}");
    }
    assert_eq!(a.to_bytes(), b.to_bytes());
}

/// A descriptor (varying stiffness) cannot be given to the exponential method: refused with
/// the reason, and the simulator keeps running on its Fourier series.
#[test]
fn a_descriptor_with_varying_stiffness_is_refused() {
    use gearbox_nvh::excitation::{Descriptor, Excitation};
    let model = Model::benchmark();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/data/spur_23x67_synthetic.json"
    );
    let d = Descriptor::load(std::path::Path::new(path)).unwrap();
    let table = Excitation::from_descriptor(&model.spec().meshes[0], &d).unwrap();
    let mut sim = Simulator::new(&model, &exponential(1e-4)).unwrap();
    let err = sim.set_mesh_excitation(0, &table).unwrap_err();
    assert!(
        err.reason.contains("exponential method") && err.reason.contains("stiffness"),
        "{}",
        err.reason
    );
    let mut reference = Simulator::new(&model, &exponential(1e-4)).unwrap();
    for k in 1..=100 {
        sim.advance_to(k as f64 * 1e-4).unwrap();
        reference.advance_to(k as f64 * 1e-4).unwrap();
    }
    assert_eq!(sim.state(), reference.state());
}

/// Two meshes (each its own excitation column in `B`): against DOP853 at rtol 1e-11.
#[test]
fn two_meshes_agree_with_the_explicit_method() {
    let model = benchmark_with(|v| {
        let mut m2 = v["meshes"][0].clone();
        m2["name"] = "gr_stage2".into();
        m2["pinion"] = serde_json::json!({"coordinate": "hsg_seat", "teeth": 31});
        m2["gear"] = serde_json::json!({"coordinate": "hsg_panel", "teeth": 40});
        m2["k_mean"] = 3.0e8.into();
        m2["excitation"]["force_amp"] = 40.0.into();
        m2["transmission_error"]["harmonics"][0] = serde_json::json!({"amp": 1e-7, "phase": 0.4});
        v["meshes"].as_array_mut().unwrap().push(m2);
    });
    let run = |o: &SolverOptions| {
        let mut sim = Simulator::new(&model, o).unwrap();
        (1..=500)
            .map(|k| {
                sim.advance_to(k as f64 * 1e-4).unwrap();
                sim.state()[..4].to_vec()
            })
            .collect::<Vec<_>>()
    };
    let (e, r) = (run(&exponential(5e-5)), run(&reference()));
    for c in 0..4 {
        assert_within(&format!("coordinate {c}"), &e, &r, c, 1e-9);
    }
}
