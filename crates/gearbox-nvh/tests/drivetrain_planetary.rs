//! Planetary stage: the modal structure of Lin and Parker (J. Vib. Acoust. 1999) for equally
//! spaced planets, and static load sharing with and without a planet position error.

mod common;

use gearbox_nvh::analysis::modes::Modes;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use serde_json::Value;

fn stage_with(edit: impl FnOnce(&mut Value)) -> Model {
    let path = format!(
        "{}/../../models/planetary_4p.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut v["drivetrain"]["planetary"][0]);
    Model::from_json(&v.to_string(), "planetary").unwrap_or_else(|e| panic!("{e}"))
}

#[derive(Debug, PartialEq, Clone, Copy)]
enum Kind {
    Rotational,
    Translational,
    Planet,
    /// The stage does not move (lateral modes of the shafts, joined to it in torsion only).
    Shaft,
}

/// Kinetic-energy shares of a mass-normalised mode: stage, central rotation (with the shafts'
/// torsion), central translation.
fn classify(names: &[String], m: &[f64], phi: &[f64]) -> Kind {
    let share = |keep: &dyn Fn(&str) -> bool| -> f64 {
        (0..names.len())
            .filter(|&j| keep(&names[j]))
            .map(|j| m[j] * phi[j] * phi[j])
            .sum()
    };
    let central = ["pg_sun", "pg_ring", "pg_carrier"];
    let is_central = |n: &str| central.iter().any(|c| n.starts_with(c));
    let translation = |n: &str| n.ends_with("_x") || n.ends_with("_y");
    let stage = share(&|n| n.starts_with("pg_"));
    let c_trans = share(&|n| is_central(n) && translation(n));
    let c_rot = share(&|n| (is_central(n) && !translation(n)) || n == "sh_out" || n == "sh_in");
    let tiny = 1e-9;
    match (stage < tiny, c_trans < tiny, c_rot < tiny) {
        (true, _, _) => Kind::Shaft,
        (false, true, false) => Kind::Rotational,
        (false, false, true) => Kind::Translational,
        (false, true, true) => Kind::Planet,
        (false, false, false) => panic!("mode with central rotation and translation"),
    }
}

/// Clusters of equal frequencies (relative 1e-7) with their kinds.
fn clusters(model: &Model) -> Vec<(usize, Kind)> {
    let s = model.structure();
    let modes = Modes::compute(&s);
    let m: Vec<f64> = (0..s.dof()).map(|j| s.m[(j, j)]).collect();
    let mut out: Vec<(usize, Kind, f64)> = Vec::new();
    for i in 0..modes.len() {
        let phi: Vec<f64> = modes.shapes.column(i).iter().copied().collect();
        let kind = classify(&s.names, &m, &phi);
        let w = modes.omega[i];
        match out.last_mut() {
            Some((n, k, w0)) if (w - *w0).abs() <= 1e-7 * w && kind != Kind::Shaft => {
                assert_eq!(*k, kind, "a degenerate pair of mixed kinds at {w} rad/s");
                *n += 1;
            }
            _ => out.push((1, kind, w)),
        }
    }
    out.into_iter()
        .filter(|c| c.1 != Kind::Shaft)
        .map(|(n, k, _)| (n, k))
        .collect()
}

fn check_structure(planets: usize) {
    let model = stage_with(|st| st["planets"]["count"] = planets.into());
    let c = clusters(&model);
    let count = |kind: Kind| c.iter().filter(|x| x.1 == kind).count();
    for (n, kind) in &c {
        let expected = match kind {
            Kind::Rotational => 1,
            Kind::Translational => 2,
            Kind::Planet => planets - 3,
            Kind::Shaft => unreachable!(),
        };
        assert_eq!(*n, expected, "{planets} planets: {kind:?} multiplicity");
    }
    // 3 DOF per planet and per central member (the fixed ring has no rotation, the output
    // shaft adds one): 6 rotational modes, 6 translational pairs, 3 planet-mode frequencies.
    assert_eq!(count(Kind::Rotational), 6, "{planets} planets: {c:?}");
    assert_eq!(count(Kind::Translational), 6, "{planets} planets: {c:?}");
    let planet_modes = if planets > 3 { 3 } else { 0 };
    assert_eq!(
        count(Kind::Planet),
        planet_modes,
        "{planets} planets: {c:?}"
    );
}

#[test]
fn four_planets_rotational_translational_and_planet_modes() {
    check_structure(4);
}

#[test]
fn three_and_five_planets_have_the_same_structure() {
    check_structure(3);
    check_structure(5);
}

/// Static sun-mesh forces of all planets, TE switched off; stiff central supports and pins
/// when `rigid` (the hand calculation's assumption).
fn sun_forces(errors: Option<Vec<f64>>, rigid: bool) -> (Model, Vec<f64>) {
    let model = stage_with(|st| {
        for mesh in ["sun_mesh", "ring_mesh"] {
            st[mesh]["transmission_error"] = serde_json::json!({});
        }
        if rigid {
            for m in ["sun", "ring", "carrier"] {
                st[m]["radial_support"] = 1e13.into();
            }
            st["planets"]["pin_radial"] = 1e13.into();
            st["planets"]["pin_tangential"] = 1e13.into();
        }
        if let Some(e) = errors {
            st["planets"]["position_errors"] = e.into();
        }
    });
    let sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let f = (1..=4)
        .map(|k| sim.outputs()[common::output_index(&model, &format!("gr_pg_sun{k}_mesh_force"))])
        .collect();
    (model, f)
}

/// r_b,s + r_b,r: the carrier torque per unit planet mesh force.
fn arm() -> f64 {
    1.5e-3 * (36.0 + 84.0) / 2.0 * 20f64.to_radians().cos()
}

#[test]
fn equal_load_sharing_without_errors() {
    let (model, f) = sun_forces(None, false);
    let each = model.spec().operating.load_torque / (4.0 * arm());
    for (k, fk) in f.iter().enumerate() {
        assert!(
            (fk - each).abs() <= 1e-9 * each,
            "planet {}: {fk} vs {each}",
            k + 1
        );
    }
}

#[test]
fn a_tangential_pin_error_shifts_the_load_by_the_hand_calculation() {
    // Rigid pins and supports: planet k's path is sun mesh and ring mesh in series,
    // F_k = k_eq (D - 2 cos(alpha) e_k), so F_k - mean = -2 cos(alpha) k_eq (e_k - mean(e)).
    let e1 = 1e-6;
    let (model, f) = sun_forces(Some(vec![e1, 0.0, 0.0, 0.0]), true);
    let k_eq = 5e8 * 5e8 / (5e8 + 5e8);
    let shift = 2.0 * 20f64.to_radians().cos() * k_eq * e1;
    let each = model.spec().operating.load_torque / (4.0 * arm());
    let expected = [
        each - shift * 0.75,
        each + shift * 0.25,
        each + shift * 0.25,
        each + shift * 0.25,
    ];
    // The stage's load-share outputs are the same forces over their mean.
    let sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let mean = expected.iter().sum::<f64>() / 4.0;
    for (k, e) in expected.iter().enumerate() {
        let name = format!("pg_load_share[{}]", k + 1);
        let share = sim.outputs()[common::output_index(&model, &name)];
        assert!(
            (share - e / mean).abs() < 1e-3 * shift / mean,
            "{name}: {share}"
        );
    }
    for k in 0..4 {
        let err = (f[k] - expected[k]).abs() / shift;
        assert!(
            err < 1e-3,
            "planet {}: {} vs {} ({err:.2e} of the shift)",
            k + 1,
            f[k],
            expected[k]
        );
    }
    assert!(
        f.iter().all(|&x| x > 0.0),
        "every planet keeps contact: {f:?}"
    );
}
