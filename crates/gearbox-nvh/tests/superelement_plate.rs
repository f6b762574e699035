//! An FE housing wall brought in as a superelement, end to end: a simply supported rectangular
//! steel plate discretised here by Mindlin plate elements (bilinear, selectively reduced
//! integration), reduced by Craig-Bampton to four interface nodes (3 DOFs each: the normal
//! displacement and the two slopes) and its fixed-interface modes, written as Matrix Market files
//! in the t-mm-s-N system and loaded as a model. Its natural frequencies against the full FE model
//! (within 1 % below the cut-off) and against Navier's closed form for the simply supported plate,
//! `f_mn = pi/2 (m^2/a^2 + n^2/b^2) sqrt(D / (rho h))`.

use gearbox_nvh::analysis::modes::Modes;
use gearbox_nvh::model::Model;
use nalgebra::{DMatrix, SymmetricEigen};
use serde_json::json;
use std::f64::consts::PI;
use std::path::PathBuf;
use test_support::housing::{craig_bampton, symmetric_mtx};

const A: f64 = 0.6;
const B: f64 = 0.4;
const H: f64 = 0.005;
const E: f64 = 210e9;
const NU: f64 = 0.3;
const RHO: f64 = 7850.0;
/// The mesh the superelement is reduced from (elements 25 mm square).
const NX: usize = 24;
const NY: usize = 16;

fn rigidity() -> f64 {
    E * H.powi(3) / (12.0 * (1.0 - NU * NU))
}

fn navier(m: usize, n: usize) -> f64 {
    let (m, n) = (m as f64, n as f64);
    PI / 2.0 * (m * m / (A * A) + n * n / (B * B)) * (rigidity() / (RHO * H)).sqrt()
}

/// Element matrices of a rectangular `dx` x `dy` Mindlin element, DOFs per node (w, px, py),
/// `px`, `py` the rotations that become the slopes dw/dx, dw/dy in the thin limit; nodes
/// counter-clockwise from (0, 0). Bending by 2x2 Gauss points, shear by one (reduced: no
/// locking), consistent mass with rotary inertia by 2x2 points.
fn element(dx: f64, dy: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let d = rigidity();
    let g = E / (2.0 * (1.0 + NU));
    let ks = 5.0 / 6.0 * g * H;
    let db = DMatrix::from_row_slice(
        3,
        3,
        &[
            d,
            NU * d,
            0.0,
            NU * d,
            d,
            0.0,
            0.0,
            0.0,
            (1.0 - NU) / 2.0 * d,
        ],
    );
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    // Shape functions and their x, y derivatives at (xi, eta).
    let shape = |xi: f64, eta: f64| {
        let mut n = [0.0; 4];
        let mut nx = [0.0; 4];
        let mut ny = [0.0; 4];
        for (k, (a, b)) in corners.iter().enumerate() {
            n[k] = 0.25 * (1.0 + a * xi) * (1.0 + b * eta);
            nx[k] = 0.25 * a * (1.0 + b * eta) * 2.0 / dx;
            ny[k] = 0.25 * b * (1.0 + a * xi) * 2.0 / dy;
        }
        (n, nx, ny)
    };
    let jac = dx * dy / 4.0;
    let mut k = DMatrix::zeros(12, 12);
    let mut m = DMatrix::zeros(12, 12);
    let gp = 1.0 / 3f64.sqrt();
    for (xi, eta) in [(-gp, -gp), (gp, -gp), (gp, gp), (-gp, gp)] {
        let (n, nx, ny) = shape(xi, eta);
        let mut bb = DMatrix::zeros(3, 12);
        let mut nm = DMatrix::zeros(3, 12);
        for i in 0..4 {
            // curvatures: dpx/dx, dpy/dy, dpx/dy + dpy/dx
            bb[(0, 3 * i + 1)] = nx[i];
            bb[(1, 3 * i + 2)] = ny[i];
            bb[(2, 3 * i + 1)] = ny[i];
            bb[(2, 3 * i + 2)] = nx[i];
            for c in 0..3 {
                nm[(c, 3 * i + c)] = n[i];
            }
        }
        k += bb.transpose() * &db * &bb * jac;
        let inertia = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            RHO * H,
            RHO * H.powi(3) / 12.0,
            RHO * H.powi(3) / 12.0,
        ]));
        m += nm.transpose() * inertia * &nm * jac;
    }
    let (n, nx, ny) = shape(0.0, 0.0);
    let mut bs = DMatrix::zeros(2, 12);
    for i in 0..4 {
        // shear: dw/dx - px, dw/dy - py
        bs[(0, 3 * i)] = nx[i];
        bs[(0, 3 * i + 1)] = -n[i];
        bs[(1, 3 * i)] = ny[i];
        bs[(1, 3 * i + 2)] = -n[i];
    }
    k += bs.transpose() * bs * (ks * 4.0 * jac);
    (k, m)
}

/// The assembled plate with the hard simply supported edges removed (w = 0 and the rotation
/// along the edge = 0): `(K, M, node and DOF of each row)`.
fn plate(nx: usize, ny: usize) -> (DMatrix<f64>, DMatrix<f64>, Vec<(usize, usize)>) {
    let (dx, dy) = (A / nx as f64, B / ny as f64);
    let (ke, me) = element(dx, dy);
    let nodes = (nx + 1) * (ny + 1);
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut k = DMatrix::zeros(3 * nodes, 3 * nodes);
    let mut m = DMatrix::zeros(3 * nodes, 3 * nodes);
    for j in 0..ny {
        for i in 0..nx {
            let en = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
            for (a, &na) in en.iter().enumerate() {
                for (b, &nb) in en.iter().enumerate() {
                    for r in 0..3 {
                        for c in 0..3 {
                            k[(3 * na + r, 3 * nb + c)] += ke[(3 * a + r, 3 * b + c)];
                            m[(3 * na + r, 3 * nb + c)] += me[(3 * a + r, 3 * b + c)];
                        }
                    }
                }
            }
        }
    }
    let mut keep = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let x_edge = i == 0 || i == nx;
            let y_edge = j == 0 || j == ny;
            for dof in 0..3 {
                let fixed = match dof {
                    0 => x_edge || y_edge,
                    1 => y_edge, // px along an edge y = const
                    _ => x_edge, // py along an edge x = const
                };
                if !fixed {
                    keep.push((id(i, j), dof));
                }
            }
        }
    }
    let idx: Vec<usize> = keep.iter().map(|&(n, d)| 3 * n + d).collect();
    let sub = |a: &DMatrix<f64>| DMatrix::from_fn(idx.len(), idx.len(), |r, c| a[(idx[r], idx[c])]);
    (sub(&k), sub(&m), keep)
}

fn sorted_frequencies(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
    // M is positive definite: K phi = w^2 M phi through M^-1/2 by Cholesky.
    let l = m.clone().cholesky().unwrap();
    let linv = l.l().try_inverse().unwrap();
    let a = &linv * k * linv.transpose();
    let mut f: Vec<f64> = SymmetricEigen::new((&a + a.transpose()) * 0.5)
        .eigenvalues
        .iter()
        .map(|l| l.max(0.0).sqrt() / (2.0 * PI))
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

/// `a` (SI) as Matrix Market text in the t-mm-s-N system: `K_file = G K_SI S^-1` with the
/// per-row displacement scales `s` (mm per m for w, 1 for slopes and modal amplitudes) and
/// force scales `g` (1 for forces, N mm per N m for moments and modal forces), the inverse of
/// the reader's conversion (time in s: mass converts the same way).
fn mtx_in_mm(a: &DMatrix<f64>, s: &[f64], g: &[f64]) -> String {
    symmetric_mtx(a, |i, j| g[i] / s[j])
}

#[test]
fn a_craig_bampton_plate_matches_the_full_fe_model_and_navier() {
    let (k, m, dofs) = plate(NX, NY);
    let full = sorted_frequencies(&k, &m);
    // The FE plate converges to Navier at the bilinear element's rate h^2: the error of the
    // first six (m, n) modes falls by about 4 from the half-resolution mesh, and the
    // Richardson extrapolation of the two meshes meets the closed form.
    let (kc, mc, _) = plate(NX / 2, NY / 2);
    let coarse = sorted_frequencies(&kc, &mc);
    let mut exact: Vec<f64> = (1..6)
        .flat_map(|i| (1..6).map(move |j| navier(i, j)))
        .collect();
    exact.sort_by(f64::total_cmp);
    for j in 0..6 {
        let (fine, crude, nav) = (full[j], coarse[j], exact[j]);
        let rate = (crude - nav) / (fine - nav);
        let extrapolated = (4.0 * fine - crude) / 3.0;
        println!(
            "FE {fine:.2} Hz ({:+.2e}), half mesh {crude:.2} Hz, ratio {rate:.2}, extrapolated {:+.2e}",
            fine / nav - 1.0,
            extrapolated / nav - 1.0
        );
        assert!(
            (fine / nav - 1.0).abs() < 0.02,
            "FE {fine} Hz against Navier {nav} Hz"
        );
        assert!((3.0..5.0).contains(&rate), "mode {j}: error ratio {rate}");
        assert!(
            (extrapolated / nav - 1.0).abs() < 5e-3,
            "mode {j}: extrapolated {extrapolated} Hz, Navier {nav} Hz"
        );
    }
    // Interface: four interior nodes (bearing seats), all three DOFs each.
    let seats = [(6, 4), (18, 4), (6, 12), (18, 12)];
    let node = |(i, j): (usize, usize)| j * (NX + 1) + i;
    let bound: Vec<usize> = seats
        .iter()
        .flat_map(|&p| (0..3).map(move |d| (node(p), d)))
        .map(|nd| dofs.iter().position(|&x| x == nd).unwrap())
        .collect();
    let modes = 30;
    let r = craig_bampton(&k, &m, &bound, modes);
    let (mr, kr, top) = (r.m, r.k, r.frequencies_hz[modes - 1]);
    // Write the reduced plate in t-mm-s-N: rows are w (mm), slopes (1) and modal amplitudes (1).
    let nb = bound.len();
    let s: Vec<f64> = (0..nb + modes)
        .map(|r| if r < nb && r % 3 == 0 { 1e3 } else { 1.0 })
        .collect();
    let g: Vec<f64> = (0..nb + modes)
        .map(|r| if r < nb && r % 3 == 0 { 1.0 } else { 1e3 })
        .collect();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("se_plate");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("k.mtx"), mtx_in_mm(&kr, &s, &g)).unwrap();
    std::fs::write(dir.join("m.mtx"), mtx_in_mm(&mr, &s, &g)).unwrap();
    let mut map = String::from("node,component\n");
    for &p in &seats {
        // w as z (3), the slopes as rotations about y and x (5, 4).
        for c in [3, 5, 4] {
            map += &format!("{},{c}\n", node(p) + 1);
        }
    }
    for j in 0..modes {
        map += &format!("{},0\n", 9001 + j);
    }
    std::fs::write(dir.join("dofs.csv"), map).unwrap();
    let text = json!({
        "name": "PlateSE",
        "coordinates": [],
        "superelements": [{
            "name": "hsg",
            "units": {"length": "mm", "mass": "t", "time": "s", "force": "N"},
            "dof_map": "dofs.csv",
            "matrix_market": {"mass": "m.mtx", "stiffness": "k.mtx"}
        }]
    });
    let model = Model::from_json_in(&text.to_string(), "plate", Some(&dir))
        .unwrap_or_else(|e| panic!("{e}"));
    let reduced = Modes::compute(&model.structure()).frequencies_hz();
    let cut_off = 0.5 * top;
    let mut compared = 0;
    for (r, f) in reduced.iter().zip(&full) {
        if *f > cut_off {
            break;
        }
        compared += 1;
        println!("reduced {r:.3} Hz, full {f:.3} Hz, {:+.2e}", r / f - 1.0);
        assert!(
            *r >= f * (1.0 - 1e-9),
            "a reduced basis is stiffer than the full model"
        );
        assert!(r / f - 1.0 <= 0.01, "reduced {r} Hz, full {f} Hz");
    }
    assert!(
        compared >= 10,
        "{compared} modes below the cut-off {cut_off} Hz"
    );
}
