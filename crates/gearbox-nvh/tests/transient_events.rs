//! Contact events against analytic impact times, and the mesh states around them.

mod common;

use common::output_index;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};

const B: f64 = 1e-4;
const W: f64 = 1000.0; // sqrt(k1/m1)

/// Pinion on a spring to ground (m = 1 kg, k = 1e6 N/m), gear on its own spring, free flight
/// in a backlash of B, no damping: until contact the pinion oscillates exactly harmonically and
/// the gear stays at rest.
fn gap_model() -> Model {
    let json = format!(
        r#"{{
      "name": "Gap",
      "coordinates": [
        {{ "name": "gr_pinion", "kind": "translational", "mass": 1.0 }},
        {{ "name": "gr_gear", "kind": "translational", "mass": 2.0 }}
      ],
      "springs": [
        {{ "name": "brg_p", "from": "gr_pinion", "to": "ground", "stiffness": 1.0e6 }},
        {{ "name": "brg_g", "from": "gr_gear", "to": "ground", "stiffness": 3.0e6 }}
      ],
      "meshes": [{{
        "name": "gr",
        "pinion": {{ "coordinate": "gr_pinion", "teeth": 20 }},
        "gear": {{ "coordinate": "gr_gear", "teeth": 40 }},
        "k_mean": 1.0e8, "damping": 0.0, "backlash": {B}
      }}],
      "operating": {{ "speed_rpm": 1000.0 }}
    }}"#
    );
    Model::from_json(&json, "gap").unwrap()
}

/// x1(t) = -B/2 cos(wt) + v0/w sin(wt); returns the first time x1 reaches `level`.
fn analytic_contact(v0: f64, level: f64) -> f64 {
    let x = |t: f64| -0.5 * B * (W * t).cos() + v0 / W * (W * t).sin() - level;
    let (mut a, mut b) = (0.0, 0.0);
    while (x(b) > 0.0) == (x(0.0) > 0.0) {
        a = b;
        b += 1e-6;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (x(m) > 0.0) == (x(a) > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

fn run_to_first_event(v0: f64, t_probe: f64) -> (Simulator, f64) {
    let model = gap_model();
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.set_initial_state(&[-0.5 * B, 0.0], &[v0, 0.0]).unwrap();
    assert_eq!(sim.outputs()[output_index(&model, "gr_contact")], 0.0);
    sim.advance_to(t_probe).unwrap();
    let (t_ev, elem) = sim.last_event().expect("an event");
    assert_eq!(elem, 0);
    (sim, t_ev)
}

/// The event time `t_ev` is the analytic `exact` to 1e-11 s.
fn assert_event_time(t_ev: f64, exact: f64) {
    println!("event error {:e}", t_ev - exact);
    assert!(
        (t_ev - exact).abs() < 1e-11,
        "event at {t_ev}, analytic {exact}, error {:e}",
        t_ev - exact
    );
}

#[test]
fn drive_flank_contact_time_is_analytic() {
    let v0 = 0.1;
    let exact = (B * W / (2.0 * v0)).atan() / W;
    assert!((exact - analytic_contact(v0, 0.0)).abs() < 1e-15);
    let (sim, t_ev) = run_to_first_event(v0, exact + 2e-5);
    assert_event_time(t_ev, exact);
    let model = gap_model();
    assert_eq!(sim.outputs()[output_index(&model, "gr_contact")], 1.0);
    assert_eq!(
        sim.outputs()[output_index(&model, "gr_contact_events")],
        1.0
    );
    assert_eq!(sim.stats().events, 1);
}

#[test]
fn back_flank_contact_time_is_analytic() {
    let v0 = -0.3;
    let exact = analytic_contact(v0, -B);
    let (sim, t_ev) = run_to_first_event(v0, exact + 2e-5);
    assert_event_time(t_ev, exact);
    assert_eq!(
        sim.outputs()[output_index(&gap_model(), "gr_contact")],
        -1.0
    );
}

#[test]
fn no_event_is_stepped_across() {
    // Bouncing between the flanks: every change is counted and the free-flight force is zero.
    let model = gap_model();
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.set_initial_state(&[-0.5 * B, 0.0], &[2.0, 0.0])
        .unwrap();
    let (ic, ie, iff) = (
        output_index(&model, "gr_contact"),
        output_index(&model, "gr_contact_events"),
        output_index(&model, "gr_mesh_force"),
    );
    let mut changes = 0;
    let mut last = 0.0;
    for k in 1..=20000 {
        sim.advance_to(k as f64 * 1e-7).unwrap();
        let c = sim.outputs()[ic];
        if c != last {
            changes += 1;
            last = c;
        }
        if c == 0.0 {
            assert_eq!(sim.outputs()[iff], 0.0);
        }
    }
    let counted = sim.outputs()[ie];
    assert!(counted >= 4.0, "{counted} events");
    // Sampling at 1e-7 s sees every contact phase here (contacts last ~1e-4 s).
    assert_eq!(f64::from(changes), counted);
}
