//! The seed benchmark's acceptance table (docs/model.md section 1), computed from a model file.
//!
//! Deterministic rows must match the published value to its printed precision (tolerance =
//! half a unit of the last printed digit); Monte Carlo rows within four standard errors of the
//! difference of two 3000-sample estimates (`MONTE_CARLO_ROWS`), and two checks that every
//! variation of the paper is sampled with its spread and applied to its parameters.

use crate::analysis::acoustics::{receiver_pressure, spl_of_peak};
use crate::analysis::harmonic::{direct, mesh_order_load, modal};
use crate::analysis::modes::Modes;
use crate::analysis::stats;
use crate::analysis::sweep::{sweep, OrderEvaluator};
use crate::analysis::variability::{
    benchmark_variations, monte_carlo, one_at_a_time, MonteCarlo, Variation,
};
use crate::model::{Model, ModelError};
use serde::Serialize;
use std::f64::consts::PI;

/// Seed of the benchmark's Monte Carlo stream (ChaCha8).
pub const MONTE_CARLO_SEED: u64 = 2026;
pub const MONTE_CARLO_SAMPLES: usize = 3000;
/// The Monte Carlo rows: id, quantity, unit, the paper's value, and the standard error of the
/// statistic at 3000 samples, measured over 200 independent random streams
/// (`cargo run --release -p gearbox-nvh --example mc_standard_errors`).
pub const MONTE_CARLO_ROWS: &[(&str, &str, &str, f64, f64)] = &[
    ("mc_mean", "Monte Carlo mean", "dB", 68.21, 0.082),
    ("mc_median", "Monte Carlo median", "dB", 68.46, 0.121),
    ("mc_sd", "Monte Carlo standard deviation", "dB", 4.29, 0.047),
    (
        "mc_p025",
        "Monte Carlo 2.5th percentile",
        "dB",
        59.76,
        0.166,
    ),
    (
        "mc_p975",
        "Monte Carlo 97.5th percentile",
        "dB",
        75.56,
        0.148,
    ),
    ("rho_k34", "Spearman k34", "1", -0.312, 0.024),
    ("rho_force", "Spearman force", "1", 0.198, 0.016),
    ("rho_damp", "Spearman damping scale", "1", -0.165, 0.017),
    ("rho_k23", "Spearman k23", "1", 0.045, 0.017),
    ("rho_k4", "Spearman k4", "1", -0.012, 0.018),
];

/// The variation whose rank coefficient a `rho_` row reports.
fn ranked_variation(id: &str) -> &str {
    match id {
        "rho_damp" => "damping",
        other => other.trim_start_matches("rho_"),
    }
}

/// Standard errors allowed between the computed and the published statistic. Both are
/// independent 3000-sample estimates, so their difference has the standard error `sqrt(2) se`;
/// at 4 of those a correct model fails a row with probability 6e-5.
pub const MONTE_CARLO_Z: f64 = 4.0;

/// Tolerance of a Monte Carlo row whose statistic has the standard error `se`.
pub fn monte_carlo_tolerance(se: f64) -> f64 {
    MONTE_CARLO_Z * std::f64::consts::SQRT_2 * se
}

/// The sample standard deviation of 3000 normal factors has the relative standard error
/// `1 / sqrt(2 * 3000)`: four of those.
pub const FACTOR_SD_TOLERANCE: f64 = 0.052;

/// The seed's variation set as its section 9.5 states it (parameter names of the benchmark
/// model, relative standard deviation), declared here apart from the Monte Carlo code so that
/// the checks below see a variation that is missing, mistyped or not applied.
pub const PAPER_VARIATIONS: &[(&str, &[&str], f64)] = &[
    ("force", &["gr_force_amp"], 0.10),
    ("k23", &["brg_k23"], 0.10),
    ("k34", &["hsg_k34"], 0.08),
    ("k4", &["hsg_k4"], 0.10),
    ("damping", &["hsg_alpha", "hsg_beta"], 0.20),
];

/// Largest `|s_j / sd_j - 1|` over the paper's variations, `s_j` the sample standard deviation
/// of the factor column of variation `j` (1 when the column or its parameters are missing).
fn factor_sd_error(mc: &MonteCarlo, vars: &[Variation]) -> f64 {
    PAPER_VARIATIONS
        .iter()
        .map(|&(name, params, sd)| {
            let Some(j) = vars
                .iter()
                .position(|v| v.name == name && v.parameters == params)
            else {
                return 1.0;
            };
            let col: Vec<f64> = mc.factors.iter().map(|r| r[j]).collect();
            (stats::std_dev(&col) / sd - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

/// Largest difference between a sample's level and the level of the model with each of the
/// paper's parameters set to nominal times its factor by name, solved directly (the complex
/// dynamic stiffness, not the sweep's evaluator). A variation that is sampled but not applied,
/// or applied to another parameter, shows here at full size.
fn recomputed_error(model: &Model, mc: &MonteCarlo, vars: &[Variation]) -> f64 {
    let omega = 2.0 * PI * 23.0 * 3000.0 / 60.0;
    let level = |row: &[f64]| -> Option<f64> {
        let mut m = model.clone();
        for &(name, params, _) in PAPER_VARIATIONS {
            let j = vars.iter().position(|v| v.name == name)?;
            for p in params {
                m = m.with_parameter(p, model.parameter(p)? * row[j]).ok()?;
            }
        }
        let s = m.structure();
        let q = direct(&s, omega, &mesh_order_load(m.spec(), &s, 1, omega));
        let p = receiver_pressure(m.spec(), &s, &q, omega, 0)?;
        Some(spl_of_peak(p.norm()))
    };
    mc.factors
        .iter()
        .zip(&mc.levels)
        .take(100)
        .map(|(row, &l)| level(row).map_or(f64::INFINITY, |r| (r - l).abs()))
        .fold(0.0, f64::max)
}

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
    rows.extend(variability_rows_of(
        model,
        &benchmark_variations(),
        progress,
    )?);
    Ok(())
}

/// The one-at-a-time and Monte Carlo rows with the variation set `vars` in place of the seed's
/// (`benchmark_variations()`): how the checks see a set that is wrong.
pub fn variability_rows_of(
    model: &Model,
    vars: &[Variation],
    progress: impl FnMut(usize),
) -> Result<Vec<Row>, ModelError> {
    let mut rows = Vec::new();
    // A variation missing from the set gives no value: its rows fail.
    let oat = |name: &str, f: f64| match vars.iter().position(|v| v.name == name) {
        Some(j) => one_at_a_time(model, vars, j, f, 3000.0, 1),
        None => Ok(f64::NAN),
    };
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
        vars,
        MONTE_CARLO_SAMPLES,
        MONTE_CARLO_SEED,
        3000.0,
        1,
        progress,
    )?;
    let column = |name: &str| vars.iter().position(|v| v.name == name);
    for &(id, quantity, unit, paper, se) in MONTE_CARLO_ROWS {
        let computed = match id {
            "mc_mean" => mc.mean,
            "mc_median" => mc.median,
            "mc_sd" => mc.sd,
            "mc_p025" => mc.p025,
            "mc_p975" => mc.p975,
            // A variation missing from the set has no coefficient: the row fails.
            rho => column(ranked_variation(rho)).map_or(f64::NAN, |j| mc.spearman[j]),
        };
        rows.push(Row::new(
            id,
            quantity,
            unit,
            paper,
            monte_carlo_tolerance(se),
            computed,
        ));
    }
    rows.push(Row::new(
        "mc_factor_sd",
        "factor sd / declared sd - 1, largest",
        "1",
        0.0,
        FACTOR_SD_TOLERANCE,
        factor_sd_error(&mc, vars),
    ));
    rows.push(Row::new(
        "mc_recomputed",
        "level recomputed by parameter name, largest diff",
        "dB",
        0.0,
        1e-9,
        recomputed_error(model, &mc, vars),
    ));
    Ok(rows)
}
