//! Reference-problem tier of the solvers (`gearbox_nvh::ode`), apart from any gearbox model:
//! DOP853 and TR-BDF2 on published test problems against their known solutions, with the step
//! statistics pinned exactly so that a change of the step control shows in review.
//!
//! - Arenstorf orbit (Hairer, Norsett, Wanner, Solving ODEs I, section II.0): periodic with
//!   period T = 17.0652165601579625588917206249, so y(T) = y(0).
//! - Van der Pol with mu = 1000 (the Bari test set for IVP solvers, problem VDPOL): reference
//!   solution at t = 2000.
//! - Robertson's chemical kinetics (Hairer and Wanner, Solving ODEs II, section IV.1): the
//!   reference solution at t = 40 and the conservation y1 + y2 + y3 = 1.
//! - A harmonic oscillator with a root function: the roots of cos t lie at pi/2 + k pi.
// Published reference values are quoted with all their digits.
#![allow(clippy::excessive_precision)]

use gearbox_nvh::ode::{Method, OdeSystem, Solver, Step};

struct Problem<F: Fn(f64, &[f64], &mut [f64])> {
    f: F,
    atol: Vec<f64>,
    rtol: Vec<f64>,
    /// Root function on component 0 (its sign changes are events).
    root_on_y0: bool,
}

impl<F: Fn(f64, &[f64], &mut [f64])> OdeSystem for Problem<F> {
    fn dim(&self) -> usize {
        self.atol.len()
    }
    fn atol(&self) -> &[f64] {
        &self.atol
    }
    fn rtol(&self) -> &[f64] {
        &self.rtol
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        (self.f)(t, y, dy)
    }
    fn n_roots(&self) -> usize {
        usize::from(self.root_on_y0)
    }
    fn root(&self, _i: usize, _t: f64, y: &[f64]) -> f64 {
        y[0]
    }
}

fn problem<F: Fn(f64, &[f64], &mut [f64])>(n: usize, tol: f64, f: F) -> Problem<F> {
    Problem {
        f,
        atol: vec![tol; n],
        rtol: vec![tol; n],
        root_on_y0: false,
    }
}

#[derive(Debug, Default, PartialEq)]
struct Stats {
    accepted: u64,
    rejected: u64,
    roots: Vec<f64>,
}

/// Integrate from `y0` at t = 0 to `t_end` with `Solver::step`, restarting at every root.
fn solve<S: OdeSystem>(sys: &S, method: Method, y0: &[f64], t_end: f64) -> (Vec<f64>, Stats) {
    let mut solver = Solver::new(method, y0.len(), y0.len(), sys.n_roots(), t_end);
    let (mut t, mut y) = (0.0, y0.to_vec());
    let mut stats = Stats::default();
    solver.restart(sys, t, &y);
    loop {
        match solver
            .step(sys, t, &y, t_end)
            .unwrap_or_else(|e| panic!("{e}"))
        {
            Step::Rejected => stats.rejected += 1,
            Step::Accepted { t: t_new, stop } => {
                stats.accepted += 1;
                y.copy_from_slice(solver.y_new());
                t = t_new;
                if stop {
                    return (y, stats);
                }
            }
            Step::Root { t: t_root, theta } => {
                stats.accepted += 1;
                stats.roots.push(t_root);
                solver.dense(theta, &mut y);
                t = t_root;
                solver.restart(sys, t, &y);
            }
        }
        assert!(stats.accepted + stats.rejected < 2_000_000, "no progress");
    }
}

fn arenstorf(t: f64, y: &[f64], dy: &mut [f64]) {
    let _ = t;
    const MU: f64 = 0.012277471;
    let mup = 1.0 - MU;
    let d1 = ((y[0] + MU).powi(2) + y[1] * y[1]).powf(1.5);
    let d2 = ((y[0] - mup).powi(2) + y[1] * y[1]).powf(1.5);
    dy[0] = y[2];
    dy[1] = y[3];
    dy[2] = y[0] + 2.0 * y[3] - mup * (y[0] + MU) / d1 - MU * (y[0] - mup) / d2;
    dy[3] = y[1] - 2.0 * y[2] - mup * y[1] / d1 - MU * y[1] / d2;
}

const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];
const ARENSTORF_PERIOD: f64 = 17.0652165601579625588917206249;

/// Largest deviation from the start after one period, and the step statistics.
fn arenstorf_error(method: Method, tol: f64) -> (f64, (u64, u64)) {
    let sys = problem(4, tol, arenstorf);
    let (y, stats) = solve(&sys, method, &ARENSTORF_Y0, ARENSTORF_PERIOD);
    let err = y
        .iter()
        .zip(ARENSTORF_Y0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    (err, (stats.accepted, stats.rejected))
}

#[test]
fn dop853_closes_the_arenstorf_orbit_in_proportion_to_the_tolerance() {
    let (coarse, coarse_stats) = arenstorf_error(Method::Explicit, 1e-10);
    let (fine, fine_stats) = arenstorf_error(Method::Explicit, 1e-12);
    // The orbit's two close approaches to the moon amplify the local errors; the global error
    // still follows the tolerance (about a factor 100 for a factor 100).
    assert!(fine < 2e-9, "orbit not closed: {fine:e}");
    assert!(
        coarse < 2e-6 && coarse / fine > 100.0,
        "{coarse:e} vs {fine:e}"
    );
    assert_eq!(coarse_stats, PINNED_ARENSTORF_DOP853[0]);
    assert_eq!(fine_stats, PINNED_ARENSTORF_DOP853[1]);
}

#[test]
fn trbdf2_closes_the_arenstorf_orbit_at_its_order() {
    let (coarse, _) = arenstorf_error(Method::Implicit, 1e-8);
    let (err, stats) = arenstorf_error(Method::Implicit, 1e-9);
    let (fine, _) = arenstorf_error(Method::Implicit, 1e-10);
    // Second order with a third-order error estimate: the global error goes as tol^(2/3),
    // a factor 10^(4/3) = 21.5 over two decades.
    assert!(err < 0.03, "orbit not closed: {err:e}");
    let factor = coarse / fine;
    assert!(
        (15.0..30.0).contains(&factor),
        "convergence factor {factor}"
    );
    assert_eq!(stats, PINNED_ARENSTORF_TRBDF2);
}

#[test]
fn trbdf2_solves_the_stiff_van_der_pol_oscillator() {
    let mut sys = problem(2, 1e-7, |_, y: &[f64], dy: &mut [f64]| {
        dy[0] = y[1];
        dy[1] = 1000.0 * (1.0 - y[0] * y[0]) * y[1] - y[0];
    });
    sys.atol = vec![1e-7; 2];
    let (y, stats) = solve(&sys, Method::Implicit, &[2.0, 0.0], 2000.0);
    // Reference of the test set (RADAU5 at tight tolerance).
    let reference = [1.706167732170469, -0.8928097010248125e-3];
    assert!((y[0] - reference[0]).abs() < 1e-4 * reference[0], "{y:?}");
    assert!(
        (y[1] - reference[1]).abs() < 1e-3 * reference[1].abs(),
        "{y:?}"
    );
    assert_eq!(
        (stats.accepted, stats.rejected),
        PINNED_VDPOL_TRBDF2,
        "{stats:?}"
    );
}

#[test]
fn trbdf2_solves_robertson_kinetics() {
    let mut sys = problem(3, 1e-6, |_, y: &[f64], dy: &mut [f64]| {
        let (a, b, c) = (0.04, 1e4, 3e7);
        dy[0] = -a * y[0] + b * y[1] * y[2];
        dy[1] = a * y[0] - b * y[1] * y[2] - c * y[1] * y[1];
        dy[2] = c * y[1] * y[1];
    });
    sys.atol = vec![1e-8, 1e-12, 1e-8];
    let (y, stats) = solve(&sys, Method::Implicit, &[1.0, 0.0, 0.0], 40.0);
    let reference = [0.7158270687193941, 9.185534764557640e-6, 0.2841637457458413];
    for (i, (v, r)) in y.iter().zip(reference).enumerate() {
        assert!(
            (v - r).abs() < 2e-4 * r,
            "y{} = {v:e}, reference {r:e}",
            i + 1
        );
    }
    assert!(
        (y.iter().sum::<f64>() - 1.0).abs() < 1e-12,
        "mass {:e}",
        y.iter().sum::<f64>() - 1.0
    );
    assert_eq!(
        (stats.accepted, stats.rejected),
        PINNED_ROBERTSON_TRBDF2,
        "{stats:?}"
    );
}

#[test]
fn both_methods_locate_the_roots_of_a_harmonic_oscillator() {
    let mut sys = problem(2, 1e-10, |_, y: &[f64], dy: &mut [f64]| {
        dy[0] = y[1];
        dy[1] = -y[0];
    });
    sys.root_on_y0 = true;
    for (method, tol_t) in [(Method::Explicit, 1e-9), (Method::Implicit, 1e-4)] {
        let (y, stats) = solve(&sys, method, &[1.0, 0.0], 10.0);
        assert_eq!(stats.roots.len(), 3, "{method:?}: {:?}", stats.roots);
        for (k, t) in stats.roots.iter().enumerate() {
            let exact = std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::PI;
            assert!(
                (t - exact).abs() < tol_t,
                "{method:?}: root {k} at {t}, exact {exact}"
            );
        }
        assert!(
            (y[0] - 10f64.cos()).abs() < 1e3 * tol_t,
            "{method:?}: {y:?}"
        );
    }
}

// Step statistics (accepted, rejected) of this implementation, pinned: a change of the step
// control or the error estimate shows here.
const PINNED_ARENSTORF_DOP853: [(u64, u64); 2] = [(179, 65), (302, 62)];
const PINNED_ARENSTORF_TRBDF2: (u64, u64) = (10273, 0);
const PINNED_VDPOL_TRBDF2: (u64, u64) = (3789, 4);
const PINNED_ROBERTSON_TRBDF2: (u64, u64) = (226, 3);
