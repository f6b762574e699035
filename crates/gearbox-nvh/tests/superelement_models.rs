//! Superelements in models (docs/superelement.md): the benchmark's housing brought in as a
//! reduced superelement reproduces the lumped benchmark, and a housing reduced by Craig-Bampton
//! here (a chain of masses, reduced to its seat and panel DOFs and fixed-interface modes)
//! reproduces the full model it was reduced from: natural frequencies (exact with every mode
//! kept, within 1 % below the cut-off with a truncated basis), the transient with the coupled
//! mass matrix, and the frequency response.

mod common;

use common::*;
use gearbox_nvh::analysis::harmonic::{direct, mesh_order_load};
use gearbox_nvh::analysis::modes::Modes;
use gearbox_nvh::analysis::sweep::OrderEvaluator;
use gearbox_nvh::benchmark;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use nalgebra::DMatrix;
use serde_json::json;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use test_support::housing::{benchmark_with_housing, craig_bampton, write_housing, Chain};

const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/");

fn load(name: &str) -> Model {
    Model::load(&Path::new(MODELS).join(name)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_benchmark_with_its_housing_as_a_superelement_reproduces_every_row() {
    let lumped = benchmark::run(&Model::benchmark(), |_| {}).unwrap();
    for file in [
        "benchmark_superelement.json",
        "benchmark_superelement_dmig.json",
    ] {
        let model = load(file);
        let s = model.structure();
        let r = Model::benchmark().structure();
        assert_eq!(s.names, r.names, "{file}: coordinates in the lumped order");
        assert!((&s.m - &r.m).amax() <= 1e-12 * r.m.amax(), "{file}: M");
        assert!(
            (&s.k_s - &r.k_s).amax() <= 1e-12 * r.k_s.amax(),
            "{file}: K"
        );
        let rows = benchmark::run(&model, |_| {}).unwrap();
        assert_eq!(rows.len(), lumped.len());
        for (a, b) in rows.iter().zip(&lumped) {
            assert_eq!(a.id, b.id);
            assert!(a.pass, "{file}: row {} fails: {}", a.id, a.computed);
            let tol = 1e-9 * b.computed.abs().max(1e-9);
            assert!(
                (a.computed - b.computed).abs() <= tol,
                "{file}: row {}: {} against the lumped {}",
                a.id,
                a.computed,
                b.computed
            );
        }
    }
}

#[test]
fn the_wall_stiffness_parameter_scales_the_superelement() {
    let model = load("benchmark_superelement.json");
    assert_eq!(model.parameter("hsg_k34"), Some(4.0e8));
    let stiffer = model.with_parameter("hsg_k34", 6.0e8).unwrap();
    let lumped = Model::benchmark().with_parameter("hsg_k34", 6.0e8).unwrap();
    let (a, b) = (stiffer.structure().k_s, lumped.structure().k_s);
    assert!((&a - &b).amax() <= 1e-12 * b.amax());
    assert_eq!(stiffer.parameter("hsg_k34"), Some(6.0e8));
    assert!(model.with_parameter("hsg_k34", -1.0).is_err());
}

/// The benchmark with this chain as its housing, lumped: coordinates `hsg_c<i>` inside.
fn lumped_model(chain: &Chain) -> Model {
    benchmark_with(|v| {
        let n = chain.masses.len();
        let mut coords: Vec<serde_json::Value> = v["coordinates"].as_array().unwrap()[..2].to_vec();
        let mut springs: Vec<serde_json::Value> = vec![
            v["springs"][0].clone(),
            v["springs"][1].clone(),
            json!({"name": "hsg_k4", "from": "hsg_panel", "to": "ground", "stiffness": 1.5e8}),
        ];
        let name = |i: usize| match i {
            0 => "hsg_seat".to_string(),
            i if i == n - 1 => "hsg_panel".to_string(),
            i => format!("hsg_c{i}"),
        };
        for (i, m) in chain.masses.iter().enumerate() {
            coords.push(json!({"name": name(i), "kind": "translational", "mass": m}));
        }
        for (i, k) in chain.springs.iter().enumerate() {
            springs.push(json!({"name": format!("hsg_s{i}"), "from": name(i), "to": name(i + 1), "stiffness": k}));
        }
        v["coordinates"] = json!(coords);
        v["springs"] = json!(springs);
    })
}

/// The benchmark with the chain housing as a Craig-Bampton superelement of `modes` modes, its
/// files written to a temporary directory.
fn reduced_model(chain: &Chain, modes: usize, tag: &str) -> (Model, Vec<f64>) {
    let (m, k) = chain.matrices();
    let n = m.nrows();
    let r = craig_bampton(&k, &m, &[0, n - 1], modes);
    let (mr, kr, freqs, t) = (r.m, r.k, r.frequencies_hz, r.t);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("se_chain_{tag}"));
    write_housing(&dir, &mr, &kr);
    // The output transformation: chain DOF 3 (inner mass `hsg_c3`) from the reduced DOFs,
    // the row of the Craig-Bampton transformation (static shapes and fixed-interface modes).
    let row = t.rows(3, 1).into_owned();
    let mut otm = format!(
        "%%MatrixMarket matrix array real general\n1 {}\n",
        row.ncols()
    );
    for v in row.iter() {
        otm += &format!("{v:.17e}\n");
    }
    std::fs::write(dir.join("otm.mtx"), otm).unwrap();
    std::fs::write(dir.join("out_dofs.csv"), "node,component\n53,1\n").unwrap();
    let mut v = benchmark_with_housing();
    v["superelements"][0]["outputs"] = json!({"dof_map": "out_dofs.csv", "matrix": "otm.mtx",
        "names": [{"node": 53, "component": 1, "name": "hsg_mid"}]});
    let model = Model::from_json_in(&v.to_string(), "reduced chain", Some(&dir))
        .unwrap_or_else(|e| panic!("{e}"));
    (model, freqs)
}

/// An output transformation matrix written as a rectangular DMIG matrix (IFO 9) beside the
/// mass and stiffness (IFO 6) in one punch file gives the same output point as the Matrix
/// Market form of the same rows.
#[test]
fn an_output_transformation_matrix_in_dmig_form_gives_the_same_point() {
    let chain = Chain::new(6);
    let (mm_model, _) = reduced_model(&chain, 6, "otm_mm");
    let (m, k) = chain.matrices();
    let n = m.nrows();
    let r = craig_bampton(&k, &m, &[0, n - 1], 6);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("se_chain_otm_dmig");
    write_housing(&dir, &r.m, &r.k);
    // The DOF map of write_housing: seat (3, x), panel (4, x), scalar points 101, 102, ...
    let id = |i: usize| match i {
        0 => (3, 1),
        1 => (4, 1),
        i => (99 + i, 0),
    };
    let mut pch = String::new();
    for (name, a) in [("MAAX", &r.m), ("KAAX", &r.k)] {
        pch += &format!("DMIG,{name},0,6,2,0,,,{}\n", a.ncols());
        for j in 0..a.ncols() {
            for i in j..a.nrows() {
                let ((gj, cj), (gi, ci)) = (id(j), id(i));
                pch += &format!("DMIG,{name},{gj},{cj},,{gi},{ci},{:.17e}\n", a[(i, j)]);
            }
        }
    }
    pch += &format!("DMIG,OTMD,0,9,2,0,,,{}\n", r.t.ncols());
    for j in 0..r.t.ncols() {
        let (gj, cj) = id(j);
        pch += &format!("DMIG,OTMD,{gj},{cj},,53,1,{:.17e}\n", r.t[(3, j)]);
    }
    std::fs::write(dir.join("h.pch"), pch).unwrap();
    std::fs::write(dir.join("out_dofs.csv"), "node,component\n53,1\n").unwrap();
    let mut v = benchmark_with_housing();
    let se = &mut v["superelements"][0];
    se["matrix_market"] = json!(null);
    se["dmig"] = json!({"file": "h.pch", "mass": "MAAX", "stiffness": "KAAX"});
    se["outputs"] = json!({"dof_map": "out_dofs.csv", "dmig": "OTMD",
        "names": [{"node": 53, "component": 1, "name": "hsg_mid"}]});
    let model = Model::from_json_in(&v.to_string(), "dmig otm", Some(&dir))
        .unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (&mm_model.spec().points[0], &model.spec().points[0]);
    assert_eq!(a.name, b.name);
    assert_eq!(a.terms.len(), b.terms.len());
    for (x, y) in a.terms.iter().zip(&b.terms) {
        assert_eq!(x.coordinate, y.coordinate);
        assert!(
            (x.factor - y.factor).abs() <= 1e-15 * x.factor.abs().max(1.0),
            "{x:?} {y:?}"
        );
    }
    // Refused: a row the output DOF map does not list, a square matrix, neither or both forms.
    let refused = |pch_extra: &str, outputs: serde_json::Value| {
        let text = std::fs::read_to_string(dir.join("h.pch")).unwrap() + pch_extra;
        std::fs::write(dir.join("bad.pch"), text).unwrap();
        let mut w = v.clone();
        w["superelements"][0]["dmig"]["file"] = json!("bad.pch");
        w["superelements"][0]["outputs"] = outputs;
        Model::from_json_in(&w.to_string(), "bad otm", Some(&dir))
            .unwrap_err()
            .to_string()
    };
    let e = refused(
        "DMIG,OTMD,3,1,,54,1,1.0\n",
        json!({"dof_map": "out_dofs.csv", "dmig": "OTMD"}),
    );
    assert_says(&e, &["outputs.dmig", "output row grid 54 component 1"]);
    let e = refused("", json!({"dof_map": "out_dofs.csv", "dmig": "KAAX"}));
    assert_says(&e, &["outputs.dmig", "IFO 6", "rectangular"]);
    let e = refused("", json!({"dof_map": "out_dofs.csv"}));
    assert_says(&e, &["outputs.matrix", "either `matrix`"]);
    let e = refused(
        "",
        json!({"dof_map": "out_dofs.csv", "dmig": "OTMD", "matrix": "otm.mtx"}),
    );
    assert_says(&e, &["outputs.matrix", "either `matrix`"]);
}

fn frequencies(model: &Model) -> Vec<f64> {
    Modes::compute(&model.structure()).frequencies_hz()
}

#[test]
fn a_craig_bampton_housing_with_every_mode_has_the_full_models_frequencies() {
    let chain = Chain::new(12);
    let full = frequencies(&lumped_model(&chain));
    let (reduced, _) = reduced_model(&chain, 12, "all");
    let red = frequencies(&reduced);
    assert_eq!(full.len(), red.len());
    for (a, b) in full.iter().zip(&red) {
        assert!((a - b).abs() <= 1e-8 * a, "full {a} Hz, reduced {b} Hz");
    }
}

#[test]
fn a_truncated_craig_bampton_housing_is_within_one_percent_below_the_cut_off() {
    let chain = Chain::new(12);
    let full = frequencies(&lumped_model(&chain));
    let (reduced, kept) = reduced_model(&chain, 4, "four");
    let red = frequencies(&reduced);
    // The usual rule: system modes up to about half the highest kept fixed-interface mode.
    let cut_off = 0.5 * kept[kept.len() - 1];
    let below: Vec<(f64, f64)> = full
        .iter()
        .zip(&red)
        .filter(|(a, _)| **a < cut_off)
        .map(|(a, b)| (*a, *b))
        .collect();
    assert!(below.len() >= 5, "{} modes below {cut_off} Hz", below.len());
    for (a, b) in below {
        assert!(
            b >= a * (1.0 - 1e-12),
            "a reduced basis is stiffer: {b} < {a}"
        );
        println!("full {a:.3} Hz reduced {b:.3} Hz ({:.2e})", (b - a) / a);
        assert!((b - a) / a <= 0.01, "full {a} Hz, reduced {b} Hz");
    }
}

#[test]
fn the_coupled_mass_transient_matches_the_full_model_and_the_frequency_response() {
    let chain = Chain::new(6);
    let full = lumped_model(&chain);
    let (reduced, _) = reduced_model(&chain, 6, "transient");
    assert!(
        reduced.structure().m[(2, 4)] != 0.0,
        "the Craig-Bampton mass couples the seat to the modes"
    );
    let omega = 2.0 * PI * 23.0 * 3000.0 / 60.0;
    let panel = |model: &Model| {
        let mut sim = Simulator::new(model, &SolverOptions::default()).unwrap();
        sim.advance_to(0.25).unwrap();
        harmonic_amplitude(&mut sim, output_index(model, "hsg_panel_u"), omega, 20, 32).unwrap()
    };
    let fd = |model: &Model| {
        let s = model.structure();
        let q = direct(&s, omega, &mesh_order_load(model.spec(), &s, 1, omega));
        q[s.index_of("hsg_panel").unwrap()].norm()
    };
    let (td_full, td_red, fd_red) = (panel(&full), panel(&reduced), fd(&reduced));
    // The recovered inner point against the full model's coordinate there, in the transient
    // (same grid, same solver) and in the frequency domain (the sweep's evaluator).
    let mut a = Simulator::new(&full, &SolverOptions::default()).unwrap();
    let mut b = Simulator::new(&reduced, &SolverOptions::default()).unwrap();
    let (ia, ib) = (
        output_index(&full, "hsg_c3_a"),
        output_index(&reduced, "hsg_mid_a"),
    );
    let mut worst: f64 = 0.0;
    let mut largest: f64 = 0.0;
    for k in 1..=400 {
        let t = k as f64 * 1e-4;
        a.advance_to(t).unwrap();
        b.advance_to(t).unwrap();
        let (x, y) = (a.outputs()[ia], b.outputs()[ib]);
        worst = worst.max((x - y).abs());
        largest = largest.max(x.abs());
    }
    println!("recovered acceleration: worst {worst:e} of {largest:e}");
    // Measured 1.7e-10 of the largest.
    assert!(largest > 0.0 && worst <= 1e-8 * largest);
    let full_eval = OrderEvaluator::new(&full, 1);
    let red_eval = OrderEvaluator::new(&reduced, 1);
    for rpm in [1200.0, 3000.0, 5500.0] {
        let (_, qf) = full_eval.response(rpm);
        let (_, qr) = red_eval.response(rpm);
        let x = qf[full.structure().index_of("hsg_c3").unwrap()];
        let y = red_eval.point_amplitudes(&qr)[0];
        assert!((x - y).norm() <= 1e-9 * x.norm(), "{rpm} rpm: {x} vs {y}");
    }
    println!("full {td_full:e} reduced {td_red:e} frequency domain {fd_red:e}");
    // Same equations in other coordinates: the solver's tolerance apart (measured 4e-16).
    assert!(((td_red - td_full) / td_full).abs() < 1e-8);
    // The transient's fitted amplitude against the direct solve (measured 2e-10).
    assert!(((td_red - fd_red) / fd_red).abs() < 1e-6);
    assert!(((fd(&full) - fd_red) / fd_red).abs() < 1e-9);
}

/// The reduced chain's files in a fresh directory, and a model text over them that `edit`
/// changes; the error text of loading it.
fn refused(tag: &str, edit: impl FnOnce(&mut serde_json::Value, &Path)) -> String {
    let (_, _) = reduced_model(&Chain::new(3), 2, tag);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("se_chain_{tag}"));
    let mut v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(MODELS).join("benchmark_superelement.json")).unwrap(),
    )
    .unwrap();
    v["superelements"][0]["dof_map"] = json!("dofs.csv");
    v["superelements"][0]["matrix_market"] = json!({"mass": "m.mtx", "stiffness": "k.mtx"});
    v["superelements"][0]["parameters"] = json!([]);
    v["superelements"][0]["outputs"] = json!(null);
    edit(&mut v, &dir);
    match Model::from_json_in(&v.to_string(), "bad model", Some(&dir)) {
        Ok(_) => panic!("{tag}: accepted"),
        Err(e) => e.to_string(),
    }
}

/// Replace the mass file by `text`.
fn mass_file(v: &mut serde_json::Value, dir: &Path, text: &str) {
    std::fs::write(dir.join("bad_mass.mtx"), text).unwrap();
    v["superelements"][0]["matrix_market"]["mass"] = json!("bad_mass.mtx");
}

/// The free housing's two DOFs from the DMIG `text` (t-mm-s-N), its stiffness named `k`.
fn dmig_file(v: &mut serde_json::Value, dir: &Path, text: &str, k: &str) {
    std::fs::write(dir.join("h.pch"), text).unwrap();
    std::fs::write(dir.join("two.csv"), "node,component\n3,1\n4,1\n").unwrap();
    let se = &mut v["superelements"][0];
    se["dof_map"] = json!("two.csv");
    se["matrix_market"] = json!(null);
    se["units"] = json!({"length": "mm", "mass": "t", "time": "s", "force": "N"});
    se["dmig"] = json!({"file": "h.pch", "mass": "MAAX", "stiffness": k});
}

fn assert_says(text: &str, parts: &[&str]) {
    for p in parts {
        assert!(text.contains(p), "`{p}` not in: {text}");
    }
}

#[test]
fn bad_superelements_are_refused_with_the_field_file_and_reason() {
    let punch = || {
        std::fs::read_to_string(Path::new(MODELS).join("superelement/housing_free_mm.pch")).unwrap()
    };
    type Edit<'a> = Box<dyn Fn(&mut serde_json::Value, &Path) + 'a>;
    let outputs = |v: &mut serde_json::Value, dir: &Path, rows: &str, otm: &str| {
        std::fs::write(dir.join("bad_rows.csv"), rows).unwrap();
        std::fs::write(dir.join("bad_otm.mtx"), otm).unwrap();
        v["superelements"][0]["outputs"] =
            json!({"dof_map": "bad_rows.csv", "matrix": "bad_otm.mtx"});
    };
    let cases: Vec<(&str, Edit, &[&str])> = vec![
        (
            "otm_shape",
            Box::new(move |v, dir| {
                let otm = "%%MatrixMarket matrix array real general\n1 3\n1\n0\n0\n";
                outputs(v, dir, "node,component\n53,1\n", otm)
            }),
            &[
                "superelements[0].outputs.matrix",
                "bad_otm.mtx is 1x3; it must be 1x4",
            ],
        ),
        (
            "otm_modal_row",
            Box::new(move |v, dir| {
                let otm = "%%MatrixMarket matrix array real general\n1 4\n1\n0\n0\n0\n";
                outputs(v, dir, "node,component\n53,0\n", otm)
            }),
            &[
                "superelements[0].outputs.dof_map",
                "scalar point 53 is not a displacement",
            ],
        ),
        (
            "name",
            Box::new(|v, _| v["superelements"][0]["name"] = json!("Housing")),
            &[
                "superelements[0].name",
                "`Housing` must be a lower-case identifier starting with one of geo_",
            ],
        ),
        (
            "modal_spring",
            Box::new(|v, _| {
                v["springs"][2]["from"] = json!("hsg_q101");
            }),
            &[
                "springs[2].from",
                "`hsg_q101` is a modal coordinate",
                "not an interface DOF",
            ],
        ),
        (
            "unknown_dof",
            Box::new(|v, _| {
                v["superelements"][0]["interface"][1]["node"] = json!(7);
            }),
            &[
                "superelements[0].interface[1]",
                "grid 7 component 1 is not a DOF",
                "dofs.csv",
            ],
        ),
        (
            "mixed_units",
            Box::new(|v, _| {
                v["superelements"][0]["units"]["length"] = json!("mm");
            }),
            &["superelements[0].units", "mixed units", "kg mm/s^2"],
        ),
        (
            "bad_unit",
            Box::new(|v, _| {
                v["superelements"][0]["units"]["mass"] = json!("lb");
            }),
            &[
                "superelements[0].units",
                "mass unit `lb` is not one of kg, t, g",
            ],
        ),
        (
            "short_map",
            Box::new(|v, dir| {
                std::fs::write(dir.join("short.csv"), "node,component\n3,1\n4,1\n101,0\n").unwrap();
                v["superelements"][0]["dof_map"] = json!("short.csv");
            }),
            &[
                "superelements[0]",
                "the mass matrix is 4x4, the DOF map lists 3 DOFs",
                "m.mtx",
            ],
        ),
        (
            "asymmetric",
            Box::new(|v, dir| {
                mass_file(v, dir, "%%MatrixMarket matrix coordinate real general\n4 4 5\n1 1 12\n2 2 25\n3 3 1\n4 4 1\n1 2 0.5\n");
            }),
            &[
                "superelements[0]",
                "the mass matrix is not symmetric",
                "grid 3 component 1",
                "grid 4 component 1",
            ],
        ),
        (
            "indefinite",
            Box::new(|v, dir| {
                mass_file(v, dir, "%%MatrixMarket matrix coordinate real symmetric\n4 4 4\n1 1 12\n2 2 -25\n3 3 1\n4 4 1\n");
            }),
            &[
                "the mass matrix is not positive semi-definite",
                "grid 4 component 1",
            ],
        ),
        (
            "missing",
            Box::new(|v, _| {
                v["superelements"][0]["matrix_market"]["stiffness"] = json!("nothere.mtx");
            }),
            &[
                "superelements[0].matrix_market.stiffness",
                "nothere.mtx",
                "No such file",
            ],
        ),
        (
            "both",
            Box::new(|v, _| {
                v["superelements"][0]["dmig"] =
                    json!({"file": "x.pch", "mass": "MAAX", "stiffness": "KAAX"});
            }),
            &["superelements[0]", "not both"],
        ),
        (
            "neither",
            Box::new(|v, _| {
                v["superelements"][0]["matrix_market"] = json!(null);
            }),
            &["superelements[0]", "the matrices are missing"],
        ),
        (
            "dmig_name",
            Box::new(|v, dir| dmig_file(v, dir, &punch(), "KZZX")),
            &[
                "superelements[0].dmig.stiffness",
                "h.pch has no DMIG matrix `KZZX` (it has: MAAX, KAAX)",
            ],
        ),
        (
            "dmig_card",
            Box::new(|v, dir| {
                dmig_file(v, dir, &punch().replace("4.0D+05\n", "4.0Q+05\n"), "KAAX")
            }),
            &[
                "superelements[0].dmig.file",
                "h.pch, line 11",
                "`4.0Q+05` is not a number",
            ],
        ),
        (
            "param_unit",
            Box::new(|v, _| {
                v["superelements"][0]["parameters"] = json!([{"name": "hsg_kw", "block": "stiffness", "value": 1.0, "unit": "lbf/in"}]);
            }),
            &["parameters[0].unit", "`lbf/in` is not one of"],
        ),
        (
            "param_block",
            Box::new(|v, _| {
                v["superelements"][0]["parameters"] =
                    json!([{"name": "hsg_cw", "block": "damping", "value": 1.0, "unit": "N.s/m"}]);
            }),
            &["parameters[0].block", "the element has no damping block"],
        ),
    ];
    for (tag, edit, parts) in cases {
        assert_says(&refused(tag, edit), parts);
    }
}

/// The free housing plus one modal coordinate that nothing couples to: an oscillator of
/// `f_hz` whose damping is the superelement's modal damping `md` alone (no Rayleigh).
fn with_uncoupled_mode(tag: &str, f_hz: f64, md: serde_json::Value) -> Result<Model, String> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("se_mode_{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    let w2 = (2.0 * PI * f_hz).powi(2);
    let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![12.0, 25.0, 1.0]));
    let k = DMatrix::from_row_slice(3, 3, &[4e8, -4e8, 0.0, -4e8, 4e8, 0.0, 0.0, 0.0, w2]);
    write_housing(&dir, &m, &k);
    let mut v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(MODELS).join("benchmark_superelement.json")).unwrap(),
    )
    .unwrap();
    v["rayleigh"] = json!({"alpha": 0.0, "beta": 0.0});
    let se = &mut v["superelements"][0];
    se["dof_map"] = json!("dofs.csv");
    se["matrix_market"] = json!({"mass": "m.mtx", "stiffness": "k.mtx"});
    se["modal_damping"] = md;
    se["outputs"] = json!(null);
    Model::from_json_in(&v.to_string(), tag, Some(&dir)).map_err(|e| e.to_string())
}

#[test]
fn modal_damping_gives_each_fixed_interface_mode_its_ratio() {
    for (tag, md) in [
        ("one", json!({"ratio": 0.037})),
        ("each", json!({"ratios": [0.037]})),
    ] {
        let model = with_uncoupled_mode(tag, 900.0, md).unwrap();
        let modes = Modes::compute(&model.structure());
        let f = modes.frequencies_hz();
        let j = (0..f.len())
            .min_by(|&a, &b| (f[a] - 900.0).abs().total_cmp(&(f[b] - 900.0).abs()))
            .unwrap();
        assert!((f[j] - 900.0).abs() < 1e-9 * 900.0, "{tag}: {} Hz", f[j]);
        assert!(
            (modes.damping_ratio[j] - 0.037).abs() < 1e-12,
            "{tag}: zeta {}",
            modes.damping_ratio[j]
        );
        // The other modes keep no damping: the ratio acts on the modal coordinate only.
        for (i, z) in modes.damping_ratio.iter().enumerate() {
            if i != j {
                assert!(z.abs() < 1e-12, "{tag}: mode {i} has zeta {z}");
            }
        }
    }
    let refused = |md, parts: &[&str]| {
        let e = with_uncoupled_mode("bad", 900.0, md).unwrap_err();
        assert_says(&e, parts);
    };
    refused(
        json!({"ratios": [0.01, 0.02]}),
        &["modal_damping.ratios", "2 ratios for 1 modal coordinates"],
    );
    refused(
        json!({"ratio": 1.5}),
        &["modal_damping.ratio", "in [0, 1), got 1.5"],
    );
    refused(json!({}), &["modal_damping", "give either `ratio`"]);
}

#[test]
fn a_loss_factor_is_hysteretic_in_the_frequency_domain_and_rayleigh_in_the_transient() {
    let (eta, f0) = (0.04, 900.0);
    let md = json!({"loss_factor": eta, "transient_band_hz": [f0, 3000.0]});
    let model = with_uncoupled_mode("loss", f0, md).unwrap();
    let s = model.structure();
    let i = s
        .kinds
        .iter()
        .position(|k| *k == gearbox_nvh::model::format::CoordinateKind::Modal)
        .unwrap();
    let modes = Modes::compute(&s);
    let f = modes.frequencies_hz();
    let j = (0..f.len())
        .min_by(|&a, &b| (f[a] - f0).abs().total_cmp(&(f[b] - f0).abs()))
        .unwrap();
    // The oscillator (unit modal mass, k = w0^2) carries the loss factor alone: eta_j = eta,
    // and no viscous damping in the frequency domain.
    assert!(
        (modes.loss_factor[j] - eta).abs() < 1e-12,
        "{}",
        modes.loss_factor[j]
    );
    assert!(modes.damping_ratio[j].abs() < 1e-12);
    // Its receptance: the closed form 1 / (k (1 + i eta) - w^2), by the direct solve and by
    // modal superposition.
    let w0 = 2.0 * PI * f0;
    for f in [300.0, f0, 1700.0] {
        let w = 2.0 * PI * f;
        let mut force =
            nalgebra::DVector::from_element(s.dof(), num_complex::Complex64::new(0.0, 0.0));
        force[i] = num_complex::Complex64::new(1.0, 0.0);
        let exact = 1.0 / num_complex::Complex64::new(w0 * w0 - w * w, eta * w0 * w0);
        let q = direct(&s, w, &force)[i];
        let qm = gearbox_nvh::analysis::harmonic::modal(&modes, w, &force, modes.len())[i];
        assert!(
            (q - exact).norm() < 1e-12 * exact.norm(),
            "{f} Hz: {q} vs {exact}"
        );
        assert!(
            (qm - exact).norm() < 1e-9 * exact.norm(),
            "{f} Hz: {qm} vs {exact}"
        );
    }
    // The transient's Rayleigh equivalent gives zeta = eta / 2 at the band's ends: a free
    // decay from a velocity is the closed-form damped oscillation with that ratio.
    let zeta = eta / 2.0;
    let mut sim = Simulator::new(
        &model,
        &SolverOptions {
            rtol: 1e-11,
            ..SolverOptions::default()
        },
    )
    .unwrap();
    let n = s.dof();
    let mut v = vec![0.0; n];
    v[i] = 1.0;
    sim.set_initial_state(&vec![0.0; n], &v).unwrap();
    let name = format!("{}_u", s.names[i]);
    let k = output_index(&model, &name);
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let mut worst: f64 = 0.0;
    for step in 1..=200 {
        let t = step as f64 * 1e-4;
        sim.advance_to(t).unwrap();
        let exact = (-zeta * w0 * t).exp() * (wd * t).sin() / wd;
        worst = worst.max((sim.outputs()[k] - exact).abs());
    }
    println!(
        "free decay against zeta = eta / 2: {:.2e} of the first peak",
        worst * wd
    );
    assert!(worst * wd < 1e-8);
    let refused = |md, parts: &[&str]| {
        let e = with_uncoupled_mode("bad_loss", f0, md).unwrap_err();
        assert_says(&e, parts);
    };
    refused(
        json!({"loss_factor": 0.02}),
        &[
            "modal_damping.transient_band_hz",
            "fewer than two fixed-interface modes",
        ],
    );
    refused(
        json!({"loss_factor": -0.1, "transient_band_hz": [100.0, 200.0]}),
        &["modal_damping.loss_factor", "in [0, 1), got -0.1"],
    );
    refused(
        json!({"loss_factor": 0.02, "transient_band_hz": [300.0, 200.0]}),
        &["modal_damping.transient_band_hz", "0 < f1 < f2"],
    );
    refused(
        json!({"loss_factor": 0.02, "ratio": 0.01}),
        &["modal_damping", "not both"],
    );
    refused(
        json!({"ratio": 0.01, "transient_band_hz": [100.0, 200.0]}),
        &[
            "modal_damping.transient_band_hz",
            "applies to a `loss_factor` only",
        ],
    );
}

/// Two 2 kg masses joined by `k2`, with `link` (an element of the list `kind`) from their
/// mean (a spider point) to ground and a radiator on that point.
fn spider_pair(kind: &str, link: serde_json::Value) -> Model {
    let k2 = 5.0e6;
    let mut text = json!({
        "name": "Spider",
        "coordinates": [
            {"name": "hsg_a", "kind": "translational", "mass": 2.0},
            {"name": "hsg_b", "kind": "translational", "mass": 2.0}
        ],
        "points": [{"name": "hsg_mid", "kind": "translational",
                    "terms": [{"coordinate": "hsg_a", "factor": 0.5}, {"coordinate": "hsg_b", "factor": 0.5}]}],
        "springs": [
            {"name": "hsg_link", "from": "hsg_a", "to": "hsg_b", "stiffness": k2}
        ],
        "acoustics": {"density": 1.21, "sound_speed": 343.0,
            "radiators": [{"name": "ac_mid", "coordinate": "hsg_mid", "area": 0.05}],
            "receivers": [{"name": "ac_mic", "distance": 1.0}]}
    });
    text[kind] = json!([link]);
    Model::from_json(&text.to_string(), "spider").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn bearings_and_radiators_attach_to_spider_points() {
    let (m, k, k2) = (2.0, 3.0e6, 5.0e6);
    // A linear bearing on the spider point is the spring there: k / (2 m) and 2 k2 / m.
    let bearing = json!({"name": "brg_mid", "from": "hsg_mid", "to": "ground", "stiffness": k});
    let model = spider_pair("bearings", bearing);
    let f = Modes::compute(&model.structure()).frequencies_hz();
    let hz = |w2: f64| w2.sqrt() / (2.0 * PI);
    assert!((f[0] / hz(k / (2.0 * m)) - 1.0).abs() < 1e-12, "{f:?}");
    assert!((f[1] / hz(2.0 * k2 / m) - 1.0).abs() < 1e-12, "{f:?}");
    // The radiator on the point radiates the mean acceleration: p = rho S a_mid / (2 pi r).
    let s = model.structure();
    let w = 2.0 * PI * 700.0;
    let q = nalgebra::DVector::from_vec(vec![
        num_complex::Complex64::new(1e-6, 0.0),
        num_complex::Complex64::new(3e-6, 2e-6),
    ]);
    let p =
        gearbox_nvh::analysis::acoustics::receiver_pressure(model.spec(), &s, &q, w, 0).unwrap();
    let mid = (q[0] + q[1]) * 0.5;
    let exact = -w * w * mid * (1.21 * 0.05 / (2.0 * PI));
    assert!((p - exact).norm() < 1e-12 * exact.norm(), "{p} vs {exact}");
    // A Hertzian bearing on the point (F = k d^1.5): its force in the transient at a state
    // whose mean displacement is d.
    let hertz = json!({"name": "brg_mid", "from": "hsg_mid", "to": "ground", "stiffness": 4e10, "exponent": 1.5});
    let model = spider_pair("bearings", hertz);
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.set_initial_state(&[1e-5, 3e-5], &[0.0, 0.0]).unwrap();
    let force = sim.outputs()[output_index(&model, "brg_mid_force")];
    let exact = 4e10 * 2e-5f64.powf(1.5);
    assert!((force - exact).abs() < 1e-12 * exact, "{force} vs {exact}");
    // Rotational points are refused for bearings and radiators.
    let mut bad = serde_json::to_value(model.spec()).unwrap();
    bad["points"][0]["kind"] = json!("rotational");
    let e = Model::from_json(&bad.to_string(), "bad")
        .unwrap_err()
        .to_string();
    assert_says(&e, &["bearings[0].from", "rotational output point"]);
    assert_says(
        &e,
        &[
            "acoustics.radiators[0].coordinate",
            "rotational output point",
        ],
    );
}

#[test]
fn a_mount_on_a_spider_point_has_the_closed_form_frequencies() {
    // Two 2 kg masses joined by k2, mounted to ground by k at their mean (a spider point):
    // in phase w^2 = k / (2 m), in anti-phase 2 k2 / m (the mount does not see it).
    let (m, k, k2) = (2.0, 3.0e6, 5.0e6);
    let text = json!({
        "name": "Spider",
        "coordinates": [
            {"name": "hsg_a", "kind": "translational", "mass": m},
            {"name": "hsg_b", "kind": "translational", "mass": m}
        ],
        "points": [{"name": "hsg_mid", "kind": "translational",
                    "terms": [{"coordinate": "hsg_a", "factor": 0.5}, {"coordinate": "hsg_b", "factor": 0.5}]}],
        "springs": [
            {"name": "hsg_mount", "from": "hsg_mid", "to": "ground", "stiffness": k},
            {"name": "hsg_link", "from": "hsg_a", "to": "hsg_b", "stiffness": k2}
        ]
    });
    let model = Model::from_json(&text.to_string(), "spider").unwrap_or_else(|e| panic!("{e}"));
    let f = Modes::compute(&model.structure()).frequencies_hz();
    let hz = |w2: f64| w2.sqrt() / (2.0 * PI);
    assert!((f[0] / hz(k / (2.0 * m)) - 1.0).abs() < 1e-12, "{f:?}");
    assert!((f[1] / hz(2.0 * k2 / m) - 1.0).abs() < 1e-12, "{f:?}");
}

#[test]
fn a_superelement_spider_averages_its_nodes_with_their_weights() {
    // The benchmark housing's mount at a spider over seat and panel (weights 1 and 3) against
    // the same mount written as a matrix element k g g^T, g = (1/4, 3/4).
    let edit = |v: &mut serde_json::Value| {
        v["superelements"][0]["spiders"] = json!([{"name": "hsg_mount_pt", "component": 1, "nodes": [3, 4], "weights": [1.0, 3.0]}]);
        v["springs"][2]["from"] = json!("hsg_mount_pt");
    };
    let path = Path::new(MODELS).join("benchmark_superelement.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut v);
    let spider = Model::from_json_in(&v.to_string(), "spider", path.parent()).unwrap();
    let mut w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let k = 1.5e8;
    w["springs"] = json!(w["springs"].as_array().unwrap()[..2].to_vec());
    w["matrices"] = json!([{"name": "hsg_mount", "coordinates": ["hsg_seat", "hsg_panel"],
        "stiffness": [[k / 16.0, 3.0 * k / 16.0], [3.0 * k / 16.0, 9.0 * k / 16.0]]}]);
    let block = Model::from_json_in(&w.to_string(), "block", path.parent()).unwrap();
    let (a, b) = (spider.structure().k_s, block.structure().k_s);
    assert!((&a - &b).amax() <= 1e-12 * b.amax(), "{a} against {b}");
    // Refusals: a node the map does not list, a rotation, a rotational point for a spring.
    let refuse = |sp: serde_json::Value, part: &str| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        v["superelements"][0]["spiders"] = json!([sp]);
        let e = Model::from_json_in(&v.to_string(), "bad", path.parent())
            .unwrap_err()
            .to_string();
        assert!(e.contains(part), "`{part}` not in {e}");
    };
    refuse(
        json!({"name": "hsg_s", "component": 1, "nodes": [3, 9]}),
        "superelements[0].spiders[0].nodes[1]: grid 9 component 1 is not a DOF",
    );
    refuse(
        json!({"name": "hsg_s", "component": 5, "nodes": [3]}),
        "spiders[0].component: 5 is not a translation",
    );
    refuse(
        json!({"name": "hsg_s", "component": 1, "nodes": [3, 4], "weights": [1.0]}),
        "1 weights for 2 nodes",
    );
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["points"] = json!([{"name": "hsg_rot", "kind": "rotational", "terms": [{"coordinate": "hsg_seat", "factor": 1.0}]}]);
    v["springs"][2]["from"] = json!("hsg_rot");
    let e = Model::from_json_in(&v.to_string(), "bad", path.parent())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("springs[2].from") && e.contains("rotational output point"),
        "{e}"
    );
}
