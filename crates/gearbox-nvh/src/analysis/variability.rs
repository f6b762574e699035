//! One-at-a-time variations and seeded Monte Carlo propagation of relative parameter scatter.

use super::stats;
use super::sweep::OrderEvaluator;
use crate::model::{params, FieldError, Model, ModelError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// A relative scatter factor `s ~ N(1, sd)` that multiplies one or more parameters together
/// (for example a damping scale acting on `hsg_alpha` and `hsg_beta`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variation {
    pub name: String,
    pub parameters: Vec<String>,
    /// Relative standard deviation (0.1 = 10 %).
    pub sd: f64,
}

/// A variation resolved against a model: targets and nominal values.
struct Resolved {
    targets: Vec<(params::Target, f64)>,
}

fn resolve(model: &Model, vars: &[Variation]) -> Result<Vec<Resolved>, ModelError> {
    let mut errors = Vec::new();
    let mut out = Vec::new();
    for (i, v) in vars.iter().enumerate() {
        if !(v.sd.is_finite() && v.sd >= 0.0) {
            errors.push(FieldError::new(
                format!("variations[{i}].sd"),
                format!("must be a finite, non-negative fraction, got {}", v.sd),
            ));
        }
        if v.parameters.is_empty() {
            errors.push(FieldError::new(
                format!("variations[{i}].parameters"),
                "names no parameter",
            ));
        }
        let mut targets = Vec::new();
        for (j, name) in v.parameters.iter().enumerate() {
            match params::find(model.spec(), name) {
                Some(p) => targets.push((p.target, params::get(model.spec(), p.target))),
                None => errors.push(FieldError::new(
                    format!("variations[{i}].parameters[{j}]"),
                    format!(
                        "`{name}` is not a parameter of model `{}`",
                        model.spec().name
                    ),
                )),
            }
        }
        out.push(Resolved { targets });
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(ModelError::Invalid {
            source: "variations".into(),
            errors,
        })
    }
}

fn scaled(model: &Model, resolved: &[Resolved], factors: &[f64]) -> Model {
    let mut m = model.clone();
    for (r, &f) in resolved.iter().zip(factors) {
        for &(t, nominal) in &r.targets {
            m = m.with_target_unchecked(t, nominal * f);
        }
    }
    m
}

/// Receiver level at `rpm` and `order` with each variation scaled by its factor.
pub fn level_with_factors(
    model: &Model,
    vars: &[Variation],
    factors: &[f64],
    rpm: f64,
    order: u32,
) -> Result<f64, ModelError> {
    let resolved = resolve(model, vars)?;
    let m = scaled(model, &resolved, factors);
    Ok(OrderEvaluator::new(&m, order).at(rpm).spl_db)
}

/// Level with the single variation `index` scaled by `factor`, the others nominal.
pub fn one_at_a_time(
    model: &Model,
    vars: &[Variation],
    index: usize,
    factor: f64,
    rpm: f64,
    order: u32,
) -> Result<f64, ModelError> {
    let mut f = vec![1.0; vars.len()];
    f[index] = factor;
    level_with_factors(model, vars, &f, rpm, order)
}

#[derive(Debug, Clone, Serialize)]
pub struct MonteCarlo {
    pub seed: u64,
    /// One row of factors per sample, in the order of the variations.
    pub factors: Vec<Vec<f64>>,
    pub levels: Vec<f64>,
    pub mean: f64,
    pub median: f64,
    pub sd: f64,
    pub p025: f64,
    pub p975: f64,
    /// Spearman rank coefficient of each variation's factor against the level.
    pub spearman: Vec<f64>,
}

/// Draw `samples` independent normal factors per variation (resampled while not positive, so
/// every sample is physical), evaluate the level at `rpm`, and summarise. `progress` is called
/// after each sample with the number done.
pub fn monte_carlo(
    model: &Model,
    vars: &[Variation],
    samples: usize,
    seed: u64,
    rpm: f64,
    order: u32,
    mut progress: impl FnMut(usize),
) -> Result<MonteCarlo, ModelError> {
    let resolved = resolve(model, vars)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normals: Vec<Normal<f64>> = vars
        .iter()
        .map(|v| Normal::new(1.0, v.sd).expect("sd checked finite and non-negative"))
        .collect();
    let mut factors = Vec::with_capacity(samples);
    let mut levels = Vec::with_capacity(samples);
    for done in 1..=samples {
        let row: Vec<f64> = normals
            .iter()
            .map(|d| loop {
                let x = d.sample(&mut rng);
                if x > 0.0 {
                    break x;
                }
            })
            .collect();
        let m = scaled(model, &resolved, &row);
        levels.push(OrderEvaluator::new(&m, order).at(rpm).spl_db);
        factors.push(row);
        progress(done);
    }
    let spearman = (0..vars.len())
        .map(|j| {
            let col: Vec<f64> = factors.iter().map(|r| r[j]).collect();
            stats::spearman(&col, &levels)
        })
        .collect();
    Ok(MonteCarlo {
        seed,
        mean: stats::mean(&levels),
        median: stats::percentile(&levels, 50.0),
        sd: stats::std_dev(&levels),
        p025: stats::percentile(&levels, 2.5),
        p975: stats::percentile(&levels, 97.5),
        spearman,
        factors,
        levels,
    })
}

/// The seed paper's variation set (section 9.5) in the names of the benchmark model.
pub fn benchmark_variations() -> Vec<Variation> {
    let v = |name: &str, p: &[&str], sd: f64| Variation {
        name: name.into(),
        parameters: p.iter().map(|s| s.to_string()).collect(),
        sd,
    };
    vec![
        v("force", &["gr_force_amp"], 0.10),
        v("k23", &["brg_k23"], 0.10),
        v("k34", &["hsg_k34"], 0.08),
        v("k4", &["hsg_k4"], 0.10),
        v("damping", &["hsg_alpha", "hsg_beta"], 0.20),
    ]
}
