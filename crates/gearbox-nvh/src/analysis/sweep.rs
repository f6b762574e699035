//! Order-tracked operating points and speed sweeps: the excitation frequency follows the speed
//! (`f = order * z_p * rpm / 60`, with z_p of the first mesh), so every point is physical.

use super::acoustics::{equivalent_radiated_power, power_level, receiver_pressure, spl_of_peak};
use super::harmonic::{direct, load_of_amplitudes, mesh_order_amplitudes, ModalSolver};
use super::mesh_frequency;
use super::modes::Modes;
use crate::model::{Model, Structure};
use nalgebra::DVector;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Response of one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrderPoint {
    pub rpm: f64,
    pub frequency_hz: f64,
    /// Peak displacement, velocity and acceleration of the first radiating coordinate (or the
    /// last coordinate when the model has no acoustics).
    pub u: f64,
    pub v: f64,
    pub a: f64,
    /// Receiver level (first receiver), dB; NaN without acoustics.
    pub spl_db: f64,
    /// Equivalent radiated power level, dB re 1 pW; NaN without ERP patches.
    pub erp_db: f64,
}

/// Evaluates order-tracked operating points of one model, assembling it once.
pub struct OrderEvaluator<'a> {
    model: &'a Model,
    structure: Structure,
    order: u32,
    teeth: u32,
    watched: usize,
    /// `None`: a direct solve per point; otherwise modal superposition.
    modal: Option<ModalSolver>,
    /// With `modal`: the static correction of each mesh's load direction `g_j` (the load of an
    /// order is `sum_j amp_j g_j`).
    residuals: Vec<DVector<f64>>,
}

impl<'a> OrderEvaluator<'a> {
    pub fn new(model: &'a Model, order: u32) -> Self {
        let structure = model.structure();
        let spec = model.spec();
        let teeth = spec.meshes.first().map_or(1, |m| m.pinion.teeth);
        let watched = spec
            .acoustics
            .as_ref()
            .and_then(|a| a.radiators.first())
            .and_then(|r| structure.index_of(&r.coordinate))
            .unwrap_or(structure.dof() - 1);
        Self {
            model,
            structure,
            order,
            teeth,
            watched,
            modal: None,
            residuals: Vec::new(),
        }
    }

    /// Modal superposition over the modes below `cutoff_hz` with static correction (large
    /// models: one eigen-solution instead of a factorisation per speed).
    pub fn modal(model: &'a Model, order: u32, cutoff_hz: f64) -> Self {
        let mut ev = Self::new(model, order);
        ev.set_modal(ModalSolver::new(&ev.structure, cutoff_hz));
        ev
    }

    fn set_modal(&mut self, solver: ModalSolver) {
        self.residuals = self
            .structure
            .meshes
            .iter()
            .map(|row| solver.residual(&row.g))
            .collect();
        self.modal = Some(solver);
    }

    pub fn modal_solver(&self) -> Option<&ModalSolver> {
        self.modal.as_ref()
    }

    /// The same evaluator with the enriched modal basis (see [`ModalSolver::enriched`]).
    pub fn enriched(&self, cutoff_hz: f64) -> Self {
        let mut ev = OrderEvaluator {
            model: self.model,
            structure: self.structure.clone(),
            order: self.order,
            teeth: self.teeth,
            watched: self.watched,
            modal: None,
            residuals: Vec::new(),
        };
        if let Some(m) = &self.modal {
            ev.set_modal(m.enriched(cutoff_hz));
        }
        ev
    }

    /// Largest change of the level (dB, or of the watched displacement's level without
    /// acoustics) and of the watched displacement (relative) at the speeds `rpms` when the modal
    /// basis is enriched to `cutoff_hz` (and at least half as many modes again): the truncation
    /// error the seed's acceptance asks to report. Zero for the direct solve.
    pub fn enrichment_change(&self, rpms: &[f64], cutoff_hz: f64) -> (f64, f64) {
        if self.modal.is_none() {
            return (0.0, 0.0);
        }
        let rich = self.enriched(cutoff_hz);
        rpms.iter().fold((0.0f64, 0.0f64), |(db, rel), &r| {
            let (a, b) = (self.at(r), rich.at(r));
            let level = |p: &OrderPoint| {
                if p.spl_db.is_nan() {
                    20.0 * p.u.log10()
                } else {
                    p.spl_db
                }
            };
            (
                db.max((level(&a) - level(&b)).abs()),
                rel.max(((a.u - b.u) / b.u).abs()),
            )
        })
    }

    pub fn at(&self, rpm: f64) -> OrderPoint {
        self.response(rpm).0
    }

    /// The operating point and the complex amplitudes of the coordinates there.
    pub fn response(&self, rpm: f64) -> (OrderPoint, DVector<Complex64>) {
        let f = mesh_frequency(f64::from(self.order), self.teeth, rpm);
        let omega = 2.0 * PI * f;
        let spec = self.model.spec();
        let amps = mesh_order_amplitudes(spec, &self.structure, self.order, omega);
        let load = load_of_amplitudes(&self.structure, &amps);
        let q = match &self.modal {
            Some(m) => {
                let mut q = m.modal_part(omega, &load);
                for (amp, r) in amps.iter().zip(&self.residuals) {
                    for (qi, ri) in q.iter_mut().zip(r.iter()) {
                        *qi += amp * ri;
                    }
                }
                q
            }
            None => direct(&self.structure, omega, &load),
        };
        let u = q[self.watched].norm();
        let spl_db = receiver_pressure(spec, &self.structure, &q, omega, 0)
            .map_or(f64::NAN, |p| spl_of_peak(p.norm()));
        let erp_db = equivalent_radiated_power(spec, &self.structure, &q, omega)
            .map_or(f64::NAN, power_level);
        let point = OrderPoint {
            rpm,
            frequency_hz: f,
            u,
            v: omega * u,
            a: omega * omega * u,
            spl_db,
            erp_db,
        };
        (point, q)
    }

    /// Complex peak pressure at each receiver of `acoustics.transfer_vectors` for the
    /// coordinate amplitudes `q` at `omega` (of [`Self::response`]); an error outside a table.
    pub fn transfer_pressures(
        &self,
        q: &DVector<Complex64>,
        omega: f64,
    ) -> Result<Vec<Complex64>, String> {
        super::atv::receiver_pressures(self.model.spec(), &self.structure, q, omega)
    }

    /// Complex displacement amplitude of each output point of the model for the coordinate
    /// amplitudes `q` (of [`Self::response`]).
    pub fn point_amplitudes(&self, q: &DVector<Complex64>) -> Vec<Complex64> {
        self.model
            .spec()
            .points
            .iter()
            .map(|p| {
                p.terms
                    .iter()
                    .filter_map(|t| {
                        self.structure
                            .index_of(&t.coordinate)
                            .map(|i| q[i] * t.factor)
                    })
                    .sum()
            })
            .collect()
    }

    /// Speed at which this order crosses each natural frequency, rpm.
    pub fn mode_crossings(&self) -> Vec<f64> {
        let computed;
        let modes = match &self.modal {
            Some(m) => m.modes(),
            None => {
                computed = Modes::compute(&self.structure);
                &computed
            }
        };
        modes
            .frequencies_hz()
            .iter()
            .map(|f| f * 60.0 / (f64::from(self.order) * f64::from(self.teeth)))
            .collect()
    }
}

#[derive(Debug, Clone)]
pub struct Sweep {
    pub order: u32,
    pub points: Vec<OrderPoint>,
    /// Local maxima of the level, each refined by golden-section search.
    pub peaks: Vec<OrderPoint>,
    /// Mode crossings inside the swept range, rpm.
    pub crossings: Vec<f64>,
}

impl Sweep {
    /// The highest refined peak.
    pub fn maximum(&self) -> Option<OrderPoint> {
        self.peaks
            .iter()
            .copied()
            .max_by(|a, b| a.spl_db.total_cmp(&b.spl_db))
    }
}

/// Sweep `from..=to` rpm on `points` evenly spaced speeds and refine every local maximum of the
/// level (of the displacement without acoustics) to 1e-6 rpm.
pub fn sweep(model: &Model, order: u32, from: f64, to: f64, points: usize) -> Sweep {
    sweep_with(&OrderEvaluator::new(model, order), from, to, points)
}

/// [`sweep`] with a given evaluator (direct or modal).
pub fn sweep_with(ev: &OrderEvaluator, from: f64, to: f64, points: usize) -> Sweep {
    let order = ev.order;
    let n = points.max(3);
    let rpms: Vec<f64> = (0..n)
        .map(|i| from + (to - from) * i as f64 / (n - 1) as f64)
        .collect();
    let pts: Vec<OrderPoint> = rpms.iter().map(|&r| ev.at(r)).collect();
    let metric = |p: &OrderPoint| {
        if p.spl_db.is_nan() {
            p.u.ln()
        } else {
            p.spl_db
        }
    };
    let mut peaks = Vec::new();
    for i in 1..n - 1 {
        let (a, b, c) = (metric(&pts[i - 1]), metric(&pts[i]), metric(&pts[i + 1]));
        if b >= a && b > c {
            let rpm = golden_max(|r| metric(&ev.at(r)), rpms[i - 1], rpms[i + 1], 1e-6);
            peaks.push(ev.at(rpm));
        }
    }
    let crossings = ev
        .mode_crossings()
        .into_iter()
        .filter(|r| (from..=to).contains(r))
        .collect();
    Sweep {
        order,
        points: pts,
        peaks,
        crossings,
    }
}

/// Golden-section search for the maximum of a unimodal `f` on `[lo, hi]`.
pub fn golden_max(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > tol {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        }
    }
    0.5 * (lo + hi)
}
