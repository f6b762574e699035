//! Solver properties: resumability, serialized state, agreement of independent methods on a
//! backlash case with contact loss.

mod common;

use common::*;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Input, Method, Simulator, SolverOptions};
use std::f64::consts::PI;

const BACKLASH: f64 = 1e-7;
const F0: f64 = 100.0;
const FORCE: f64 = 300.0;

fn backlash_model() -> Model {
    benchmark_with(|v| {
        v["meshes"][0]["backlash"] = BACKLASH.into();
        v["meshes"][0]["excitation"]["force_amp"] = FORCE.into();
        v["operating"]["mesh_load"] = F0.into();
    })
}

fn panel_u(sim: &Simulator) -> f64 {
    sim.outputs()[output_index(sim.model(), "hsg_panel_u")]
}

#[test]
fn one_call_or_ten_thousand_give_the_same_state() {
    let model = backlash_model();
    let mut one = Simulator::new(&model, &SolverOptions::default()).unwrap();
    one.advance_to(0.1).unwrap();
    let mut many = Simulator::new(&model, &SolverOptions::default()).unwrap();
    for k in 1..=10_000 {
        many.advance_to(k as f64 * 1e-5).unwrap();
    }
    assert!(
        one.stats().events > 100,
        "contact loss happens: {:?}",
        one.stats()
    );
    assert_eq!(one.time(), 0.1);
    assert!((many.time() - 0.1).abs() < 1e-15);
    let n = model.structure().dof();
    // Same to the integration tolerance (the step sequences differ at the call boundaries).
    let scale_q = 1e-6;
    for i in 0..n {
        let (a, b) = (one.state()[i], many.state()[i]);
        assert!((a - b).abs() < 1e-4 * scale_q, "q[{i}]: {a:e} vs {b:e}");
    }
    let ie = output_index(&model, "gr_contact_events");
    assert_eq!(one.outputs()[ie], many.outputs()[ie]);
}

#[test]
fn serialized_state_continues_bit_identically() {
    let model = backlash_model();
    let mut a = Simulator::new(&model, &SolverOptions::default()).unwrap();
    a.advance_to(0.013).unwrap();
    a.set_input(Input::Speed, 3100.0);
    a.set_input_derivative(Input::Speed, 1, 500.0);
    let bytes = a.to_bytes();
    let mut b = Simulator::new(&model, &SolverOptions::default()).unwrap();
    b.restore_bytes(&bytes).unwrap();
    let mut c = a.clone();
    for k in 1..=50 {
        let t = 0.013 + k as f64 * 1e-4;
        for s in [&mut a, &mut b, &mut c] {
            s.advance_to(t).unwrap();
        }
        let bits = |s: &Simulator| s.outputs().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "restored state diverged at {t}");
        assert_eq!(bits(&a), bits(&c), "cloned state diverged at {t}");
    }
    assert_eq!(a.to_bytes(), b.to_bytes());
}

#[test]
fn bad_state_bytes_are_refused_and_change_nothing() {
    let model = backlash_model();
    let mut a = Simulator::new(&model, &SolverOptions::default()).unwrap();
    a.advance_to(0.001).unwrap();
    let bytes = a.to_bytes();
    let before = a.to_bytes();
    assert!(a.restore_bytes(&bytes[..bytes.len() - 3]).is_err());
    assert!(a.restore_bytes(b"nonsense").is_err());
    let mut other = Simulator::new(&Model::benchmark(), &SolverOptions::default()).unwrap();
    let err = other.restore_bytes(&bytes).unwrap_err();
    assert!(err.reason.contains("different model"), "{}", err.reason);
    assert_eq!(a.to_bytes(), before);
}

/// Independent reference: the benchmark equations written out here, integrated by classical
/// RK4 at a fixed step of 1e-8 s (no event location: the error of stepping across a contact
/// change is O(h^2) per event at this step).
fn rk4_reference(t_end: f64) -> [f64; 8] {
    let m = [1.8, 2.4, 12.0, 25.0];
    let (k1, kg, k23, k34, k4) = (3.0e8, 1.2e9, 2.0e8, 4.0e8, 1.5e8);
    let (alpha, beta) = (84.97, 2.864e-6);
    let ks = [
        [k1, 0.0, 0.0, 0.0],
        [0.0, k23, -k23, 0.0],
        [0.0, -k23, k23 + k34, -k34],
        [0.0, 0.0, -k34, k34 + k4],
    ];
    let cm = beta * kg;
    let wm = 23.0 * 3000.0 * PI / 30.0;
    let f = |t: f64, y: &[f64; 8]| {
        let (q, v) = (&y[..4], &y[4..]);
        let x = q[0] - q[1];
        let xd = v[0] - v[1];
        let fm = if x > 0.0 {
            (kg * x + cm * xd).max(0.0)
        } else if x < -BACKLASH {
            (kg * (x + BACKLASH) + cm * xd).min(0.0)
        } else {
            0.0
        };
        let fe = F0 + FORCE * (wm * t).cos();
        let mut d = [0.0; 8];
        for i in 0..4 {
            d[i] = v[i];
            let mut s = 0.0;
            for j in 0..4 {
                s += ks[i][j] * q[j]
                    + (beta * ks[i][j] + if i == j { alpha * m[i] } else { 0.0 }) * v[j];
            }
            let ext = match i {
                0 => fe - fm,
                1 => fm - fe,
                _ => 0.0,
            };
            d[4 + i] = (ext - s) / m[i];
        }
        d
    };
    // Static equilibrium on the drive flank as the simulator starts: solve K_total q = G F0.
    let kt = nalgebra::Matrix4::new(
        k1 + kg,
        -kg,
        0.0,
        0.0,
        -kg,
        k23 + kg,
        -k23,
        0.0,
        0.0,
        -k23,
        k23 + k34,
        -k34,
        0.0,
        0.0,
        -k34,
        k34 + k4,
    );
    let q0 = kt
        .lu()
        .solve(&nalgebra::Vector4::new(F0, -F0, 0.0, 0.0))
        .unwrap();
    let mut y = [q0[0], q0[1], q0[2], q0[3], 0.0, 0.0, 0.0, 0.0];
    let h = 1e-8;
    let steps = (t_end / h).round() as usize;
    let add = |y: &[f64; 8], k: &[f64; 8], s: f64| {
        let mut o = *y;
        for i in 0..8 {
            o[i] += s * k[i];
        }
        o
    };
    for n in 0..steps {
        let t = n as f64 * h;
        let a = f(t, &y);
        let b = f(t + 0.5 * h, &add(&y, &a, 0.5 * h));
        let c = f(t + 0.5 * h, &add(&y, &b, 0.5 * h));
        let d = f(t + h, &add(&y, &c, h));
        for i in 0..8 {
            y[i] += h / 6.0 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i]);
        }
    }
    y
}

#[test]
fn explicit_implicit_and_fine_rk4_agree_with_contact_loss() {
    let t_end = 0.01;
    let reference = rk4_reference(t_end);
    let model = backlash_model();
    let amplitude = 2e-7; // order of the mesh deflection here
    for (method, rtol, tol) in [
        (Method::Explicit, 1e-8, 1e-5),
        (Method::Implicit, 1e-7, 1e-3),
    ] {
        let opts = SolverOptions {
            method,
            rtol,
            ..SolverOptions::default()
        };
        let mut sim = Simulator::new(&model, &opts).unwrap();
        sim.advance_to(t_end).unwrap();
        assert!(
            sim.stats().events >= 10,
            "{method:?}: contact loss expected, {:?}",
            sim.stats()
        );
        let y = sim.state();
        for i in 0..4 {
            let err = (y[i] - reference[i]).abs() / amplitude;
            println!("{method:?} q[{i}] rel {err:e}");
            assert!(
                err < tol,
                "{method:?} q[{i}] = {:e}, rk4 {:e}, rel {err:e}",
                y[i],
                reference[i]
            );
        }
        println!("{method:?}: {:?}, panel {:e}", sim.stats(), panel_u(&sim));
    }
}

#[test]
fn ramp_phase_is_the_exact_integral_of_the_speed_input() {
    let model = Model::benchmark();
    let mut sim = Simulator::new(
        &model.with_parameter("op_speed", 1000.0).unwrap(),
        &SolverOptions::default(),
    )
    .unwrap();
    sim.set_input_derivative(Input::Speed, 1, 2500.0);
    for k in 1..=3000 {
        sim.advance_to(k as f64 * 1e-4).unwrap();
    }
    // Speed steps to 4000 rpm at 0.3 s, constant after that.
    sim.set_input(Input::Speed, 4000.0);
    sim.advance_to(0.5).unwrap();
    let theta = sim.state()[2 * model.structure().dof()];
    let exact = (1000.0 * 0.3 + 1250.0 * 0.09 + 4000.0 * 0.2) * PI / 30.0;
    assert!(
        (theta - exact).abs() < 1e-12 * exact,
        "theta {theta} vs {exact}"
    );
    assert!((sim.input(Input::Speed) - 4000.0).abs() < 1e-12);
}

#[test]
fn implicit_method_takes_large_steps_on_a_stiff_model() {
    // A stiff, heavily damped stub on the panel (eigenvalue about -3e8 1/s): explicit steps are
    // limited by stability, the L-stable TR-BDF2 steps at the accuracy of the panel response.
    let model = benchmark_with(|v| {
        v["coordinates"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({ "name": "hsg_stub", "kind": "translational", "mass": 0.01 }));
        v["springs"].as_array_mut().unwrap().push(serde_json::json!({ "name": "hsg_kstub", "from": "hsg_panel", "to": "hsg_stub", "stiffness": 1e12 }));
    });
    let t_end = 0.005;
    let run = |method, rtol| {
        let mut sim = Simulator::new(
            &model,
            &SolverOptions {
                method,
                rtol,
                ..SolverOptions::default()
            },
        )
        .unwrap();
        sim.advance_to(t_end).unwrap();
        (panel_u(&sim), sim.stats().steps)
    };
    let (u_exp, steps_exp) = run(Method::Explicit, 1e-8);
    let (u_imp, steps_imp) = run(Method::Implicit, 1e-7);
    println!("explicit {steps_exp} steps, implicit {steps_imp}; u {u_exp:e} {u_imp:e}");
    assert!(
        steps_exp > 20 * steps_imp,
        "explicit {steps_exp} steps, implicit {steps_imp}"
    );
    assert!(
        (u_imp - u_exp).abs() < 1e-4 * 1.4e-7,
        "panel u: implicit {u_imp:e}, explicit {u_exp:e}"
    );
}
