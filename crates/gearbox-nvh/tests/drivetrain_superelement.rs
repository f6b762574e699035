//! A drivetrain file whose housing points are nodes of a superelement (docs/drivetrain.md,
//! "Bearings and housings"): the shipped two-stage helical gearbox with its two lumped housing
//! points and their mounts written instead as a 6-DOF superelement (the same masses, mount
//! stiffnesses and dampers as matrices) has the lumped file's modes and order response.

use gearbox_nvh::analysis::modes::Modes;
use gearbox_nvh::analysis::sweep::OrderEvaluator;
use gearbox_nvh::model::Model;
use nalgebra::{DMatrix, DVector};
use serde_json::json;
use std::path::PathBuf;
use test_support::housing::write_symmetric_mtx;

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/ev_two_stage_helical.json"
);

fn lumped() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap()
}

/// The same gearbox with the housing as superelement `hsg` (grid 1 front, grid 2 rear).
fn on_superelement(edit: impl FnOnce(&mut serde_json::Value)) -> Result<Model, String> {
    // A directory per call: the tests run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("drivetrain_se_{k}"));
    std::fs::create_dir_all(&dir).unwrap();
    let diag = |v: [f64; 6]| DMatrix::from_diagonal(&DVector::from_row_slice(&v));
    write_symmetric_mtx(&dir.join("m.mtx"), &diag([6.0, 6.0, 6.0, 5.0, 5.0, 5.0]));
    write_symmetric_mtx(&dir.join("k.mtx"), &diag([6e7, 6e7, 8e7, 5e7, 5e7, 8e7]));
    write_symmetric_mtx(&dir.join("c.mtx"), &diag([2000.0; 6]));
    std::fs::write(
        dir.join("dofs.csv"),
        "node,component\n1,1\n1,2\n1,3\n2,1\n2,2\n2,3\n",
    )
    .unwrap();
    let mut v = lumped();
    let names = |n: u64, h: &str| {
        ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(c, d)| json!({"node": n, "component": c + 1, "name": format!("{h}_{d}")}))
            .collect::<Vec<_>>()
    };
    let interface = [names(1, "hsg_front"), names(2, "hsg_rear")].concat();
    v["superelements"] = json!([{
        "name": "hsg",
        "units": {"length": "m", "mass": "kg", "time": "s", "force": "N"},
        "dof_map": "dofs.csv",
        "matrix_market": {"mass": "m.mtx", "stiffness": "k.mtx", "damping": "c.mtx"},
        "interface": interface
    }]);
    v["drivetrain"]["housings"] = json!([
        {"name": "hsg_front", "superelement": "hsg", "node": 1},
        {"name": "hsg_rear", "superelement": "hsg", "node": 2}
    ]);
    edit(&mut v);
    Model::from_json_in(&v.to_string(), "drivetrain on a superelement", Some(&dir))
        .map_err(|e| e.to_string())
}

#[test]
fn housing_points_on_a_superelement_reproduce_the_lumped_housing() {
    let lumped = Model::load(std::path::Path::new(MODEL)).unwrap();
    let se = on_superelement(|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (lumped.structure(), se.structure());
    assert_eq!(a.dof(), b.dof());
    let (fa, fb) = (
        Modes::compute(&a).frequencies_hz(),
        Modes::compute(&b).frequencies_hz(),
    );
    for (x, y) in fa.iter().zip(&fb) {
        assert!((x - y).abs() <= 1e-9 * x.max(1.0), "{x} Hz vs {y} Hz");
    }
    let (ea, eb) = (OrderEvaluator::new(&lumped, 1), OrderEvaluator::new(&se, 1));
    for rpm in [3000.0, 7000.0, 11000.0] {
        let (pa, pb) = (ea.at(rpm), eb.at(rpm));
        assert!(
            (pa.spl_db - pb.spl_db).abs() < 1e-9,
            "{rpm} rpm: {} vs {} dB",
            pa.spl_db,
            pb.spl_db
        );
        assert!((pa.u / pb.u - 1.0).abs() < 1e-9);
    }
}

#[test]
fn bad_superelement_housing_points_are_refused() {
    let says = |e: String, parts: &[&str]| {
        for p in parts {
            assert!(e.contains(p), "`{p}` not in: {e}");
        }
    };
    says(
        on_superelement(|v| v["drivetrain"]["housings"][0]["node"] = json!(null)).unwrap_err(),
        &["drivetrain.housings[0]", "both `superelement` and `node`"],
    );
    says(
        on_superelement(|v| v["drivetrain"]["housings"][1]["superelement"] = json!("case"))
            .unwrap_err(),
        &[
            "drivetrain.housings[1].superelement",
            "no superelement `case`",
        ],
    );
    says(
        on_superelement(|v| v["drivetrain"]["housings"][0]["mass"] = json!(6.0)).unwrap_err(),
        &["drivetrain.housings[0].mass", "leave `mass` out"],
    );
    // A node the superelement does not have: its coordinates are unknown to the bearings.
    says(
        on_superelement(|v| v["drivetrain"]["housings"][0]["node"] = json!(7)).unwrap_err(),
        &["hsg_7_x"],
    );
}
