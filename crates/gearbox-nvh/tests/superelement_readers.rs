//! The superelement readers (Matrix Market, Nastran DMIG, the DOF map) and the checks of the
//! imported matrices. The reference is the benchmark's own housing (docs/model.md section 1.1):
//! seat and panel masses m3 = 12 kg, m4 = 25 kg, k34 = 4e8 N/m between them and k4 = 1.5e8 N/m
//! to ground, so `M = diag(m3, m4)` and `K = [[k34, -k34], [-k34, k34 + k4]]`, written out in
//! the two formats and in every layout of each (`models/superelement/` and below).

use gearbox_nvh::superelement::{dmig, dofmap, mtx, Dof, Matrices};
use nalgebra::DMatrix;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/superelement/");

fn file(name: &str) -> String {
    std::fs::read_to_string(format!("{DIR}{name}")).unwrap()
}

fn mass() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[12.0, 0.0, 0.0, 25.0])
}

fn stiffness() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[4e8, -4e8, -4e8, 5.5e8])
}

fn dofs() -> Vec<Dof> {
    vec![
        Dof {
            node: 3,
            component: 1,
        },
        Dof {
            node: 4,
            component: 1,
        },
    ]
}

#[test]
fn the_dof_map_lists_grid_and_scalar_points_in_order() {
    assert_eq!(
        dofmap::read(&file("housing_dofs.csv"), "housing_dofs.csv").unwrap(),
        dofs()
    );
    let d = dofmap::read("node,component\n101,3\n9001,0\n", "map").unwrap();
    assert_eq!(
        d[1],
        Dof {
            node: 9001,
            component: 0
        }
    );
}

#[test]
fn matrix_market_coordinate_symmetric_and_array_general_read_the_housing() {
    assert_eq!(mtx::read(&file("housing_mass.mtx"), "m").unwrap(), mass());
    assert_eq!(
        mtx::read(&file("housing_stiffness.mtx"), "k").unwrap(),
        stiffness()
    );
    // Lower triangle of a symmetric coordinate file, and duplicates summed like an assembly.
    let k = "%%MatrixMarket matrix coordinate real symmetric\n2 2 4\n1 1 4e8\n2 1 -4e8\n2 2 4e8\n2 2 1.5e8\n";
    assert_eq!(mtx::read(k, "k").unwrap(), stiffness());
}

fn dense(text: &str, name: &str) -> DMatrix<f64> {
    let all = dmig::read(text, "cards").unwrap_or_else(|e| panic!("{e}"));
    let m = all.iter().find(|m| m.name == name).unwrap();
    m.to_dense(&dofs(), "cards")
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn dmig_large_field_punch_reads_the_housing() {
    let text = file("housing.pch");
    assert_eq!(dense(&text, "MAAX"), mass());
    assert_eq!(dense(&text, "KAAX"), stiffness());
}

#[test]
fn dmig_small_and_free_field_with_nastran_numbers_read_the_housing() {
    // Small field (8 columns), the upper triangle, `4.+8` short-form and `D` exponents.
    let small = "\
$ small field
DMIG    KAAX           0       6       1
DMIG    KAAX           3       1               3       1    4.+8
DMIG    KAAX           4       1               3       1   -4.+8
+              4       1 5.5D+08
";
    assert_eq!(dense(small, "KAAX"), stiffness());
    let free = "DMIG,MAAX,0,6,2,0,,,2\nDMIG,MAAX,3,1,,3,1,12.\nDMIG,MAAX,4,1,,4,1,2.5+1\n";
    assert_eq!(dense(free, "MAAX"), mass());
}

#[test]
fn imported_housing_matrices_pass_the_checks() {
    let m = Matrices {
        dofs: dofs(),
        mass: mass(),
        stiffness: stiffness(),
        damping: None,
    };
    m.check().unwrap();
    // A free housing (no k4): the rigid-body mode is a zero stiffness eigenvalue, allowed.
    let free = DMatrix::from_row_slice(2, 2, &[4e8, -4e8, -4e8, 4e8]);
    Matrices {
        stiffness: free,
        ..m
    }
    .check()
    .unwrap();
}

fn problems(m: Matrices) -> String {
    m.check().unwrap_err().join("; ")
}

#[test]
fn bad_matrices_are_refused_with_the_reason() {
    let base = Matrices {
        dofs: dofs(),
        mass: mass(),
        stiffness: stiffness(),
        damping: None,
    };
    let mut k = stiffness();
    k[(0, 1)] = -3e8;
    let p = problems(Matrices {
        stiffness: k,
        ..base.clone()
    });
    assert!(
        p.contains("stiffness matrix is not symmetric") && p.contains("grid 3 component 1"),
        "{p}"
    );
    let indefinite = DMatrix::from_row_slice(2, 2, &[12.0, 20.0, 20.0, 25.0]);
    let p = problems(Matrices {
        mass: indefinite,
        ..base.clone()
    });
    assert!(
        p.contains("mass matrix is not positive semi-definite"),
        "{p}"
    );
    let p = problems(Matrices {
        dofs: vec![dofs()[0]],
        ..base.clone()
    });
    assert!(
        p.contains("the mass matrix is 2x2, the DOF map lists 1 DOFs"),
        "{p}"
    );
    let mut nan = mass();
    nan[(1, 1)] = f64::NAN;
    let p = problems(Matrices { mass: nan, ..base });
    assert!(p.contains("non-finite entry at (grid 4 component 1"), "{p}");
}

fn dmig_error(text: &str) -> String {
    match dmig::read(text, "bad.pch") {
        Err(e) => e.to_string(),
        Ok(all) => all[0].to_dense(&dofs(), "bad.pch").unwrap_err().to_string(),
    }
}

#[test]
fn malformed_dmig_cards_are_refused_with_their_line() {
    let head = "DMIG,KAAX,0,6,2,0,,,2\n";
    let e = dmig_error(&format!("{head}DMIG,KAAX,3,1,,3,1,four\n"));
    assert!(
        e.contains("bad.pch, line 2") && e.contains("`four` is not a number"),
        "{e}"
    );
    let e = dmig_error(&format!("{head}DMIG,KAAX,3,9,,3,1,1.\n"));
    assert!(e.contains("line 2") && e.contains("component `9`"), "{e}");
    let e = dmig_error("DMIG,KAAX,3,1,,3,1,1.\n");
    assert!(
        e.contains("line 1") && e.contains("before its header"),
        "{e}"
    );
    let e = dmig_error("DMIG,KAAX,0,6,4,0,,,2\n");
    assert!(e.contains("complex"), "{e}");
    let e = dmig_error("DMIG,KAAX,0,9,2,0,,,2\n");
    assert!(e.contains("rectangular"), "{e}");
    let e = dmig_error(&format!("{head}DMIG,KAAX,3,1,,7,1,1.\n"));
    assert!(
        e.contains("line 2") && e.contains("grid 7 component 1, which the DOF map does not list"),
        "{e}"
    );
    let e = dmig_error(&format!(
        "{head}DMIG,KAAX,3,1,,4,1,1.\nDMIG,KAAX,4,1,,3,1,2.\n"
    ));
    assert!(
        e.contains("line 3") && e.contains("symmetric counterpart"),
        "{e}"
    );
    let e = dmig_error("DMIG    KAAX           0       6\t2\n");
    assert!(e.contains("line 1") && e.contains("tab"), "{e}");
}

#[test]
fn bad_matrix_market_and_dof_maps_are_refused() {
    let e = mtx::read(
        "%%MatrixMarket matrix coordinate real general\n2 3 1\n1 1 1.0\n",
        "k.mtx",
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("k.mtx, line 2: the matrix is 2x3"),
        "{e}"
    );
    let e = mtx::read(
        "%%MatrixMarket matrix coordinate real general\n9999999 9999999 1\n1 1 1.0\n",
        "k.mtx",
    )
    .unwrap_err();
    assert!(e.to_string().contains("more than the 5000 DOFs"), "{e}");
    let e = mtx::read(
        "%%MatrixMarket matrix coordinate complex general\n1 1 1\n1 1 1.0 0.0\n",
        "k.mtx",
    )
    .unwrap_err();
    assert!(e.to_string().contains("complex"), "{e}");
    let e = mtx::read(
        "%%MatrixMarket matrix coordinate real general\n2 2 1\n3 1 1.0\n",
        "k.mtx",
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("k.mtx, line 3: row index `3` is not within 1..2"),
        "{e}"
    );
    // Found by the fuzzer: an index too large for an integer made the underlying reader panic.
    let huge =
        "%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n1 44444444444444444444444 1.0\n";
    let e = mtx::read(huge, "k.mtx").unwrap_err();
    assert!(e.to_string().contains("line 3: column index"), "{e}");
    let claimed = "%%MatrixMarket matrix coordinate real general\n2 2 999999999\n1 1 1.0\n";
    let e = mtx::read(claimed, "k.mtx").unwrap_err();
    assert!(
        e.to_string()
            .contains("999999999 entries claimed, the file has 1 lines"),
        "{e}"
    );
    let e = dofmap::read("node,component\n3,1\n3,1\n", "map.csv").unwrap_err();
    assert!(
        e.to_string()
            .contains("map.csv, line 3: grid 3 component 1 is listed twice"),
        "{e}"
    );
    let e = dofmap::read("node,component\n3,7\n", "map.csv").unwrap_err();
    assert!(e.to_string().contains("component `7`"), "{e}");
    let e = dofmap::read("grid,dof\n3,1\n", "map.csv").unwrap_err();
    assert!(e.to_string().contains("`node` and `component`"), "{e}");
}
