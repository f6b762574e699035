//! Frequency-domain superposition of tooth-indexed excitation against analytic spectra and the
//! benchmark's independently checked panel amplitude (docs/model.md section 1).

mod common;

use common::{fourier_excitation, tooth_errors_4x6};
use gearbox_nvh::analysis::harmonic::{direct, mesh_order_load};
use gearbox_nvh::analysis::sidebands::{
    hunting_cycle, line_index, spectrum, ForceModel, Line, SpectrumOptions,
};
use gearbox_nvh::excitation::{Excitation, FourierSeries, MeshExcitation, ToothIndexed};
use gearbox_nvh::model::format::Harmonic;
use gearbox_nvh::model::{Model, ModelFile, Structure};
use std::f64::consts::TAU;

const KG: f64 = 1.2e9;

/// The benchmark with its equivalent force removed and a 1x TE of `te1` (m).
fn benchmark(te1: f64) -> (ModelFile, Structure) {
    let mut spec = Model::benchmark().spec().clone();
    spec.meshes[0].excitation.force_amp = 0.0;
    spec.meshes[0].transmission_error.harmonics = vec![Harmonic {
        amp: te1,
        phase: 0.0,
    }];
    let s = Structure::assemble(&spec);
    (spec, s)
}

/// The benchmark (mesh TE 0) with a 4/6-tooth mesh, and its structure.
fn benchmark_4x6() -> (ModelFile, Structure) {
    let (mut spec, _) = benchmark(0.0);
    spec.meshes[0].pinion.teeth = 4;
    spec.meshes[0].gear.teeth = 6;
    let s = Structure::assemble(&spec);
    (spec, s)
}

fn options(force: ForceModel) -> SpectrumOptions {
    SpectrumOptions {
        rpm: 3000.0,
        load: 0.0,
        samples_per_mesh: 8,
        force,
    }
}

fn with_tooth(spec: &ModelFile, tooth: ToothIndexed, kappa1: f64, te1: f64) -> Excitation {
    fourier_excitation(&spec.meshes[0], KG, te1, kappa1, tooth)
}

/// Orders `(h, kp, kg)`: the mesh line, its first pinion and gear sidebands, 2 x GMF and its
/// first pinion sideband.
const GMF_AND_FIRST_SIDEBANDS: [(i64, i64, i64); 7] = [
    (1, 0, 0),
    (1, -1, 0),
    (1, 1, 0),
    (1, 0, 1),
    (1, 0, -1),
    (2, 0, 0),
    (2, 1, 0),
];

/// The line indices of the orders `(h, kp, kg)` of a `zp`/`zg`-tooth pair.
fn line_indices(zp: u32, zg: u32, orders: &[(i64, i64, i64)]) -> Vec<u64> {
    orders
        .iter()
        .map(|&(h, kp, kg)| line_index(zp, zg, h, kp, kg))
        .collect()
}

/// The largest mesh-force line.
fn largest_mesh_force(lines: &[Line]) -> f64 {
    lines
        .iter()
        .map(|l| l.mesh_force.norm())
        .fold(0.0, f64::max)
}

/// Every mesh-force line against the DFT line of the settled time series `steady` (one
/// hunting cycle).
fn assert_lines_match_the_dft(lines: &[Line], steady: &[f64]) {
    let scale = largest_mesh_force(lines);
    for l in lines {
        let want = dft_line(steady, l.index as usize);
        assert!(
            (l.mesh_force - want).norm() < 2e-4 * want.norm() + 1e-6 * scale,
            "line {} ({} Hz): {} vs {want}",
            l.index,
            l.freq_hz,
            l.mesh_force
        );
    }
}

#[test]
fn hunting_cycle_and_line_indices_of_the_23_67_pair() {
    assert_eq!(hunting_cycle(23, 67), 1541);
    assert_eq!(hunting_cycle(20, 30), 60);
    assert_eq!(line_index(23, 67, 1, 0, 0), 1541);
    assert_eq!(line_index(23, 67, 1, -1, 0), 1541 - 67);
    assert_eq!(line_index(23, 67, 0, 0, 1), 23);
}

#[test]
fn mesh_te_line_reproduces_the_benchmark_panel_amplitude() {
    // docs/model.md: E_1 = 100 N / kg instead of the 100 N force gives the benchmark's 1.3914e-7 m
    // panel amplitude, up to the mesh-damping term c_m e' (about 0.02 %).
    let (spec, s) = benchmark(100.0 / KG);
    let ex = Excitation::from_mesh(&spec.meshes[0]);
    let j = line_index(23, 67, 1, 0, 0);
    let line = &spectrum(&s, 0, &ex, &options(ForceModel::MeanStiffness), &[j])[0];
    assert!((line.freq_hz - 1150.0).abs() < 1e-9);
    let u = line.response[3].norm();
    assert!((u / 1.3914e-7 - 1.0).abs() < 5e-4, "panel {u}");
    // The harmonic balance with constant stiffness is the same linear model.
    let hb = &spectrum(&s, 0, &ex, &options(ForceModel::Parametric), &[j])[0];
    assert!((hb.response[3] - line.response[3]).norm() < 1e-9 * u);
    assert!((hb.mesh_force - line.mesh_force).norm() < 1e-9 * line.mesh_force.norm());
    // Same as the existing order analysis of the model file.
    let omega = TAU * 1150.0;
    let q = direct(&s, omega, &mesh_order_load(&spec, &s, 1, omega));
    assert!((line.response[3] - q[3]).norm() < 1e-9 * q[3].norm());
}

#[test]
fn gear_runout_appears_at_the_gear_order() {
    let (spec, s) = benchmark(0.0);
    let ex = with_tooth(
        &spec,
        ToothIndexed::new(&[], &[], (0.0, 0.0), (7e-6, -0.4)).unwrap(),
        0.0,
        0.0,
    );
    let jg = line_index(23, 67, 0, 0, 1);
    let lines = spectrum(
        &s,
        0,
        &ex,
        &options(ForceModel::MeanStiffness),
        &[jg, jg + 1],
    );
    assert!((lines[0].freq_hz - 3000.0 / 60.0 * 23.0 / 67.0).abs() < 1e-9);
    assert!((lines[0].te - num_complex::Complex64::from_polar(7e-6, -0.4)).norm() < 1e-15);
    assert!(lines[1].te.norm() < 1e-18);
}

#[test]
fn per_tooth_errors_are_periodic_in_the_pinion_rotation() {
    // A tooth-error sequence eps_i = a cos(2 * 2 pi i / 23) is the pinion's 2nd shaft order;
    // the spline between teeth adds only small aliases at the mesh sidebands f_m -+ 2 f_p.
    let (spec, s) = benchmark(0.0);
    let a = 2e-6;
    let errs: Vec<f64> = (0..23)
        .map(|i| a * (2.0 * TAU * i as f64 / 23.0).cos())
        .collect();
    let ex = with_tooth(
        &spec,
        ToothIndexed::new(&errs, &[], (0.0, 0.0), (0.0, 0.0)).unwrap(),
        0.0,
        0.0,
    );
    let idx = [
        line_index(23, 67, 0, 2, 0),
        line_index(23, 67, 1, -2, 0),
        line_index(23, 67, 1, 2, 0),
        line_index(23, 67, 0, 1, 0),
    ];
    let lines = spectrum(&s, 0, &ex, &options(ForceModel::MeanStiffness), &idx);
    assert!(
        (lines[0].te.norm() / a - 1.0).abs() < 3e-4 && lines[0].te.arg().abs() < 1e-3,
        "{}",
        lines[0].te
    );
    for l in &lines[1..3] {
        assert!(
            l.te.norm() < 2e-4 * a && l.te.norm() > 1e-6 * a,
            "alias {}: {}",
            l.index,
            l.te.norm()
        );
    }
    assert!(lines[3].te.norm() < 1e-12 * a);
}

#[test]
fn pure_runout_with_constant_stiffness_is_a_single_shaft_order_line() {
    let (spec, s) = benchmark(0.0);
    let (eps, psi) = (10e-6, 0.7);
    let ex = with_tooth(
        &spec,
        ToothIndexed::new(&[], &[], (eps, psi), (0.0, 0.0)).unwrap(),
        0.0,
        0.0,
    );
    let jp = line_index(23, 67, 0, 1, 0);
    let idx = [
        jp,
        line_index(23, 67, 1, -1, 0),
        line_index(23, 67, 1, 0, 0),
        line_index(23, 67, 1, 1, 0),
        2 * jp,
    ];
    let lines = spectrum(&s, 0, &ex, &options(ForceModel::MeanStiffness), &idx);
    assert!((lines[0].freq_hz - 50.0).abs() < 1e-9);
    assert!(
        (lines[0].te.norm() - eps).abs() < 1e-12 * eps && (lines[0].te.arg() - psi).abs() < 1e-9
    );
    let u = lines[0].response[3].norm();
    assert!(u > 0.0);
    for l in &lines[1..] {
        assert!(
            l.te.norm() < 1e-12 * eps && l.response[3].norm() < 1e-9 * u,
            "line {}",
            l.index
        );
    }
}

#[test]
fn runout_through_stiffness_variation_gives_the_two_modulation_sidebands() {
    // On rigid supports delta = 0 and F_m = -k(1 + kappa cos(phi + chi)) eps cos(theta_p + psi):
    // sidebands at f_m -+ f_p of k kappa eps / 2 with phases chi -+ psi + pi, nothing at
    // f_m +- 2 f_p.
    let (mut spec, _) = benchmark(0.0);
    for sp in &mut spec.springs {
        sp.stiffness *= 1e6;
    }
    let s = Structure::assemble(&spec);
    let (eps, psi, kappa, chi) = (10e-6, 0.7, 0.15, 0.3);
    let ex = with_tooth(
        &spec,
        ToothIndexed::new(&[], &[], (eps, psi), (0.0, 0.0)).unwrap(),
        kappa,
        0.0,
    );
    let idx = [
        line_index(23, 67, 1, -1, 0),
        line_index(23, 67, 1, 1, 0),
        line_index(23, 67, 1, 0, 0),
        line_index(23, 67, 1, 2, 0),
        line_index(23, 67, 1, -2, 0),
    ];
    let lines = spectrum(&s, 0, &ex, &options(ForceModel::Parametric), &idx);
    let amp = KG * kappa * eps / 2.0;
    for (l, phase) in lines[..2].iter().zip([chi - psi, chi + psi]) {
        // Rigid within 1e-5: the supports are 1e5 times stiffer than the mesh.
        let want = -num_complex::Complex64::from_polar(amp, phase);
        assert!(
            (l.mesh_force - want).norm() < 1e-4 * amp,
            "line {}: {}",
            l.index,
            l.mesh_force
        );
    }
    for l in &lines[2..] {
        assert!(
            l.mesh_force.norm() < 1e-9 * amp,
            "line {}: {}",
            l.index,
            l.mesh_force.norm()
        );
    }
}

/// Single-sided DFT bin of a sampled periodic signal, written out independently.
fn dft_line(x: &[f64], j: usize) -> num_complex::Complex64 {
    let n = x.len();
    let s: num_complex::Complex64 = x
        .iter()
        .enumerate()
        .map(|(i, v)| {
            v * num_complex::Complex64::from_polar(1.0, -TAU * ((j * i) % n) as f64 / n as f64)
        })
        .sum();
    s * (2.0 / n as f64)
}

#[test]
fn harmonic_balance_at_low_speed_is_the_quasi_static_mesh_force() {
    // At 1 rpm (f_m = 0.38 Hz, far below the first mode) the periodic steady state is the
    // static solution at every position: compare the harmonic balance with the spectrum of
    // quasi_static::mesh_force over the hunting-tooth cycle (stiffness variation, two TE
    // harmonics, pinion and gear runout, static load, all at once).
    let (spec, s) = benchmark(0.0);
    let mut ex = with_tooth(
        &spec,
        ToothIndexed::new(&[], &[], (10e-6, 0.7), (6e-6, -1.2)).unwrap(),
        0.15,
        2e-6,
    );
    if let MeshExcitation::Fourier(f) = &mut ex.source {
        f.te = FourierSeries::new(
            0.3e-6,
            &[
                Harmonic {
                    amp: 2e-6,
                    phase: 0.1,
                },
                Harmonic {
                    amp: 0.7e-6,
                    phase: 2.0,
                },
            ],
        );
    }
    let f0 = 8000.0;
    let opt = SpectrumOptions {
        rpm: 1.0,
        load: f0,
        samples_per_mesh: 16,
        force: ForceModel::Parametric,
    };
    let n = 1541 * 16;
    let force: Vec<f64> = (0..n)
        .map(|i| {
            let th = TAU * 67.0 * i as f64 / n as f64; // 67 pinion revolutions
            let a = gearbox_nvh::excitation::MeshArg {
                phi: 23.0 * th,
                theta_p: th,
                theta_g: th * 23.0 / 67.0,
                load: f0,
                ..Default::default()
            };
            gearbox_nvh::excitation::quasi_static::mesh_force(&s, 0, &ex, f0, &a).force
        })
        .collect();
    let idx = line_indices(
        23,
        67,
        &[&[(0, 1, 0)][..], &GMF_AND_FIRST_SIDEBANDS, &[(1, 2, 0)]].concat(),
    );
    let lines = spectrum(&s, 0, &ex, &opt, &idx);
    let scale = largest_mesh_force(&lines);
    for l in &lines {
        let want = dft_line(&force, l.index as usize);
        assert!(
            (l.mesh_force - want).norm() < 1e-5 * scale,
            "line {}: {} vs {want}",
            l.index,
            l.mesh_force
        );
    }
    // The runout sidebands are there and not negligible.
    assert!(lines[2].mesh_force.norm() > 1e-3 * scale && lines[4].mesh_force.norm() > 1e-3 * scale);
}

/// Fixed-step RK4 of `M q'' + C_s q' + K_s q = G (F0 - F_m)`, `F_m = k_m (delta - e) +
/// c_m (delta' - e')` (no backlash), returning the mesh force at the start of every step.
fn integrate_mesh_force(
    s: &Structure,
    ex: &Excitation,
    f0: f64,
    rpm: f64,
    dt: f64,
    steps: usize,
) -> Vec<f64> {
    use gearbox_nvh::excitation::MeshArg;
    use nalgebra::DVector;
    let row = &s.meshes[0];
    let w = rpm / 60.0 * TAU;
    let n = s.dof();
    let force = |t: f64, y: &DVector<f64>| -> f64 {
        let m = ex.sample(&MeshArg::kinematic(
            t,
            w * t,
            w,
            row.pinion_teeth,
            row.gear_teeth,
            f0,
        ));
        let (q, v) = (y.rows(0, n), y.rows(n, n));
        m.k * (row.g.dot(&q) - m.e) + row.c_mesh * (row.g.dot(&v) - m.e_dot)
    };
    let rhs = |t: f64, y: &DVector<f64>| -> DVector<f64> {
        let (q, v) = (y.rows(0, n).into_owned(), y.rows(n, n).into_owned());
        let f = &row.g * (f0 - force(t, y)) - &s.c_s * &v - &s.k_s * &q;
        let a = DVector::from_fn(n, |i, _| f[i] / s.m[(i, i)]);
        let mut d = DVector::zeros(2 * n);
        d.rows_mut(0, n).copy_from(&v);
        d.rows_mut(n, n).copy_from(&a);
        d
    };
    let mut y = DVector::zeros(2 * n);
    let mut out = Vec::with_capacity(steps);
    for i in 0..steps {
        let t = i as f64 * dt;
        out.push(force(t, &y));
        let k1 = rhs(t, &y);
        let k2 = rhs(t + dt / 2.0, &(&y + &k1 * (dt / 2.0)));
        let k3 = rhs(t + dt / 2.0, &(&y + &k2 * (dt / 2.0)));
        let k4 = rhs(t + dt, &(&y + &k3 * dt));
        y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
    out
}

#[test]
fn harmonic_balance_matches_a_time_integration_of_the_periodic_model() {
    // The benchmark structure with a 4/6-tooth mesh (hunting cycle of 12 mesh cycles, 60 ms at
    // 3000 rpm) so an independent RK4 run reaches the periodic steady state quickly: stiffness
    // variation, mesh TE, both runouts and a static load; the mesh-force lines of the settled
    // run (DFT over one hunting cycle) against the harmonic balance.
    let (spec, s) = benchmark_4x6();
    let ex = with_tooth(
        &spec,
        ToothIndexed::new(&[], &[], (5e-6, 0.7), (3e-6, -1.2)).unwrap(),
        0.2,
        1e-6,
    );
    let (f0, rpm) = (5000.0, 3000.0);
    let per_mesh = 512;
    let dt = 60.0 / (rpm * 4.0) / per_mesh as f64;
    let cycle = 12 * per_mesh;
    let settle = 5 * cycle; // 0.3 s: the slowest mode (416 Hz, zeta 0.02) decays by 1e-7
    let fm = integrate_mesh_force(&s, &ex, f0, rpm, dt, settle + cycle);
    let steady = &fm[settle..];
    let idx = line_indices(
        4,
        6,
        &[&GMF_AND_FIRST_SIDEBANDS[..], &[(0, 1, 0), (0, 0, 1)]].concat(),
    );
    let opt = SpectrumOptions {
        rpm,
        load: f0,
        samples_per_mesh: 32,
        force: ForceModel::Parametric,
    };
    let lines = spectrum(&s, 0, &ex, &opt, &idx);
    assert_lines_match_the_dft(&lines, steady);
    // Sidebands are really there (runout modulated by the stiffness variation).
    let mesh_line = lines[0].mesh_force.norm();
    assert!(lines[1..5]
        .iter()
        .all(|l| l.mesh_force.norm() > 1e-2 * mesh_line));
}

#[test]
fn mean_stiffness_superposition_matches_a_time_integration_with_tooth_errors() {
    // Constant stiffness, per-tooth errors of both gears, runout and mesh TE on the 4/6-tooth
    // benchmark: every line of the settled RK4 mesh force is the superposition's.
    let (spec, s) = benchmark_4x6();
    let tooth = tooth_errors_4x6();
    let ex = with_tooth(&spec, tooth, 0.0, 1e-6);
    let rpm = 3000.0;
    let per_mesh = 512;
    let dt = 60.0 / (rpm * 4.0) / per_mesh as f64;
    let cycle = 12 * per_mesh;
    let fm = integrate_mesh_force(&s, &ex, 0.0, rpm, dt, 6 * cycle);
    let steady = &fm[5 * cycle..];
    let idx: Vec<u64> = (1..=30).collect(); // every line up to 2.5 x GMF
    let opt = SpectrumOptions {
        rpm,
        load: 0.0,
        samples_per_mesh: 64,
        force: ForceModel::MeanStiffness,
    };
    let lines = spectrum(&s, 0, &ex, &opt, &idx);
    assert_lines_match_the_dft(&lines, steady);
}

#[test]
fn lines_around_lists_mesh_harmonics_and_their_sidebands() {
    let v = gearbox_nvh::analysis::sidebands::lines_around(23, 67, 1, 1);
    // h = 0: f_g, f_p - f_g, f_p, f_p + f_g; h = 1: the 9 lines around f_m.
    assert_eq!(v.len(), 4 + 9);
    assert!(v.contains(&line_index(23, 67, 1, -1, 1)) && v.contains(&line_index(23, 67, 0, 1, -1)));
    assert!(v.windows(2).all(|w| w[0] < w[1]));
}
