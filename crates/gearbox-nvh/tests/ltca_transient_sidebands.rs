//! Issue 5, verification: tooth-indexed data (per-tooth errors of both gears) and runout of
//! both shafts produce lines at `h f_m + kp f_p + kg f_g`, the sidebands `f_m +- k f_shaft`
//! among them, whose amplitudes in the settled transient response equal the frequency-domain
//! superposition `analysis::sidebands::spectrum`.
//!
//! A 4/6-tooth variant of the benchmark keeps the hunting-tooth cycle short: lcm(4, 6) = 12
//! mesh cycles, 30 ms at 6000 rpm (f_m = 400 Hz next to the 415 Hz mode, f_p = 100 Hz,
//! f_g = 66.7 Hz, line spacing f_m / 12 = 33.3 Hz). The transient starts from the static state
//! and settles for 0.45 s (the slowest mode, 415 Hz with zeta 0.02, decays by 5e-11); the lines are a DFT over one
//! hunting cycle. Backlash 0 (linear mesh).

mod common;

use common::{benchmark_with, fourier_excitation, mean_stiffness, output_index, tooth_errors_4x6};
use gearbox_nvh::analysis::sidebands::{line_index, spectrum, ForceModel, Line, SpectrumOptions};
use gearbox_nvh::excitation::{Excitation, ToothIndexed};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use num_complex::Complex64;
use std::f64::consts::TAU;

const RPM: f64 = 6000.0;
const KG: f64 = 1.2e9;
const ZP: u32 = 4;
const ZG: u32 = 6;
const CYCLE: u64 = 12;

fn model(f0: f64) -> Model {
    benchmark_with(|v| {
        let m = &mut v["meshes"][0];
        m["excitation"]["force_amp"] = 0.0.into();
        m["pinion"]["teeth"] = ZP.into();
        m["gear"]["teeth"] = ZG.into();
        v["operating"]["speed_rpm"] = RPM.into();
        v["operating"]["mesh_load"] = f0.into();
    })
}

/// Mesh TE `te1 cos(phi)`, stiffness `k (1 + kappa1 cos(phi + 0.3))`, and tooth data.
fn excitation(m: &Model, tooth: ToothIndexed, te1: f64, kappa1: f64) -> Excitation {
    fourier_excitation(&m.spec().meshes[0], KG, te1, kappa1, tooth)
}

/// Single-sided lines `j = 1..=max_line` (multiples of `f_m / 12`) of outputs `idx` over one
/// hunting cycle of the settled transient, `per_mesh` samples per mesh period.
fn transient_lines(
    m: &Model,
    ex: &Excitation,
    idx: &[usize],
    max_line: usize,
    per_mesh: usize,
) -> Vec<Vec<Complex64>> {
    let mut sim = Simulator::new(m, &SolverOptions::default()).unwrap();
    sim.set_mesh_excitation(0, ex).unwrap();
    let t0 = 0.45;
    sim.advance_to(t0).unwrap();
    let f_m = f64::from(ZP) * RPM / 60.0;
    let n = CYCLE as usize * per_mesh;
    let period = CYCLE as f64 / f_m;
    let mut acc = vec![vec![Complex64::default(); max_line]; idx.len()];
    for k in 0..n {
        // t0 is a whole number of hunting cycles (0.45 s = 15 x 30 ms), so k indexes the cycle.
        let t = t0 + period * (k + 1) as f64 / n as f64;
        sim.advance_to(t).unwrap();
        for (a, &i) in acc.iter_mut().zip(idx) {
            let x = sim.outputs()[i];
            for (j, z) in a.iter_mut().enumerate() {
                let phase = ((j + 1) * (k + 1)) % n;
                *z += x * Complex64::from_polar(1.0, -TAU * phase as f64 / n as f64);
            }
        }
    }
    for z in acc.iter_mut().flatten() {
        *z *= 2.0 / n as f64;
    }
    acc
}

/// Compare the transient lines with the superposition; returns the worst relative error of
/// the lines above 1e-4 of the largest.
fn compare(what: &str, td: &[Complex64], fd: &[Complex64], freq: &[f64], tol: f64) -> f64 {
    let scale = fd.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for ((t, f), hz) in td.iter().zip(fd).zip(freq) {
        let err = (t - f).norm();
        println!(
            "{what} {hz:7.2} Hz: transient {:.5e} superposition {:.5e} rel {:.2e}",
            t.norm(),
            f.norm(),
            err / f.norm()
        );
        assert!(
            err < tol * f.norm() + FLOOR * scale,
            "{what} at {hz} Hz: transient {t} vs superposition {f}"
        );
        if f.norm() > 1e-4 * scale {
            worst = worst.max(err / f.norm());
        }
    }
    worst
}

/// The lines `f_m -+ (kp f_p + kg f_g)` must be present: at least `frac` of the largest line.
fn assert_sidebands(
    what: &str,
    fd: &[Line],
    orders: &[(i64, i64)],
    pick: impl Fn(&Line) -> f64,
    frac: f64,
) {
    let at = |j: u64| pick(&fd[j as usize - 1]);
    let mesh = fd.iter().map(&pick).fold(0.0, f64::max);
    for &(kp, kg) in orders {
        for s in [-1, 1] {
            let j = line_index(ZP, ZG, 1, s * kp, s * kg);
            assert!(
                at(j) > frac * mesh,
                "{what}: sideband ({kp}, {kg}) x {s} at line {j} is {:e}, largest line {mesh:e}",
                at(j)
            );
        }
    }
}

/// The transient lines of the panel displacement and of the mesh force (up to `MAX_LINE`).
fn panel_and_mesh_force_lines(m: &Model, ex: &Excitation) -> Vec<Vec<Complex64>> {
    let idx = [
        output_index(m, "hsg_panel_u"),
        output_index(m, "gr_mesh_force"),
    ];
    transient_lines(m, ex, &idx, MAX_LINE, 64)
}

/// Compare the transient lines `td` of the panel (coordinate `ip`) and of the mesh force with
/// the superposition `fd`; print the worst relative errors.
fn compare_panel_and_mesh_force(td: &[Vec<Complex64>], fd: &[Line], ip: usize) {
    let freq: Vec<f64> = fd.iter().map(|l| l.freq_hz).collect();
    let fd_u: Vec<Complex64> = fd.iter().map(|l| l.response[ip]).collect();
    let fd_f: Vec<Complex64> = fd.iter().map(|l| l.mesh_force).collect();
    let wu = compare("panel u", &td[0], &fd_u, &freq, TOL);
    let wf = compare("mesh force", &td[1], &fd_f, &freq, TOL);
    println!("worst relative error: panel {wu:.2e}, mesh force {wf:.2e}");
}

/// Lines up to 3 x GMF.
const MAX_LINE: usize = 3 * CYCLE as usize;

/// Tolerance on every line: 1e-3 of the line plus `FLOOR` of the largest line. Both sides
/// evaluate the same interpolated tooth-error function (`ToothIndexed::eval`), so what is left
/// is the integrator's error (rtol 1e-8, atol 1e-14 m against lines of some 1e-6 m: lines that
/// must vanish come out at about 1e-9 of the largest) and the DFT of the sampled run; the
/// measured agreement of the lines above 1e-4 of the largest is a few 1e-6 (printed with
/// --nocapture). The 0.5 % for the GMF lines would let a sideband be wrong by a few
/// per mil unnoticed, hence the tighter bound; the sidebands asserted present are at least
/// 1e-4 of the largest line, where the floor adds at most 1e-4 to the relative bound.
const TOL: f64 = 1e-3;
const FLOOR: f64 = 1e-8;

#[test]
fn tooth_errors_and_runout_with_constant_stiffness_match_the_superposition() {
    let m = model(0.0);
    let tooth = tooth_errors_4x6();
    let ex = excitation(&m, tooth, 0.3e-6, 0.0);
    let td = panel_and_mesh_force_lines(&m, &ex);
    let s = m.structure();
    let ip = s.index_of("hsg_panel").unwrap();
    let opt = SpectrumOptions {
        rpm: RPM,
        load: 0.0,
        samples_per_mesh: 64,
        force: ForceModel::MeanStiffness,
    };
    let lines: Vec<u64> = (1..=MAX_LINE as u64).collect();
    let fd = spectrum(&s, 0, &ex, &opt, &lines);
    assert!((fd[CYCLE as usize - 1].freq_hz - 400.0).abs() < 1e-9);
    assert_sidebands(
        "panel",
        &fd,
        &[(1, 0), (2, 0), (0, 1), (0, 2)],
        |l| l.response[ip].norm(),
        1e-4,
    );
    compare_panel_and_mesh_force(&td, &fd, ip);
}

#[test]
fn runout_through_periodic_stiffness_matches_the_harmonic_balance() {
    // Stiffness variation kappa_1 = 0.2 under a static load of 5 kN, both runouts, pinion tooth
    // errors and a mesh TE: the runout is amplitude-modulated by k_m(phi) into the sidebands;
    // the reference is the harmonic balance of the linear time-periodic model.
    let f0 = 5000.0;
    let m = model(f0);
    let tooth = ToothIndexed::new(
        &[0.6e-6, -0.2e-6, -0.5e-6, 0.1e-6],
        &[],
        (5e-6, 0.7),
        (3e-6, -1.2),
    )
    .unwrap();
    let ex = excitation(&m, tooth, 1e-6, 0.2);
    let td = panel_and_mesh_force_lines(&m, &ex);
    let s = m.structure();
    let ip = s.index_of("hsg_panel").unwrap();
    let opt = SpectrumOptions {
        rpm: RPM,
        load: f0,
        samples_per_mesh: 32,
        force: ForceModel::Parametric,
    };
    let lines: Vec<u64> = (1..=MAX_LINE as u64).collect();
    let fd = spectrum(&s, 0, &ex, &opt, &lines);
    assert_sidebands(
        "mesh force",
        &fd,
        &[(1, 0), (2, 0), (0, 1)],
        |l| l.mesh_force.norm(),
        1e-4,
    );
    compare_panel_and_mesh_force(&td, &fd, ip);
    // The constant-stiffness superposition misses the modulation sidebands: it must differ.
    let mean = spectrum(&s, 0, &ex, &mean_stiffness(opt), &lines);
    let j = line_index(ZP, ZG, 1, -1, 0) as usize - 1;
    assert!(
        (mean[j].mesh_force - td[1][j]).norm() > 10.0 * TOL * td[1][j].norm(),
        "the test does not see the stiffness modulation"
    );
}
