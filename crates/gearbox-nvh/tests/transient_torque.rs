//! Torque-driven models: pinion and gear rotations are states; drive and load torques are
//! inputs; a torque reversal moves the contact through the backlash to the back flank.

mod common;

use common::output_index;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Input, Simulator, SolverOptions};

const RP: f64 = 0.03;
const RG: f64 = 0.0873913;

fn torsional() -> Model {
    let json = format!(
        r#"{{
      "name": "Torsional",
      "coordinates": [
        {{ "name": "gr_pinion", "kind": "rotational", "inertia": 1.0e-3 }},
        {{ "name": "gr_gear", "kind": "rotational", "inertia": 1.0e-2 }}
      ],
      "meshes": [{{
        "name": "gr",
        "pinion": {{ "coordinate": "gr_pinion", "teeth": 23, "base_radius": {RP} }},
        "gear": {{ "coordinate": "gr_gear", "teeth": 67, "base_radius": {RG} }},
        "k_mean": 1.2e9, "damping": 3000.0, "backlash": 1.0e-6
      }}],
      "operating": {{ "drive": "torque", "speed_rpm": 3000.0, "drive_torque": 10.0, "load_torque": {} }}
    }}"#,
        10.0 * RG / RP
    );
    Model::from_json(&json, "torsional").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn torque_driven_model_validates_and_exposes_torque_inputs() {
    let model = torsional();
    let names: Vec<String> = Simulator::input_specs(&model)
        .into_iter()
        .map(|s| s.var.name)
        .collect();
    assert!(
        names.contains(&"op_drive_torque".to_string())
            && names.contains(&"op_load_torque".to_string())
    );
    assert!(!names.contains(&"op_speed".to_string()));
    // The same file speed-driven: the drive holds the pinion at the speed input, the gear is
    // measured from the rigid rotation, and the load torque presses the mesh: its static force
    // is the moment balance of the gear, T_L / r_bg (29.13 N m / 87.39 mm = 333.3 N).
    let text = serde_json::to_string(model.spec())
        .unwrap()
        .replace("\"torque\"", "\"speed\"");
    let speed = Model::from_json(&text, "speed-driven").unwrap_or_else(|e| panic!("{e}"));
    let s = speed.structure();
    assert_eq!(s.held.as_deref(), Some("gr_pinion"));
    assert_eq!(s.names, ["gr_gear"]);
    let sim = Simulator::new(&speed, &SolverOptions::default()).unwrap();
    let force = sim.outputs()[output_index(&speed, "gr_mesh_force")];
    let expected = 10.0 / RP;
    assert!(
        (force - expected).abs() < 1e-9 * expected,
        "static mesh force {force} N, moment balance {expected} N"
    );
    // The speed outputs follow the tooth ratio exactly.
    let wp = sim.outputs()[output_index(&speed, "gr_pinion_speed")];
    let wg = sim.outputs()[output_index(&speed, "gr_gear_speed")];
    assert!((wp - 3000.0).abs() < 1e-12 * 3000.0, "{wp}");
    assert!((wg - 3000.0 * RP / RG).abs() < 1e-12 * wg, "{wg}");
}

#[test]
fn torque_reversal_crosses_the_backlash_to_the_back_flank() {
    let model = torsional();
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let (ic, ie, ir, ien) = (
        output_index(&model, "gr_contact"),
        output_index(&model, "gr_contact_events"),
        output_index(&model, "sol_energy_residual"),
        output_index(&model, "sol_energy"),
    );
    sim.advance_to(0.02).unwrap();
    assert_eq!(sim.outputs()[ic], 1.0, "driven: drive flank");
    let force = sim.outputs()[output_index(&model, "gr_mesh_force")];
    assert!(
        (force - 10.0 / RP).abs() < 1e-3 * 10.0 / RP,
        "static mesh force {force}"
    );
    let events_before = sim.outputs()[ie];
    sim.set_input(Input::DriveTorque, -10.0);
    sim.set_input(Input::LoadTorque, -10.0 * RG / RP);
    sim.advance_to(0.04).unwrap();
    assert_eq!(sim.outputs()[ic], -1.0, "reversed: back flank");
    assert!(
        sim.outputs()[ie] >= events_before + 2.0,
        "through free flight: {} events",
        sim.outputs()[ie]
    );
    let force = sim.outputs()[output_index(&model, "gr_mesh_force")];
    assert!(
        (force + 10.0 / RP).abs() < 1e-3 * 10.0 / RP,
        "reversed mesh force {force}"
    );
    // Energy: rotation (hundreds of J) and mesh energy balance with the torque work.
    let e = sim.outputs()[ien];
    assert!(
        sim.outputs()[ir].abs() < 1e-9 * e,
        "residual {} of {e}",
        sim.outputs()[ir]
    );
    // The drivetrain keeps turning at about the initial speed (torques balance).
    let w = sim.outputs()[output_index(&model, "gr_pinion_v")];
    assert!(
        (w - 3000.0 * std::f64::consts::PI / 30.0).abs() < 1.0,
        "pinion speed {w} rad/s"
    );
}

#[test]
fn shipped_rattle_model_rattles() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/torsional_rattle.json"
    );
    let model = Model::load(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulator::new(&model, &SolverOptions::from_model(&model)).unwrap();
    let ie = output_index(&model, "gr_contact_events");
    let ir = output_index(&model, "sol_energy_residual");
    sim.advance_to(0.05).unwrap();
    let start = sim.outputs()[ie];
    // Past the start transient it keeps rattling.
    sim.advance_to(0.1).unwrap();
    let impacts = sim.outputs()[ie] - start;
    assert!(
        impacts >= 50.0,
        "contact changes from 0.05 to 0.1 s: {impacts}"
    );
    let e = sim.outputs()[output_index(&model, "sol_energy")];
    assert!(sim.outputs()[ir].abs() < 1e-9 * e);
}

#[test]
fn solver_statistics_are_pinned() {
    // Step-control regressions show here: the torque reversal case at default options.
    let model = torsional();
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(0.02).unwrap();
    let s = sim.stats();
    println!("{s:?}");
    assert!((1500..=3000).contains(&s.steps), "{s:?}");
    assert!(s.rejected <= s.steps / 5, "{s:?}");
}
