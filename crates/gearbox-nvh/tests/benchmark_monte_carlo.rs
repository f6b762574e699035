//! The Monte Carlo rows of the benchmark (docs/model.md section 1) against the seed paper's
//! published statistics, with tolerances from the sampling distribution of a 3000-sample
//! estimate, checked over many independent random streams; and the two checks that see a
//! variation that is missing or not applied (the statistics alone cannot: the paper's k4 has a
//! rank coefficient of -0.012, below one standard error).

use gearbox_nvh::analysis::stats;
use gearbox_nvh::analysis::variability::{benchmark_variations, monte_carlo, Variation};
use gearbox_nvh::benchmark::{
    monte_carlo_tolerance, variability_rows_of, MONTE_CARLO_ROWS, MONTE_CARLO_SAMPLES,
};
use gearbox_nvh::model::Model;

/// The seed paper's section 9.5 and table 8 as printed, and the standard error of each
/// statistic at 3000 samples (200 streams, example `mc_standard_errors`).
const PUBLISHED: &[(&str, f64, f64)] = &[
    ("mc_mean", 68.21, 0.082),
    ("mc_median", 68.46, 0.121),
    ("mc_sd", 4.29, 0.047),
    ("mc_p025", 59.76, 0.166),
    ("mc_p975", 75.56, 0.148),
    ("rho_k34", -0.312, 0.024),
    ("rho_force", 0.198, 0.016),
    ("rho_damp", -0.165, 0.017),
    ("rho_k23", 0.045, 0.017),
    ("rho_k4", -0.012, 0.018),
];

/// Four standard errors of the difference of two independent 3000-sample estimates.
fn tolerance(se: f64) -> f64 {
    4.0 * 2f64.sqrt() * se
}

#[test]
fn the_rows_hold_the_published_values_and_sampling_tolerances() {
    assert_eq!(MONTE_CARLO_ROWS.len(), PUBLISHED.len());
    for (&(id, _, _, paper, se), &(pid, published, pse)) in MONTE_CARLO_ROWS.iter().zip(PUBLISHED) {
        assert_eq!(id, pid);
        assert_eq!(paper, published, "{id}");
        assert!(
            (monte_carlo_tolerance(se) - tolerance(pse)).abs() < 1e-12,
            "{id}"
        );
    }
}

/// Each statistic of one Monte Carlo run, in the order of `PUBLISHED`.
fn statistics(seed: u64) -> Vec<f64> {
    let vars = benchmark_variations();
    let mc = monte_carlo(
        &Model::benchmark(),
        &vars,
        MONTE_CARLO_SAMPLES,
        seed,
        3000.0,
        1,
        |_| {},
    )
    .unwrap();
    let rho = |name: &str| mc.spearman[vars.iter().position(|v| v.name == name).unwrap()];
    vec![
        mc.mean,
        mc.median,
        mc.sd,
        mc.p025,
        mc.p975,
        rho("k34"),
        rho("force"),
        rho("damping"),
        rho("k23"),
        rho("k4"),
    ]
}

/// 40 streams other than the benchmark's and the study's: every stream passes every row, and
/// the spread of each statistic across them is its stated standard error (within the 3-sigma
/// band of a standard deviation estimated from 40 values, 0.66 to 1.34 of it).
#[test]
fn every_random_stream_passes_and_the_spread_is_the_standard_error() {
    let runs: Vec<Vec<f64>> = (0..40).map(|k| statistics(7_000_000 + k)).collect();
    for (j, &(id, published, se)) in PUBLISHED.iter().enumerate() {
        let col: Vec<f64> = runs.iter().map(|r| r[j]).collect();
        for (k, v) in col.iter().enumerate() {
            assert!(
                (v - published).abs() <= tolerance(se),
                "{id}, stream {k}: {v} vs {published} +- {}",
                tolerance(se)
            );
        }
        let spread = stats::std_dev(&col);
        println!("{id}: spread {spread:.4} vs standard error {se}");
        assert!(
            (0.66..=1.34).contains(&(spread / se)),
            "{id}: spread {spread} vs standard error {se}"
        );
    }
}

fn failing(rows: &[gearbox_nvh::benchmark::Row]) -> Vec<&'static str> {
    rows.iter().filter(|r| !r.pass).map(|r| r.id).collect()
}

fn with_k4(edit: impl Fn(&mut Variation)) -> Vec<Variation> {
    let mut vars = benchmark_variations();
    for v in vars.iter_mut().filter(|v| v.name == "k4") {
        edit(v);
    }
    vars
}

#[test]
fn the_seed_set_passes_every_variability_row() {
    let rows = variability_rows_of(&Model::benchmark(), &benchmark_variations(), |_| {}).unwrap();
    assert!(failing(&rows).is_empty(), "{:?}", failing(&rows));
}

/// k4 sampled but applied to the sound speed, which leaves the level alone: the statistics
/// rows cannot tell, the recomputation by parameter name can.
#[test]
fn a_variation_that_is_not_applied_is_detected() {
    let vars = with_k4(|v| v.parameters = vec!["ac_c".into()]);
    let rows = variability_rows_of(&Model::benchmark(), &vars, |_| {}).unwrap();
    assert!(
        failing(&rows).contains(&"mc_recomputed"),
        "{:?}",
        failing(&rows)
    );
    let r = rows.iter().find(|r| r.id == "mc_recomputed").unwrap();
    assert!(r.computed > 1e-3, "the k4 effect is {} dB", r.computed);
}

/// k4 with no scatter, and k4 left out of the set: the factor spread fails; the missing
/// one also has no rank coefficient.
#[test]
fn a_variation_without_scatter_or_missing_is_detected() {
    let vars = with_k4(|v| v.sd = 0.0);
    let rows = variability_rows_of(&Model::benchmark(), &vars, |_| {}).unwrap();
    assert!(
        failing(&rows).contains(&"mc_factor_sd"),
        "{:?}",
        failing(&rows)
    );
    let vars: Vec<Variation> = benchmark_variations()
        .into_iter()
        .filter(|v| v.name != "k4")
        .collect();
    let rows = variability_rows_of(&Model::benchmark(), &vars, |_| {}).unwrap();
    let f = failing(&rows);
    assert!(
        f.contains(&"mc_factor_sd") && f.contains(&"rho_k4"),
        "{f:?}"
    );
}
