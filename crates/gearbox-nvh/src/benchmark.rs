//! The seed benchmark's acceptance table (docs/model.md section 1), computed from a model file.
//!
//! Deterministic rows must match the published value to its printed precision (tolerance =
//! half a unit of the last printed digit); Monte Carlo rows within the sampling noise that
//! docs/model.md states for 3000 samples.

use crate::analysis::harmonic::{direct, mesh_order_load, modal};
use crate::analysis::modes::Modes;
use crate::analysis::sweep::{sweep, OrderEvaluator};
use crate::analysis::variability::{benchmark_variations, monte_carlo, one_at_a_time};
use crate::model::{Model, ModelError};
use serde::Serialize;
use std::f64::consts::PI;

/// Seed of the benchmark's Monte Carlo stream (ChaCha8).
pub const MONTE_CARLO_SEED: u64 = 2026;
pub const MONTE_CARLO_SAMPLES: usize = 3000;
/// Evenly spaced speeds of the sweep before the peak is refined.
pub const SWEEP_POINTS: usize = 501;

#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub id: &'static str,
    pub quantity: &'static str,
    pub unit: &'static str,
    pub paper: f64,
    pub computed: f64,
    pub tolerance: f64,
    pub pass: bool,
}

impl Row {
    fn new(
        id: &'static str,
        quantity: &'static str,
        unit: &'static str,
        paper: f64,
        tolerance: f64,
        computed: f64,
    ) -> Row {
        Row {
            id,
            quantity,
            unit,
            paper,
            computed,
            tolerance,
            pass: (computed - paper).abs() <= tolerance,
        }
    }

    /// `(computed - paper) / |paper|`.
    pub fn relative_difference(&self) -> f64 {
        (self.computed - self.paper) / self.paper.abs()
    }
}

/// Compute every row of the table for `model` (the benchmark model, or a variant of it that
/// keeps its element names). `progress` receives Monte Carlo samples done.
pub fn run(model: &Model, progress: impl FnMut(usize)) -> Result<Vec<Row>, ModelError> {
    let mut rows = Vec::new();
    modal_rows(model, &mut rows);
    response_rows(model, &mut rows);
    variability_rows(model, &mut rows, progress)?;
    Ok(rows)
}

fn modal_rows(model: &Model, rows: &mut Vec<Row>) {
    let modes = Modes::compute(&model.structure());
    let f = modes.frequencies_hz();
    let z = &modes.damping_ratio;
    let hz = |i: usize| f.get(i).copied().unwrap_or(f64::NAN);
    let zeta = |i: usize| z.get(i).copied().unwrap_or(f64::NAN);
    rows.push(Row::new(
        "f1",
        "natural frequency 1",
        "Hz",
        415.88,
        0.005,
        hz(0),
    ));
    rows.push(Row::new(
        "f2",
        "natural frequency 2",
        "Hz",
        1163.29,
        0.005,
        hz(1),
    ));
    rows.push(Row::new(
        "f3",
        "natural frequency 3",
        "Hz",
        1807.06,
        0.005,
        hz(2),
    ));
    rows.push(Row::new(
        "f4",
        "natural frequency 4",
        "Hz",
        5737.31,
        0.005,
        hz(3),
    ));
    rows.push(Row::new(
        "zeta1",
        "modal damping ratio 1",
        "1",
        0.0200,
        5e-5,
        zeta(0),
    ));
    rows.push(Row::new(
        "zeta2",
        "modal damping ratio 2",
        "1",
        0.0163,
        5e-5,
        zeta(1),
    ));
    rows.push(Row::new(
        "zeta3",
        "modal damping ratio 3",
        "1",
        0.0200,
        5e-5,
        zeta(2),
    ));
    rows.push(Row::new(
        "zeta4",
        "modal damping ratio 4",
        "1",
        0.0528,
        5e-5,
        zeta(3),
    ));
}

/// Percent error of the panel amplitude by modal superposition against the direct solution.
fn modal_error(model: &Model, modes: &Modes, freq_hz: f64, retained: usize) -> f64 {
    let s = model.structure();
    let omega = 2.0 * PI * freq_hz;
    let load = mesh_order_load(model.spec(), &s, 1, omega);
    let exact = direct(&s, omega, &load);
    let approx = modal(modes, omega, &load, retained);
    let i = s.dof() - 1;
    100.0 * (approx[i].norm() - exact[i].norm()).abs() / exact[i].norm()
}

fn response_rows(model: &Model, rows: &mut Vec<Row>) {
    let nominal = OrderEvaluator::new(model, 1).at(3000.0);
    rows.push(Row::new(
        "u4_1150",
        "panel displacement at 1150 Hz",
        "m",
        1.3914e-7,
        5e-12,
        nominal.u,
    ));
    rows.push(Row::new(
        "v4_1150",
        "panel velocity at 1150 Hz",
        "m/s",
        1.0054e-3,
        5e-8,
        nominal.v,
    ));
    rows.push(Row::new(
        "a4_1150",
        "panel acceleration at 1150 Hz",
        "m/s2",
        7.2647,
        5e-5,
        nominal.a,
    ));
    rows.push(Row::new(
        "spl_3000",
        "receiver level at 3000 rpm",
        "dB",
        71.947,
        5e-4,
        nominal.spl_db,
    ));
    let sw = sweep(model, 1, 1000.0, 6000.0, SWEEP_POINTS);
    let peak = sw.maximum();
    let (peak_spl, peak_rpm) = peak.map_or((f64::NAN, f64::NAN), |p| (p.spl_db, p.rpm));
    rows.push(Row::new(
        "sweep_max_spl",
        "order sweep maximum level",
        "dB",
        73.628,
        5e-4,
        peak_spl,
    ));
    rows.push(Row::new(
        "sweep_max_rpm",
        "order sweep maximum speed",
        "rpm",
        3034.1,
        0.05,
        peak_rpm,
    ));
    let modes = Modes::compute(&model.structure());
    // (id, label, paper value [%], tolerance, frequency [Hz], modes kept)
    let modal_rows = [
        (
            "modal_err_2modes_1150",
            "modal superposition error, 2 modes, 1150 Hz",
            0.233,
            5e-4,
            1150.0,
            2,
        ),
        (
            "modal_err_3modes_1150",
            "modal superposition error, 3 modes, 1150 Hz",
            0.0024,
            5e-5,
            1150.0,
            3,
        ),
        (
            "modal_err_3modes_2300",
            "modal superposition error, 3 modes, 2300 Hz",
            3.52,
            5e-3,
            2300.0,
            3,
        ),
    ];
    for (id, label, paper, tol, f, kept) in modal_rows {
        let err = modal_error(model, &modes, f, kept);
        rows.push(Row::new(id, label, "%", paper, tol, err));
    }
}

fn variability_rows(
    model: &Model,
    rows: &mut Vec<Row>,
    progress: impl FnMut(usize),
) -> Result<(), ModelError> {
    let vars = benchmark_variations();
    let idx = |name: &str| vars.iter().position(|v| v.name == name).unwrap_or(0);
    let oat = |name: &str, f: f64| one_at_a_time(model, &vars, idx(name), f, 3000.0, 1);
    // One-at-a-time variations of the seed's table: (id, label, paper value, variation, factor).
    let oat_rows = [
        ("oat_force_lo", "force x0.8", 70.01, "force", 0.8),
        ("oat_force_hi", "force x1.2", 73.53, "force", 1.2),
        ("oat_damp_lo", "damping scale x0.75", 73.45, "damping", 0.75),
        ("oat_damp_hi", "damping scale x1.25", 70.56, "damping", 1.25),
        ("oat_k34_lo", "k34 x0.8", 58.79, "k34", 0.8),
        ("oat_k34_hi", "k34 x1.2", 59.89, "k34", 1.2),
    ];
    for (id, label, paper, name, factor) in oat_rows {
        rows.push(Row::new(id, label, "dB", paper, 5e-3, oat(name, factor)?));
    }
    let mc = monte_carlo(
        model,
        &vars,
        MONTE_CARLO_SAMPLES,
        MONTE_CARLO_SEED,
        3000.0,
        1,
        progress,
    )?;
    rows.push(Row::new(
        "mc_mean",
        "Monte Carlo mean",
        "dB",
        68.21,
        0.3,
        mc.mean,
    ));
    rows.push(Row::new(
        "mc_median",
        "Monte Carlo median",
        "dB",
        68.46,
        0.3,
        mc.median,
    ));
    rows.push(Row::new(
        "mc_sd",
        "Monte Carlo standard deviation",
        "dB",
        4.29,
        0.3,
        mc.sd,
    ));
    rows.push(Row::new(
        "mc_p025",
        "Monte Carlo 2.5th percentile",
        "dB",
        59.76,
        0.4,
        mc.p025,
    ));
    rows.push(Row::new(
        "mc_p975",
        "Monte Carlo 97.5th percentile",
        "dB",
        75.56,
        0.4,
        mc.p975,
    ));
    let rho = |name: &str| mc.spearman[idx(name)];
    rows.push(Row::new(
        "rho_k34",
        "Spearman k34",
        "1",
        -0.31,
        0.05,
        rho("k34"),
    ));
    rows.push(Row::new(
        "rho_force",
        "Spearman force",
        "1",
        0.20,
        0.05,
        rho("force"),
    ));
    rows.push(Row::new(
        "rho_damp",
        "Spearman damping scale",
        "1",
        -0.17,
        0.05,
        rho("damping"),
    ));
    rows.push(Row::new(
        "rho_k23",
        "Spearman k23",
        "1",
        0.05,
        0.05,
        rho("k23"),
    ));
    rows.push(Row::new(
        "rho_k4",
        "Spearman k4",
        "1",
        -0.01,
        0.05,
        rho("k4"),
    ));
    Ok(())
}
