//! Drivetrain physics of the generic model (issue 8's regressions), each against a closed form:
//! a free rotation keeps its speed under Rayleigh damping, a drag damper slows it at its rate,
//! a speed drive with a load torque loads the bearings and the linear analyses see them at
//! that load, a two-stage train turns every shaft and mesh at its own ratio, and a torque
//! drive starts at its static operating point.

mod common;

use common::output_index;
use gearbox_nvh::analysis::modes::Modes;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::system::System;
use gearbox_nvh::transient::{Simulator, SolverOptions};

/// Base radius of a 2 mm module, 20 degree gear: proportional to the tooth count.
fn rb(z: u32) -> f64 {
    0.002 * f64::from(z) * (20f64.to_radians()).cos() / 2.0
}

const JP: f64 = 2.0e-4;
const JG: f64 = 3.0e-3;
const KM: f64 = 4.0e8;

/// A torque-driven 31/73 pair; `extra` is spliced into the top-level object.
fn pair(alpha: f64, beta: f64, td: f64, tl: f64, extra: &str) -> Model {
    let json = format!(
        r#"{{
      "name": "Pair",
      "coordinates": [
        {{ "name": "gr_pinion", "kind": "rotational", "inertia": {JP} }},
        {{ "name": "gr_gear", "kind": "rotational", "inertia": {JG} }}
      ],
      "rayleigh": {{ "alpha": {alpha}, "beta": {beta} }},
      "meshes": [{{
        "name": "gr",
        "pinion": {{ "coordinate": "gr_pinion", "teeth": 31, "base_radius": {} }},
        "gear": {{ "coordinate": "gr_gear", "teeth": 73, "base_radius": {} }},
        "k_mean": {KM}
      }}],
      {extra}
      "operating": {{ "drive": "torque", "speed_rpm": 2000.0, "drive_torque": {td}, "load_torque": {tl} }}
    }}"#,
        rb(31),
        rb(73)
    );
    Model::from_json(&json, "pair").unwrap_or_else(|e| panic!("{e}"))
}

fn run(model: &Model, t_end: f64) -> Simulator {
    let mut sim = Simulator::new(model, &SolverOptions::default()).unwrap();
    sim.advance_to(t_end).unwrap();
    sim
}

#[test]
fn rayleigh_damping_does_not_drag_a_free_rotation() {
    let (alpha, beta) = (84.97, 2.864e-6);
    let model = pair(alpha, beta, 0.0, 0.0, "");
    let sim = run(&model, 0.1);
    // Angular momentum is conserved: both gears keep their initial speeds.
    let wp = sim.outputs()[output_index(&model, "gr_pinion_speed")];
    let wg = sim.outputs()[output_index(&model, "gr_gear_speed")];
    assert!((wp - 2000.0).abs() < 1e-9 * 2000.0, "pinion {wp} rpm");
    let wg0 = 2000.0 * 31.0 / 73.0;
    assert!((wg - wg0).abs() < 1e-9 * wg0, "gear {wg} rpm");
    let residual = sim.outputs()[output_index(&model, "sol_energy_residual")];
    let e = sim.outputs()[output_index(&model, "sol_energy")];
    assert!(
        residual.abs() < 1e-9 * e,
        "energy residual {residual} of {e}"
    );
    // Modes: the rigid rotation at zero frequency without damping; the elastic mode at the
    // closed form w^2 = k (r_p^2/J_p + r_g^2/J_g) with the Rayleigh ratio alpha/2w + beta w/2
    // (the mesh damping is beta k_mean).
    let modes = Modes::compute(&model.structure());
    assert_eq!(modes.omega[0], 0.0);
    assert_eq!(modes.damping_ratio[0], 0.0);
    let w = (KM * (rb(31).powi(2) / JP + rb(73).powi(2) / JG)).sqrt();
    assert!(
        (modes.omega[1] - w).abs() < 1e-9 * w,
        "{} vs {w}",
        modes.omega[1]
    );
    let zeta = alpha / (2.0 * w) + beta * w / 2.0;
    let z = modes.damping_ratio[1];
    assert!((z - zeta).abs() < 1e-9 * zeta, "{z} vs {zeta}");
}

#[test]
fn a_drag_damper_slows_the_rotation_at_its_rate() {
    // The documented way to give bearing drag losses: a rotational damper to ground. The
    // train decelerates as one inertia J = J_g + J_p (r_g/r_p)^2 seen at the gear:
    // w(t) = w0 exp(-c t / J).
    let c = 0.02;
    let extra = format!(
        r#""dampers": [{{ "name": "brg_drag", "from": "gr_gear", "to": "ground", "damping": {c} }}],"#
    );
    let model = pair(0.0, 0.0, 0.0, 0.0, &extra);
    let t = 0.1;
    let sim = run(&model, t);
    let wg = sim.outputs()[output_index(&model, "gr_gear_speed")];
    let j = JG + JP * (73.0f64 / 31.0).powi(2);
    let expected = 2000.0 * 31.0 / 73.0 * (-c * t / j).exp();
    assert!(
        (wg - expected).abs() < 1e-4 * expected,
        "{wg} vs {expected}"
    );
    let modes = Modes::compute(&model.structure());
    assert_eq!(modes.omega[0], 0.0);
    assert_eq!(modes.damping_ratio[0], f64::INFINITY);
}

#[test]
fn a_torque_drive_starts_at_its_static_operating_point() {
    // Balanced torques: the mesh carries T_d / r_p from the first instant and stays there.
    let td = 20.0;
    let tl = td * rb(73) / rb(31);
    let model = pair(0.0, 1e-5, td, tl, "");
    let f0 = td / rb(31);
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let i = output_index(&model, "gr_mesh_force");
    assert!(
        (sim.outputs()[i] - f0).abs() < 1e-9 * f0,
        "{}",
        sim.outputs()[i]
    );
    let mut worst: f64 = 0.0;
    for k in 1..=200 {
        sim.advance_to(k as f64 * 1e-4).unwrap();
        worst = worst.max((sim.outputs()[i] - f0).abs());
    }
    assert!(worst < 1e-6 * f0, "mesh force strays {worst} N from {f0} N");
    // Unbalanced torques accelerate the train; the start includes that inertia (d'Alembert):
    // F = (T_l/J_g + T_d r_p/(J_p r_g)) / (r_g/J_g + r_p^2/(J_p r_g)).
    let model = pair(0.0, 1e-5, td, 0.0, "");
    let (rp, rg) = (rb(31), rb(73));
    let f = (td * rp / (JP * rg)) / (rg / JG + rp * rp / (JP * rg));
    let sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let got = sim.outputs()[i];
    assert!((got - f).abs() < 1e-9 * f, "{got} vs {f}");
}

/// Speed-driven gear on a radial bearing with clearance along the line of action; the pinion is
/// the held input.
fn bearing_model(load_torque: f64) -> Model {
    let json = format!(
        r#"{{
      "name": "Seat",
      "coordinates": [
        {{ "name": "gr_pinion", "kind": "rotational", "inertia": {JP} }},
        {{ "name": "gr_gear", "kind": "rotational", "inertia": {JG} }},
        {{ "name": "gr_gear_y", "kind": "translational", "mass": 1.5 }}
      ],
      "meshes": [{{
        "name": "gr",
        "pinion": {{ "coordinate": "gr_pinion", "teeth": 31, "base_radius": {rp} }},
        "gear": {{ "coordinate": "gr_gear", "teeth": 73, "base_radius": {rg} }},
        "line_of_action": [
          {{ "coordinate": "gr_pinion", "factor": {rp} }},
          {{ "coordinate": "gr_gear", "factor": -{rg} }},
          {{ "coordinate": "gr_gear_y", "factor": -1.0 }}
        ],
        "k_mean": {KM}, "damping": 100.0
      }}],
      "bearings": [{{ "name": "brg_gear", "from": "gr_gear_y", "to": "ground",
        "stiffness": 2.0e8, "clearance": 5.0e-6 }}],
      "operating": {{ "drive": "speed", "speed_rpm": 3000.0, "load_torque": {load_torque} }}
    }}"#,
        rp = rb(31),
        rg = rb(73)
    );
    Model::from_json(&json, "seat").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_speed_drive_with_load_torque_loads_the_bearings() {
    let tl = 30.0;
    let model = bearing_model(tl);
    // Both operating values are inputs a master drives: the speed and the load torque.
    let inputs: Vec<String> = Simulator::input_specs(&model)
        .into_iter()
        .map(|s| s.var.name)
        .collect();
    assert!(inputs.iter().any(|n| n == "op_speed"), "{inputs:?}");
    assert!(inputs.iter().any(|n| n == "op_load_torque"), "{inputs:?}");
    let sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    // Moment balance of the gear: the mesh and the bearing carry T_l / r_g.
    let f = tl / rb(73);
    let fm = sim.outputs()[output_index(&model, "gr_mesh_force")];
    let fb = sim.outputs()[output_index(&model, "brg_gear_force")];
    assert!((fm - f).abs() < 1e-9 * f, "mesh {fm} N vs {f} N");
    assert!((fb.abs() - f).abs() < 1e-9 * f, "bearing {fb} N vs {f} N");
    // The linear analyses see the bearing closed: the 2-DOF closed form
    // det(K - w^2 M) = 0 with K = k_m g g^T + diag(0, k_b), M = diag(J_g, m).
    let (kb, m, r) = (2.0e8, 1.5, rb(73));
    let (k11, k12, k22) = (KM * r * r, KM * r, KM + kb);
    let (a, b, c) = (JG * m, -(k11 * m + k22 * JG), k11 * k22 - k12 * k12);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let expected = [
        ((-b - disc) / (2.0 * a)).sqrt(),
        ((-b + disc) / (2.0 * a)).sqrt(),
    ];
    let modes = Modes::compute(&model.structure());
    for (w, e) in modes.omega.iter().zip(expected) {
        assert!((w - e).abs() < 1e-9 * e, "{w} vs {e}");
    }
    // Unloaded, the bearing stays inside its clearance: the linear model has no support there
    // (the gear rolls along the line of action at zero frequency), as the transient sees it.
    let open = Modes::compute(&bearing_model(0.0).structure());
    assert_eq!(open.omega[0], 0.0);
    let fb0 = Simulator::new(&bearing_model(0.0), &SolverOptions::default())
        .unwrap()
        .outputs()[output_index(&model, "brg_gear_force")];
    assert_eq!(fb0, 0.0);
}

/// Two stages 20/60 and 15/45 on three torsional coordinates (the intermediate shaft carries
/// gear 1 and pinion 2).
fn two_stage(drive: &str, td: f64, tl: f64) -> Model {
    let json = format!(
        r#"{{
      "name": "TwoStage",
      "coordinates": [
        {{ "name": "sh_in", "kind": "rotational", "inertia": 1.0e-4 }},
        {{ "name": "sh_mid", "kind": "rotational", "inertia": 2.0e-3 }},
        {{ "name": "sh_out", "kind": "rotational", "inertia": 1.0e-2 }}
      ],
      "rayleigh": {{ "beta": 1.0e-5 }},
      "meshes": [
        {{ "name": "gr_s1",
          "pinion": {{ "coordinate": "sh_in", "teeth": 20, "base_radius": {} }},
          "gear": {{ "coordinate": "sh_mid", "teeth": 60, "base_radius": {} }},
          "k_mean": 3.0e8 }},
        {{ "name": "gr_s2",
          "pinion": {{ "coordinate": "sh_mid", "teeth": 15, "base_radius": {} }},
          "gear": {{ "coordinate": "sh_out", "teeth": 45, "base_radius": {} }},
          "k_mean": 5.0e8 }}
      ],
      "operating": {{ "drive": "{drive}", "speed_rpm": 3000.0, "drive_torque": {td}, "load_torque": {tl} }}
    }}"#,
        rb(20),
        rb(60),
        rb(15),
        rb(45)
    );
    Model::from_json(&json, "two-stage").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_two_stage_train_turns_every_shaft_and_mesh_at_its_ratio() {
    let ratio = (20.0 / 60.0) * (15.0 / 45.0);
    for drive in ["speed", "torque"] {
        let (td, tl) = (5.0, 45.0);
        let model = two_stage(drive, td, tl);
        let sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
        let out = sim.outputs()[output_index(&model, "sh_out_speed")];
        assert!(
            (out - 3000.0 * ratio).abs() < 1e-12 * 3000.0 * ratio,
            "{drive}: output {out} rpm"
        );
        // The load torque acts on the output shaft: each stage carries its moment balance.
        let f1 = sim.outputs()[output_index(&model, "gr_s1_mesh_force")];
        let f2 = sim.outputs()[output_index(&model, "gr_s2_mesh_force")];
        let (e1, e2) = (tl * ratio * 3.0 / rb(60), tl / rb(45));
        assert!((f1 - e1).abs() < 1e-8 * e1, "{drive}: stage 1 {f1} vs {e1}");
        assert!((f2 - e2).abs() < 1e-8 * e2, "{drive}: stage 2 {f2} vs {e2}");
        // Stage 2's mesh phase advances 15 teeth per turn of the intermediate shaft, which
        // turns a third of the input.
        let sys = System::new(&model, 1e-8, 1e-14);
        let mut y = vec![0.0; sys.layout.len];
        match sys.layout.theta {
            Some(it) => y[it] = 1.0,
            None => {
                for (i, r) in sys.ratio.iter().enumerate() {
                    y[i] = *r;
                }
            }
        }
        let (phi2, _) = sys.phase(1, 0.0, &y);
        assert!((phi2 - 5.0).abs() < 1e-12, "{drive}: stage 2 phase {phi2}");
    }
    // Through a run-up under speed drive the shaft speeds keep the ratio (rigid kinematics
    // plus the small elastic windup of the acceleration).
    let model = two_stage("speed", 0.0, 0.0);
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let io = output_index(&model, "sh_out_speed");
    for k in 1..=50 {
        let t = k as f64 * 1e-3;
        let speed = gearbox_nvh::transient::Input::Speed;
        sim.set_input(speed, 3000.0 + 2.0e4 * (t - 1e-3));
        sim.set_input_derivative(speed, 1, 2.0e4);
        sim.advance_to(t).unwrap();
    }
    let w_in = 3000.0 + 2.0e4 * 0.05;
    let out = sim.outputs()[io];
    assert!(
        (out - w_in * ratio).abs() < 1e-3 * w_in * ratio,
        "run-up: {out} vs {}",
        w_in * ratio
    );
}

#[test]
fn a_split_path_shares_the_load_by_its_stiffness() {
    // A pinion drives two gears that reach one output shaft through torsional springs k_a, k_b.
    // Each path is the mesh (k_m r_g^2 at the gear) in series with its spring, and the output
    // torque splits in proportion to the path stiffnesses: share_i = 2 K_i / (K_a + K_b).
    let (ka, kb, km, t) = (2.0e4, 6.0e4, 3.0e8, 40.0);
    let json = format!(
        r#"{{
      "name": "Split",
      "coordinates": [
        {{ "name": "sh_in", "kind": "rotational", "inertia": 1.0e-4 }},
        {{ "name": "sh_a", "kind": "rotational", "inertia": 1.0e-3 }},
        {{ "name": "sh_b", "kind": "rotational", "inertia": 1.0e-3 }},
        {{ "name": "sh_out", "kind": "rotational", "inertia": 1.0e-2 }}
      ],
      "springs": [
        {{ "name": "sh_ka", "from": "sh_a", "to": "sh_out", "stiffness": {ka} }},
        {{ "name": "sh_kb", "from": "sh_b", "to": "sh_out", "stiffness": {kb} }}
      ],
      "meshes": [
        {{ "name": "gr_a", "group": "pg_split", "k_mean": {km},
          "pinion": {{ "coordinate": "sh_in", "teeth": 20, "base_radius": {rp} }},
          "gear": {{ "coordinate": "sh_a", "teeth": 40, "base_radius": {rg} }} }},
        {{ "name": "gr_b", "group": "pg_split", "k_mean": {km},
          "pinion": {{ "coordinate": "sh_in", "teeth": 20, "base_radius": {rp} }},
          "gear": {{ "coordinate": "sh_b", "teeth": 40, "base_radius": {rg} }} }}
      ],
      "operating": {{ "drive": "speed", "speed_rpm": 1500.0, "load_torque": {t}, "output": "sh_out" }}
    }}"#,
        rp = rb(20),
        rg = rb(40)
    );
    let model = Model::from_json(&json, "split").unwrap_or_else(|e| panic!("{e}"));
    let sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let path = |k: f64| 1.0 / (1.0 / (km * rb(40).powi(2)) + 1.0 / k);
    let (pa, pb) = (path(ka), path(kb));
    for (name, p) in [
        ("pg_split_load_share[1]", pa),
        ("pg_split_load_share[2]", pb),
    ] {
        let share = sim.outputs()[output_index(&model, name)];
        let expected = 2.0 * p / (pa + pb);
        assert!(
            (share - expected).abs() < 1e-9,
            "{name}: {share} vs {expected}"
        );
    }
    let fa = sim.outputs()[output_index(&model, "gr_a_mesh_force")];
    let expected = t * pa / (pa + pb) / rb(40);
    assert!(
        (fa - expected).abs() < 1e-9 * expected,
        "{fa} vs {expected}"
    );
    let residual = sim.outputs()[output_index(&model, "sol_static_residual")];
    assert!(residual < 1e-12, "static residual {residual}");
}
