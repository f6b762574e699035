//! Periodic interpolation of the excitation against analytic functions, and the solver
//! interface (chain rule, streamed values, no allocation).

use gearbox_nvh::excitation::{
    Excitation, FourierMesh, FourierSeries, MeshArg, MeshExcitation, MeshLevel, MeshTable,
    PeriodicSpline, ToothIndexed,
};
use gearbox_nvh::model::format::Harmonic;
use gearbox_nvh::signal::Signal;
use std::f64::consts::TAU;
use test_support::alloc::{count, Counting};

/// Counts allocations of the current thread, so tests running in parallel do not disturb it.
#[global_allocator]
static A: Counting = Counting;

fn f(x: f64) -> f64 {
    0.3 * x.cos() + 0.1 * (3.0 * x + 0.4).sin() + (x.cos()).exp()
}
fn df(x: f64) -> f64 {
    -0.3 * x.sin() + 0.3 * (3.0 * x + 0.4).cos() - x.sin() * (x.cos()).exp()
}

/// Non-uniform knots over one period (spacing varies by a factor of about 2).
fn knots(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let u = TAU * i as f64 / n as f64;
            u + 0.3 * u.sin() / n as f64 * 4.0
        })
        .collect()
}

fn max_errors(n: usize) -> (f64, f64) {
    let x = knots(n);
    let y: Vec<f64> = x.iter().map(|&v| f(v)).collect();
    let s = PeriodicSpline::new(&x, &y, TAU).unwrap();
    let (mut ev, mut ed) = (0.0f64, 0.0f64);
    for j in 0..5000 {
        let p = -TAU + 3.0 * TAU * j as f64 / 5000.0;
        let (v, d) = s.eval(p);
        ev = ev.max((v - f(p)).abs());
        ed = ed.max((d - df(p)).abs());
    }
    (ev, ed)
}

#[test]
fn spline_reproduces_an_analytic_periodic_function_and_its_derivative() {
    // Stated accuracy: with 64 knots per cycle, value within 1e-5 and derivative within 3e-4
    // of a function whose peak-to-peak is about 2.5 (and whose 4th derivative is about 10).
    let (ev, ed) = max_errors(64);
    assert!(ev < 1e-5, "value error {ev}");
    assert!(ed < 3e-4, "derivative error {ed}");
    // Convergence orders 4 (value) and 3 (derivative) of a C2 cubic spline.
    let (ev2, ed2) = max_errors(128);
    let (ov, od) = ((ev / ev2).log2(), (ed / ed2).log2());
    assert!((3.6..4.5).contains(&ov), "value order {ov}");
    assert!((2.6..3.5).contains(&od), "derivative order {od}");
}

#[test]
fn spline_mean_is_the_integral_of_the_function() {
    // mean of exp(cos x) over a period is I0(1) = 1.2660658777520082.
    let x = knots(96);
    let y: Vec<f64> = x.iter().map(|&v| f(v)).collect();
    let s = PeriodicSpline::new(&x, &y, TAU).unwrap();
    assert!(
        (s.mean() - 1.266_065_877_752_008_2).abs() < 1e-6,
        "{}",
        s.mean()
    );
}

#[test]
fn fourier_series_matches_its_definition() {
    let h = [
        Harmonic {
            amp: 2e-6,
            phase: 0.3,
        },
        Harmonic {
            amp: 0.5e-6,
            phase: -1.1,
        },
        Harmonic {
            amp: 0.1e-6,
            phase: 2.0,
        },
    ];
    let s = FourierSeries::new(1e-7, &h);
    for j in 0..40 {
        let p = -3.0 + 0.41 * j as f64;
        let v: f64 = 1e-7
            + h.iter()
                .enumerate()
                .map(|(k, c)| c.amp * ((k + 1) as f64 * p + c.phase).cos())
                .sum::<f64>();
        let d: f64 = -h
            .iter()
            .enumerate()
            .map(|(k, c)| (k + 1) as f64 * c.amp * ((k + 1) as f64 * p + c.phase).sin())
            .sum::<f64>();
        let (sv, sd) = s.eval(p);
        assert!((sv - v).abs() < 1e-20 && (sd - d).abs() < 1e-19);
    }
}

#[test]
fn fourier_fit_recovers_a_trigonometric_polynomial_and_agrees_with_the_spline() {
    let h = [
        Harmonic {
            amp: 3.0,
            phase: 0.7,
        },
        Harmonic {
            amp: 0.0,
            phase: 0.0,
        },
        Harmonic {
            amp: 0.25,
            phase: -2.0,
        },
    ];
    let exact = FourierSeries::new(0.5, &h);
    let fit = FourierSeries::fit(|p| exact.eval(p).0, 6, 64);
    assert!((fit.mean() - 0.5).abs() < 1e-13);
    for (k, c) in fit.coeffs().iter().enumerate() {
        let want = h.get(k).map_or(0.0, |x| x.amp);
        assert!(
            (c.norm() - want).abs() < 1e-12,
            "harmonic {}: {}",
            k + 1,
            c.norm()
        );
    }
    assert!(
        (fit.coeffs()[0].arg() - 0.7).abs() < 1e-12 && (fit.coeffs()[2].arg() + 2.0).abs() < 1e-12
    );
    // A 12-harmonic fit of the smooth test function and a 64-knot spline of it agree to the
    // spline's accuracy (the Fourier coefficients of exp(cos x) fall below 1e-10 by h = 12).
    let x = knots(64);
    let y: Vec<f64> = x.iter().map(|&v| f(v)).collect();
    let s = PeriodicSpline::new(&x, &y, TAU).unwrap();
    let four = FourierSeries::fit(f, 12, 64);
    for j in 0..300 {
        let p = TAU * j as f64 / 300.0;
        let (a, da) = s.eval(p);
        let (b, db) = four.eval(p);
        assert!(
            (a - b).abs() < 2e-5 && (da - db).abs() < 5e-4,
            "at {p}: {a} {b} / {da} {db}"
        );
        assert!((b - f(p)).abs() < 1e-9);
    }
}

fn level(load: f64, k: f64, e_amp: f64) -> MeshLevel {
    let phi: Vec<f64> = (0..32).map(|i| TAU * i as f64 / 32.0).collect();
    let te: Vec<f64> = phi.iter().map(|p| e_amp * p.cos()).collect();
    MeshLevel::new(load, &phi, &te, &vec![k; 32]).unwrap()
}

#[test]
fn load_map_is_linear_between_levels_and_held_outside() {
    let t = MeshTable::new(vec![level(1000.0, 1e9, 1e-6), level(3000.0, 2e9, 3e-6)]).unwrap();
    let mid = t.eval(0.0, 2000.0);
    assert!((mid[2] - 1.5e9).abs() < 1e-3 && (mid[0] - 2e-6).abs() < 1e-9 * 1e-6);
    assert_eq!(t.eval(0.0, 0.0)[2], 1e9);
    assert_eq!(t.eval(0.0, 1e6)[2], 2e9);
    assert!((t.mean_stiffness(1500.0) - 1.25e9).abs() < 1e-3);
    assert!(MeshTable::new(vec![level(3000.0, 1e9, 0.0), level(1000.0, 1e9, 0.0)]).is_err());
}

#[test]
fn tooth_indexed_runout_and_errors_follow_their_conventions() {
    let errs: Vec<f64> = (0..23).map(|i| 1e-6 * (i as f64 * 0.7).sin()).collect();
    let t = ToothIndexed::new(&errs, &[], (5e-6, 0.4), (8e-6, -1.0)).unwrap();
    // Tooth i sits at theta_p = 2 pi i / 23; runout A cos(theta + psi).
    for (i, e) in errs.iter().enumerate() {
        let th = TAU * i as f64 / 23.0;
        let (v, _, _) = t.eval(th, 0.3);
        let want = e + 5e-6 * (th + 0.4).cos() + 8e-6 * (0.3f64 - 1.0).cos();
        assert!((v - want).abs() < 1e-18, "tooth {i}");
    }
    let only = ToothIndexed::new(&[], &[], (0.0, 0.0), (8e-6, -1.0)).unwrap();
    let (_, dp, dg) = only.eval(1.0, 0.3);
    assert!(dp == 0.0 && (dg + 8e-6 * (0.3f64 - 1.0).sin()).abs() < 1e-20);
}

/// A mesh TE of two harmonics: 1 um at phase 0.2 and 0.3 um at phase 1.0.
fn two_harmonic_te() -> FourierSeries {
    FourierSeries::new(
        0.0,
        &[
            Harmonic {
                amp: 1e-6,
                phase: 0.2,
            },
            Harmonic {
                amp: 0.3e-6,
                phase: 1.0,
            },
        ],
    )
}

fn sample_excitation() -> Excitation {
    let fm = FourierMesh {
        te: two_harmonic_te(),
        k_mean: 1.2e9,
        kappa: FourierSeries::new(
            0.0,
            &[Harmonic {
                amp: 0.1,
                phase: -0.5,
            }],
        ),
    };
    Excitation {
        source: MeshExcitation::Fourier(fm),
        tooth: ToothIndexed::new(
            &(0..23).map(|i| 1e-7 * (i % 3) as f64).collect::<Vec<_>>(),
            &[],
            (4e-6, 0.1),
            (6e-6, 2.0),
        )
        .unwrap(),
        te_ext: Signal {
            t0: 0.01,
            v: 1e-7,
            d1: 2e-5,
            d2: -1e-3,
        },
        km_ext: Signal::constant(1.2e9, 0.0),
        external_stiffness: false,
        mesh_damping: None,
    }
}

#[test]
fn sample_time_derivatives_follow_the_chain_rule() {
    let ex = sample_excitation();
    let omega = 3000.0 / 60.0 * TAU;
    let at = |t: f64| {
        ex.sample(&MeshArg::kinematic(
            t,
            0.2 + omega * t,
            omega,
            23,
            67,
            5000.0,
        ))
    };
    let (t, h) = (0.0123, 1e-8);
    let s = at(t);
    let (p, m) = (at(t + h), at(t - h));
    let fd_e = (p.e - m.e) / (2.0 * h);
    let fd_k = (p.k - m.k) / (2.0 * h);
    assert!(
        (s.e_dot - fd_e).abs() < 1e-6 * fd_e.abs().max(1e-3),
        "{} vs {fd_e}",
        s.e_dot
    );
    assert!(
        (s.k_dot - fd_k).abs() < 1e-6 * fd_k.abs(),
        "{} vs {fd_k}",
        s.k_dot
    );
}

#[test]
fn streamed_source_uses_the_streamed_values_only() {
    let mut ex = sample_excitation();
    ex.source = MeshExcitation::Streamed;
    ex.tooth = ToothIndexed::default();
    ex.km_ext = Signal {
        t0: 1.0,
        v: 1e9,
        d1: 1e10,
        d2: 0.0,
    };
    let s = ex.sample(&MeshArg {
        t: 1.5,
        phi: 3.0,
        ..Default::default()
    });
    assert_eq!(s.k, 1e9 + 0.5 * 1e10);
    assert_eq!(s.k_dot, 1e10);
    let (te, dte) = (
        1e-7 + 1.49 * (2e-5 + 0.5 * 1.49 * -1e-3),
        2e-5 + 1.49 * -1e-3,
    );
    assert!((s.e - te).abs() < 1e-18 && (s.e_dot - dte).abs() < 1e-15);
}

#[test]
fn evaluation_does_not_allocate() {
    let mut ex = sample_excitation();
    let omega = 300.0;
    let table = MeshTable::new(vec![level(1000.0, 1e9, 1e-6), level(3000.0, 2e9, 3e-6)]).unwrap();
    let mut acc = 0.0;
    for source in [
        ex.source.clone(),
        MeshExcitation::Table(table),
        MeshExcitation::Streamed,
    ] {
        ex.source = source;
        let ((), n) = count(|| {
            for j in 0..1000 {
                let t = j as f64 * 1e-5;
                acc += ex
                    .sample(&MeshArg::kinematic(t, omega * t, omega, 23, 67, 1500.0))
                    .e;
            }
        });
        assert_eq!(n, 0, "allocation inside sample()");
    }
    assert!(acc.is_finite());
    let (v, n) = count(|| std::hint::black_box(vec![1u8; 16]));
    assert!(n > 0 && v.len() == 16, "the counter counts");
}

#[test]
fn streamed_input_interpolation_error_is_within_the_taylor_bound() {
    // A master streaming a Fourier TE with value + p derivatives per communication step errs
    // by at most bound(p+1) (phi' dt)^(p+1) / (p+1)!; check the bound holds and is not loose
    // by more than 10x for p = 0, 1, 2.
    let te = two_harmonic_te();
    let phi_dot = 23.0 * 3000.0 / 60.0 * TAU;
    let dt = 2e-5;
    let derivs = |p: f64| -> [f64; 3] {
        // value, d/dt, d2/dt2 of e(phi' t) at phi = p, by the series' own derivative formulas.
        let (v, d1) = te.eval(p);
        let d2: f64 = te
            .coeffs()
            .iter()
            .enumerate()
            .map(|(k, c)| {
                -((k + 1) as f64).powi(2)
                    * (c * num_complex::Complex64::from_polar(1.0, (k + 1) as f64 * p)).re
            })
            .sum();
        [v, d1 * phi_dot, d2 * phi_dot * phi_dot]
    };
    for p in 0..3u32 {
        let bound = te.derivative_bound(p + 1) * (phi_dot * dt).powi(p as i32 + 1)
            / (1..=p + 1).product::<u32>() as f64;
        let mut worst = 0.0f64;
        for step in 0..200 {
            let t0 = step as f64 * dt * 1.37;
            let d = derivs(phi_dot * t0);
            let mut s = Signal {
                t0,
                v: d[0],
                d1: 0.0,
                d2: 0.0,
            };
            if p >= 1 {
                s.d1 = d[1];
            }
            if p >= 2 {
                s.d2 = d[2];
            }
            for k in 1..=10 {
                let t = t0 + dt * k as f64 / 10.0;
                worst = worst.max((s.at(t).0 - te.eval(phi_dot * t).0).abs());
            }
        }
        assert!(
            worst <= bound && worst > 0.1 * bound,
            "order {p}: error {worst:e}, bound {bound:e}"
        );
    }
}

#[test]
fn spline_derivative_bounds_hold_and_are_tight() {
    let x = knots(64);
    let y: Vec<f64> = x.iter().map(|&v| f(v)).collect();
    let s = PeriodicSpline::new(&x, &y, TAU).unwrap();
    // |f'| of the test function peaks near 1.5; the spline's derivative bound is close to it.
    let peak = (0..20000)
        .map(|j| df(TAU * j as f64 / 20000.0).abs())
        .fold(0.0, f64::max);
    let b1 = s.derivative_bound(1);
    assert!(b1 >= peak - 3e-4 && b1 < peak + 3e-4, "{b1} vs {peak}");
    // Sampled derivatives never exceed the bounds.
    for j in 0..5000 {
        let p = TAU * j as f64 / 5000.0;
        let (_, d) = s.eval(p);
        assert!(d.abs() <= b1 * (1.0 + 1e-12));
        let h = 1e-5;
        let d2 = (s.eval(p + h).1 - s.eval(p - h).1) / (2.0 * h);
        assert!(d2.abs() <= s.derivative_bound(2) * (1.0 + 1e-6) + 1e-6);
    }
    assert_eq!(s.derivative_bound(4), 0.0);
}

#[test]
fn streamed_derivatives_follow_the_fmi_call_order() {
    // fmi2SetReal at t0, then fmi2SetRealInputDerivatives: a quadratic from t0.
    let mut u = Signal::default();
    u.set(2.0, 1.0);
    u.set_derivative(1, 3.0, 1.0);
    u.set_derivative(2, -4.0, 1.0);
    assert_eq!(u.at(1.5), (2.0 + 1.5 - 0.5, 3.0 - 2.0));
    // Derivatives set at a later point without a new value keep the value continuous.
    u.set_derivative(1, 0.0, 2.0);
    let (v, d) = u.at(2.0);
    assert!((v - (2.0 + 3.0 - 2.0)).abs() < 1e-15 && d == 0.0);
    assert_eq!(u.at(3.0).0, v - 2.0); // the second derivative -4 is still in force
                                      // A new value resets the derivatives.
    u.set(7.0, 3.0);
    assert_eq!(u.at(4.0), (7.0, 0.0));
}
