//! Stepped speed sweeps with continuation: at each speed the simulation carries on from the
//! state of the previous speed, settles, then measures. Sweeping up and down exposes coexisting
//! response branches (the jump phenomenon of gears with backlash).

use super::{Input, SimError, SimErrorKind, Simulator, SolverOptions};
use crate::model::Model;

/// The response measured at one speed of a stepped sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    pub rpm: f64,
    /// Peak-to-peak of the mesh compression (DTE) of the first mesh, m.
    pub dte_p2p: f64,
    /// RMS of the dynamic mesh force (mean removed), N.
    pub force_rms: f64,
    /// Fractions of the samples in free flight and on the back flank.
    pub free: f64,
    pub back: f64,
}

/// Sweep settings: `settle` s at each speed before `samples` samples `dt` apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteppedSweep {
    pub settle: f64,
    pub samples: usize,
    pub dt: f64,
}

impl Default for SteppedSweep {
    fn default() -> Self {
        SteppedSweep {
            settle: 0.04,
            samples: 1000,
            dt: 1e-5,
        }
    }
}

/// Sweep `speeds` in the given order on one continuing simulation (speed-driven models with at
/// least one mesh).
pub fn stepped_sweep(
    model: &Model,
    options: &SolverOptions,
    speeds: &[f64],
    s: SteppedSweep,
) -> Result<Vec<SweepPoint>, SimError> {
    let specs = Simulator::output_specs(model);
    let mesh = model.spec().meshes.first().ok_or_else(|| SimError {
        time: 0.0,
        kind: SimErrorKind::Model,
        reason: "a stepped sweep needs a model with a mesh".into(),
    })?;
    let idx = |n: String| specs.iter().position(|v| v.name == n);
    let (Some(id), Some(ic), Some(iff)) = (
        idx(format!("{}_dte", mesh.name)),
        idx(format!("{}_contact", mesh.name)),
        idx(format!("{}_mesh_force", mesh.name)),
    ) else {
        return Err(SimError {
            time: 0.0,
            kind: SimErrorKind::Model,
            reason: "mesh outputs missing".into(),
        });
    };
    let mut model = model.clone();
    if let Some(&first) = speeds.first() {
        // Start at the first speed from its static state.
        model = model
            .with_parameter("op_speed", first)
            .map_err(|e| SimError {
                time: 0.0,
                kind: SimErrorKind::Model,
                reason: e.to_string(),
            })?;
    }
    let mut sim = Simulator::new(&model, options)?;
    let mut out = Vec::with_capacity(speeds.len());
    for &rpm in speeds {
        sim.set_input(Input::Speed, rpm);
        let t = sim.time();
        sim.advance_to(t + s.settle)?;
        let t = sim.time();
        let (mut lo, mut hi, mut free, mut back) =
            (f64::INFINITY, f64::NEG_INFINITY, 0usize, 0usize);
        let (mut sum, mut sum2) = (0.0, 0.0);
        for k in 1..=s.samples {
            sim.advance_to(t + k as f64 * s.dt)?;
            let o = sim.outputs();
            lo = lo.min(o[id]);
            hi = hi.max(o[id]);
            free += usize::from(o[ic] == 0.0);
            back += usize::from(o[ic] == -1.0);
            sum += o[iff];
            sum2 += o[iff] * o[iff];
        }
        let n = s.samples as f64;
        let mean = sum / n;
        out.push(SweepPoint {
            rpm,
            dte_p2p: hi - lo,
            force_rms: (sum2 / n - mean * mean).max(0.0).sqrt(),
            free: free as f64 / n,
            back: back as f64 / n,
        });
    }
    Ok(out)
}
