//! The benchmark with its housing (seat, panel and what lies between) as a superelement whose
//! matrices a test or an example computes: the files it writes and the model text over them.

use nalgebra::DMatrix;
use serde_json::json;
use std::path::Path;

/// `a` as a symmetric coordinate Matrix Market file (lower triangle, 17 digits).
pub fn write_symmetric_mtx(path: &Path, a: &DMatrix<f64>) {
    std::fs::write(path, symmetric_mtx(a, |_, _| 1.0)).unwrap();
}

/// The symmetric coordinate Matrix Market text of `a` with entry `(i, j)` multiplied by
/// `scale(i, j)` (a change of units).
pub fn symmetric_mtx(a: &DMatrix<f64>, scale: impl Fn(usize, usize) -> f64) -> String {
    let n = a.nrows();
    let mut text = format!(
        "%%MatrixMarket matrix coordinate real symmetric\n{n} {n} {}\n",
        n * (n + 1) / 2
    );
    for j in 0..n {
        for i in j..n {
            let v = 0.5 * (a[(i, j)] + a[(j, i)]) * scale(i, j);
            text += &format!("{} {} {v:.17e}\n", i + 1, j + 1);
        }
    }
    text
}

/// Write `m.mtx`, `k.mtx` and `dofs.csv` into `dir`: rows seat (grid 3, x), panel (grid 4, x),
/// then one scalar point per further row (101, 102, ...: the modal coordinates).
pub fn write_housing(dir: &Path, m: &DMatrix<f64>, k: &DMatrix<f64>) {
    std::fs::create_dir_all(dir).unwrap();
    write_symmetric_mtx(&dir.join("m.mtx"), m);
    write_symmetric_mtx(&dir.join("k.mtx"), k);
    let mut dofs = "node,component\n3,1\n4,1\n".to_string();
    for j in 0..m.nrows() - 2 {
        dofs += &format!("{},0\n", 101 + j);
    }
    std::fs::write(dir.join("dofs.csv"), dofs).unwrap();
}

/// The benchmark model with the housing of [`write_housing`] (SI units) in place of its seat,
/// panel and wall spring, on the mount `hsg_k4`.
pub fn benchmark_with_housing() -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(gearbox_nvh::model::BENCHMARK_JSON).unwrap();
    v["coordinates"] = json!(v["coordinates"].as_array().unwrap()[..2].to_vec());
    v["springs"] = json!([
        v["springs"][0].clone(),
        v["springs"][1].clone(),
        {"name": "hsg_k4", "from": "hsg_panel", "to": "ground", "stiffness": 1.5e8}
    ]);
    v["superelements"] = json!([{
        "name": "hsg",
        "units": {"length": "m", "mass": "kg", "time": "s", "force": "N"},
        "dof_map": "dofs.csv",
        "matrix_market": {"mass": "m.mtx", "stiffness": "k.mtx"},
        "interface": [
            {"node": 3, "component": 1, "name": "hsg_seat"},
            {"node": 4, "component": 1, "name": "hsg_panel"}
        ]
    }]);
    v
}

/// A Craig-Bampton reduction: the reduced matrices over [interface DOFs, modes], the
/// transformation `T` (full DOFs = `T` reduced DOFs) and the kept fixed-interface frequencies.
pub struct Reduction {
    pub m: DMatrix<f64>,
    pub k: DMatrix<f64>,
    pub t: DMatrix<f64>,
    pub frequencies_hz: Vec<f64>,
}

/// Craig-Bampton reduction of `(K, M)` to the rows `bound` (kept in that order) and the first
/// `modes` fixed-interface modes (mass-normalised): the static constraint modes
/// `-K_ii^-1 K_ib` and the modes of `(K_ii, M_ii)`.
pub fn craig_bampton(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    bound: &[usize],
    modes: usize,
) -> Reduction {
    let n = k.nrows();
    let inner: Vec<usize> = (0..n).filter(|i| !bound.contains(i)).collect();
    let sub = |a: &DMatrix<f64>, r: &[usize], c: &[usize]| {
        DMatrix::from_fn(r.len(), c.len(), |i, j| a[(r[i], c[j])])
    };
    let (kii, mii, kib) = (
        sub(k, &inner, &inner),
        sub(m, &inner, &inner),
        sub(k, &inner, bound),
    );
    let linv = mii.cholesky().unwrap().l().try_inverse().unwrap();
    let a = &linv * &kii * linv.transpose();
    let eig = nalgebra::SymmetricEigen::new((&a + a.transpose()) * 0.5);
    let mut order: Vec<usize> = (0..inner.len()).collect();
    order.sort_by(|&x, &y| eig.eigenvalues[x].total_cmp(&eig.eigenvalues[y]));
    let phi = linv.transpose()
        * DMatrix::from_fn(inner.len(), modes, |i, j| eig.eigenvectors[(i, order[j])]);
    let psi = -kii.lu().solve(&kib).unwrap();
    let nb = bound.len();
    let mut t = DMatrix::zeros(n, nb + modes);
    for (a, &b) in bound.iter().enumerate() {
        t[(b, a)] = 1.0;
    }
    for (r, &i) in inner.iter().enumerate() {
        for c in 0..nb {
            t[(i, c)] = psi[(r, c)];
        }
        for c in 0..modes {
            t[(i, nb + c)] = phi[(r, c)];
        }
    }
    let frequencies_hz = (0..modes)
        .map(|j| eig.eigenvalues[order[j]].max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    Reduction {
        m: t.transpose() * m * &t,
        k: t.transpose() * k * &t,
        t,
        frequencies_hz,
    }
}

/// A housing chain: seat (boundary), `n` inner masses, panel (boundary); springs between
/// neighbours. Full mass and stiffness over [seat, inner..., panel].
pub struct Chain {
    pub masses: Vec<f64>,
    pub springs: Vec<f64>,
}

impl Chain {
    pub fn new(n: usize) -> Chain {
        let mut masses = vec![12.0];
        masses.extend((0..n).map(|i| 0.4 + 0.05 * i as f64));
        masses.push(25.0);
        let springs = (0..=n).map(|i| 3.0e9 * (1.0 + 0.1 * i as f64)).collect();
        Chain { masses, springs }
    }

    pub fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.masses.len();
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(self.masses.clone()));
        let mut k = DMatrix::zeros(n, n);
        for (i, &ki) in self.springs.iter().enumerate() {
            k[(i, i)] += ki;
            k[(i + 1, i + 1)] += ki;
            k[(i, i + 1)] -= ki;
            k[(i + 1, i)] -= ki;
        }
        (m, k)
    }
}

/// The wall: n inner masses of 25 kg / n (the benchmark's wall mass spread), springs keeping
/// k34 = 4e8 N/m in series; seat 12 kg, panel 25 kg at the ends.
pub fn wall(inner: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = inner + 2;
    let mut m = DMatrix::zeros(n, n);
    m[(0, 0)] = 12.0;
    m[(n - 1, n - 1)] = 25.0;
    for i in 1..=inner {
        m[(i, i)] = 25.0 / inner as f64;
    }
    let k_link = 4e8 * (inner + 1) as f64;
    let mut k = DMatrix::zeros(n, n);
    for i in 0..n - 1 {
        k[(i, i)] += k_link;
        k[(i + 1, i + 1)] += k_link;
        k[(i, i + 1)] -= k_link;
        k[(i + 1, i)] -= k_link;
    }
    (m, k)
}

/// Write the wall of `dofs - 2` inner masses, Craig-Bampton-reduced to seat, panel and every
/// fixed-interface mode, into `dir`, and return the benchmark over it (the FE side's work).
pub fn write_wall_superelement(dofs: usize, dir: &Path) -> serde_json::Value {
    let (m, k) = wall(dofs - 2);
    let r = craig_bampton(&k, &m, &[0, dofs - 1], dofs - 2);
    let (mr, kr) = (r.m, r.k);
    write_housing(dir, &mr, &kr);
    benchmark_with_housing()
}

/// The growth exponent of a cost `y(n)`: the least-squares slope of `ln y` against `ln n` over
/// the pairs with `n >= from` (`ys` may be shorter than `ns`: the first sizes), with the first
/// and last `n` used; `None` with fewer than two pairs.
pub fn growth_exponent(ns: &[f64], ys: &[f64], from: f64) -> Option<(f64, f64, f64)> {
    let (lx, ly): (Vec<f64>, Vec<f64>) = ns
        .iter()
        .zip(ys)
        .filter(|(&n, _)| n >= from)
        .map(|(n, y)| (n.ln(), y.ln()))
        .unzip();
    if lx.len() < 2 {
        return None;
    }
    let k = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / k, ly.iter().sum::<f64>() / k);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    Some((sxy / sxx, lx[0].exp(), lx[lx.len() - 1].exp()))
}

/// The superelement sizes of the scale examples, 4 to 3000 DOFs, within the command line's
/// `[MAX_N [MIN_N]]` (default: up to 1000).
pub fn sizes_from_args() -> Vec<usize> {
    let arg = |k: usize, default: usize| {
        std::env::args()
            .nth(k)
            .map_or(default, |a| a.parse().expect("a number of DOFs"))
    };
    let (max_n, min_n) = (arg(1, 1000), arg(2, 0));
    [4, 16, 64, 128, 256, 512, 1000, 2000, 3000]
        .into_iter()
        .filter(|&n| (min_n..=max_n).contains(&n))
        .collect()
}
