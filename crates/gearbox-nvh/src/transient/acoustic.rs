//! Receiver pressure of the compact baffled radiators, `p_k(t) = s(t - r_k/c) / r_k` with the
//! source term `s = sum rho*S*a_rad / (2*pi)`, and the levels.
//!
//! The source is sampled on a uniform grid (`DT`, 400 kHz). Within each internal step it is the
//! second derivative of the Hermite interpolant of the radiators' weighted displacement that
//! matches the exact displacement, velocity and acceleration at both step ends and at the start
//! of the step before (degree 8, seventh-order accurate: 2e-10 of the amplitude at 0.3 rad per
//! step, 2e-7 at 0.63), or only at the two ends (quintic) after a restart or an impact. The
//! accelerations are the FSAL stages, so this costs no right-hand side. A fixed-size
//! ring buffer holds the last `max r/c` seconds. The delayed source between grid samples is read
//! with eight-point Lagrange interpolation (error about `(w DT)^8 / 10^4`, below 1e-9 at 10 kHz):
//! a linear read would lose `(w DT)^2 / 8` of the amplitude, 1e-3 dB at 2.3 kHz.
//!
//! Levels are computed on the same grid: `ac_spl_fast` is the exponential "fast" weighting
//! (tau = 0.125 s) of p^2; `ac_spl_steady` the mean of p^2 over the latest completed window of
//! whole mesh periods (at least `STEADY_WINDOW` long; the window closes when the first mesh's
//! phase passes a multiple of 2 pi).

use super::state_io::{Reader, Writer};
use crate::analysis::acoustics::P_REF;
use crate::model::Model;
use std::f64::consts::PI;

/// Grid spacing of the source samples, s (400 kHz).
pub const DT: f64 = 2.5e-6;
pub const TAU_FAST: f64 = 0.125;
pub const STEADY_WINDOW: f64 = 0.02;
/// `STEADY_WINDOW` in grid samples.
const WINDOW_SAMPLES: u64 = 8000;
/// Levels report at least this (no sound yet): -100 dB re 20 uPa.
const FLOOR_P2: f64 = P_REF * P_REF * 1e-10;

/// What the radiators emit at one instant: the weighted sums `sum rho*S/(2 pi) * q` of their
/// displacements, velocities and accelerations (`a` is the source term).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Emission {
    pub x: f64,
    pub v: f64,
    pub a: f64,
    /// Instantaneous equivalent radiated power of the patches, W (0 without patches): linear
    /// between step ends on the grid, whose mean over whole periods it keeps.
    pub erp: f64,
}

/// Points of the Lagrange stencil that reads the delayed source between grid samples.
const STENCIL: usize = 8;

#[derive(Debug, Clone, PartialEq)]
struct Receiver {
    r: f64,
    inv_r: f64,
    delay: f64,
    /// The delay on the grid, `delay = (lag - frac) * DT` with `lag` whole samples.
    lag: usize,
    /// The stencil's first point is `back` samples before the newest one, and `weights` read
    /// the source `delay` before the newest sample from the `STENCIL` points from there on.
    back: usize,
    weights: [f64; STENCIL],
    level: Level,
}

/// A receiver's running levels: the fast-weighted `p^2` and the mean of `p^2` over the latest
/// closed window of whole mesh periods.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Level {
    p2_fast: f64,
    sum_p2: f64,
    count: u64,
    steady_p2: f64,
}

impl Level {
    /// One grid sample `p2` (fast weighting factor `ff`); a window of at least `window`
    /// samples closes when a new mesh period starts.
    #[inline]
    pub fn add(&mut self, p2: f64, ff: f64, new_period: bool, window: u64) {
        self.p2_fast += ff * (p2 - self.p2_fast);
        self.sum_p2 += p2;
        self.count += 1;
        if new_period && self.count >= window {
            self.steady_p2 = self.sum_p2 / self.count as f64;
            self.sum_p2 = 0.0;
            self.count = 0;
        }
    }

    pub fn fast_db(&self) -> f64 {
        level(self.p2_fast)
    }

    pub fn steady_db(&self) -> f64 {
        level(self.steady_p2)
    }

    pub fn write(&self, w: &mut Writer) {
        w.f64(self.p2_fast);
        w.f64(self.sum_p2);
        w.u64(self.count);
        w.f64(self.steady_p2);
    }

    pub fn read(&mut self, rd: &mut Reader<'_>) -> Result<(), String> {
        self.p2_fast = rd.f64()?;
        self.sum_p2 = rd.f64()?;
        self.count = rd.u64()?;
        self.steady_p2 = rd.f64()?;
        Ok(())
    }

    /// Finite and non-negative.
    pub fn is_valid(&self) -> bool {
        [self.p2_fast, self.sum_p2, self.steady_p2]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
    }
}

/// Counts whole mesh periods on a grid: `tick` is true when the phase (in periods) passes the
/// next whole period (or falls below the last one when the speed is negative).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PeriodClock {
    pub next_period: f64,
}

impl PeriodClock {
    pub fn new(period: f64) -> PeriodClock {
        PeriodClock {
            next_period: period.floor() + 1.0,
        }
    }

    #[inline]
    pub fn tick(&mut self, period: f64) -> bool {
        let new = period >= self.next_period || period < self.next_period - 1.0;
        if new {
            self.next_period = period.floor() + 1.0;
        }
        new
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Acoustics {
    /// (coordinate, rho*S/(2 pi)).
    radiators: Vec<(usize, f64)>,
    receivers: Vec<Receiver>,
    ring: Vec<f64>,
    /// Grid origin and number of samples written.
    t0: f64,
    written: u64,
    /// Ring index of the newest sample (`(written - 1) % capacity`).
    head: usize,
    /// The mesh period count at which the next steady window may close (above `period_grid`).
    next_period: f64,
    /// Source at the last processed time.
    t_last: f64,
    s_last: f64,
    /// The current segment's start: time and emission.
    seg_t: f64,
    seg: Emission,
    /// The start of the segment before, while the source is smooth across `seg_t` (not after a
    /// restart or an impact).
    prev: Option<(f64, Emission)>,
    period_last: f64,
    /// Mesh period count at the newest grid sample (window boundaries).
    period_grid: f64,
    fast_factor: f64,
    /// The patches' ERP on the grid: fast weighting, and the sum over the open window and the
    /// mean of the latest closed one (the windows of the receivers' steady level).
    erp_fast: f64,
    erp_sum: f64,
    erp_steady: f64,
}

impl Acoustics {
    /// The acoustics of `model`, its radiators read through `basis` in modal coordinates.
    pub fn new(model: &Model, basis: Option<&super::basis::Basis>) -> Acoustics {
        let s = model.structure();
        let (radiators, receivers) = match &model.spec().acoustics {
            Some(a) => (
                {
                    // Each radiator's coordinate, or its output point's terms.
                    let terms: Vec<(usize, f64)> = a
                        .radiators
                        .iter()
                        .flat_map(|r| {
                            let c = a.density * r.area / (2.0 * PI);
                            s.link_terms(model.spec(), &r.coordinate, crate::model::format::GROUND)
                                .into_iter()
                                .map(move |(i, f)| (i, c * f))
                        })
                        .collect();
                    match basis {
                        Some(b) => b.project_terms(&terms),
                        None => terms,
                    }
                },
                a.receivers
                    .iter()
                    .map(|r| {
                        let delay = r.distance / a.sound_speed;
                        // At least one sample: distances are positive.
                        let d = delay / DT;
                        let lag = (d.ceil() as usize).max(1);
                        // Centred around the delayed instant, unless that is among the newest
                        // samples (delays under 4 DT).
                        let back = (lag + STENCIL / 2 - 1).max(STENCIL - 1);
                        Receiver {
                            r: r.distance,
                            inv_r: 1.0 / r.distance,
                            delay,
                            lag,
                            back,
                            weights: lagrange(back as f64 - d),
                            level: Level::default(),
                        }
                    })
                    .collect::<Vec<_>>(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        let max_delay = receivers.iter().map(|r| r.delay).fold(0.0, f64::max);
        let cap = if receivers.is_empty() {
            0
        } else {
            (max_delay / DT).ceil() as usize + 2 * STENCIL
        };
        Acoustics {
            radiators,
            receivers,
            ring: vec![0.0; cap],
            t0: 0.0,
            written: 0,
            head: 0,
            next_period: 1.0,
            t_last: 0.0,
            s_last: 0.0,
            seg_t: 0.0,
            seg: Emission::default(),
            prev: None,
            period_last: 0.0,
            period_grid: 0.0,
            fast_factor: 1.0 - (-DT / TAU_FAST).exp(),
            erp_fast: 0.0,
            erp_sum: 0.0,
            erp_steady: 0.0,
        }
    }

    pub fn receivers(&self) -> usize {
        self.receivers.len()
    }

    /// Restart at time `t` with emission `e` (nothing is heard before `t + r/c`).
    pub fn restart(&mut self, t: f64, e: Emission, period: f64) {
        self.ring.fill(0.0);
        self.t0 = t;
        self.written = 0;
        self.head = 0;
        self.next_period = period.floor() + 1.0;
        self.t_last = t;
        self.s_last = e.a;
        self.seg_t = t;
        self.seg = e;
        self.prev = None;
        self.period_last = period;
        self.period_grid = period;
        for r in &mut self.receivers {
            r.level = Level::default();
        }
        self.erp_fast = 0.0;
        self.erp_sum = 0.0;
        self.erp_steady = 0.0;
    }

    /// The emission of the state with positions and velocities `y` (`2n` values) and
    /// accelerations `a` (`n` values).
    #[inline]
    pub fn emission(&self, y: &[f64], a: &[f64]) -> Emission {
        let n = a.len();
        let mut e = Emission::default();
        for &(i, c) in &self.radiators {
            e.x += c * y[i];
            e.v += c * y[n + i];
            e.a += c * a[i];
        }
        e
    }

    /// Source term from the accelerations `a`.
    #[inline]
    pub fn source(&self, a: &[f64]) -> f64 {
        self.radiators.iter().map(|&(i, c)| c * a[i]).sum()
    }

    /// The emission of positions and velocities `y` (`2n` values) with the source term `a`
    /// known otherwise (the exponential method's exact output).
    pub fn emission_at(&self, y: &[f64], a: f64) -> Emission {
        let n = y.len() / 2;
        let mut e = Emission {
            a,
            ..Emission::default()
        };
        for &(i, c) in &self.radiators {
            e.x += c * y[i];
            e.v += c * y[n + i];
        }
        e
    }

    /// Source value at grid index `k`: 0 before the start; `k` must not be ahead of the newest
    /// sample nor more than the ring's length behind it.
    #[inline]
    fn sample(&self, k: i64) -> f64 {
        if k < 0 {
            return 0.0;
        }
        let cap = self.ring.len() as u64;
        self.ring[(k as u64 % cap) as usize]
    }

    /// Source at time `td <= t_last`, interpolated on the grid (the eight-point stencil around
    /// it, or the newest eight points); the newest stretch after the last grid sample is linear
    /// up to the last processed value.
    fn source_at(&self, td: f64) -> f64 {
        if td < self.t0 || self.written == 0 {
            return 0.0;
        }
        let x = (td - self.t0) / DT;
        let last = self.written as i64 - 1;
        if x >= last as f64 {
            let t_grid = self.t0 + last as f64 * DT;
            let s_grid = self.sample(last);
            let span = self.t_last - t_grid;
            if span <= 0.0 {
                return s_grid;
            }
            let w = ((td - t_grid) / span).clamp(0.0, 1.0);
            return s_grid + w * (self.s_last - s_grid);
        }
        let first = (x.floor() as i64 - (STENCIL as i64 / 2 - 1)).min(last - (STENCIL as i64 - 1));
        let w = lagrange(x - first as f64);
        (0..STENCIL)
            .map(|j| w[j] * self.sample(first + j as i64))
            .sum()
    }

    /// Process the step from the last step end to `t1`, where the emission is `e1` and the
    /// first mesh's phase in periods `period1` (linear in between).
    pub fn advance(&mut self, t1: f64, e1: Emission, period1: f64) {
        if self.receivers.is_empty() {
            return;
        }
        let (t0, e0, p0) = (self.seg_t, self.seg, self.period_last);
        let h = t1 - t0;
        let inv_h = if h > 0.0 { 1.0 / h } else { 0.0 };
        let seg = if h > 0.0 {
            Segment::new(self.prev.map(|(t, e)| (t0 - t, e)), h, &e0, &e1)
        } else {
            Segment::constant(e1.a)
        };
        // This runs at 400 kHz of simulated time: the loop keeps its state in locals.
        let (grid0, cap) = (self.t0, self.ring.len());
        let (mut head, mut written) = (self.head, self.written);
        let mut clock = PeriodClock {
            next_period: self.next_period,
        };
        let ff = self.fast_factor;
        let (erp0, erp1) = (e0.erp, e1.erp);
        let (mut erp_fast, mut erp_sum, mut erp_steady) =
            (self.erp_fast, self.erp_sum, self.erp_steady);
        let ring = &mut self.ring[..];
        loop {
            let tk = grid0 + written as f64 * DT;
            if tk > t1 {
                break;
            }
            let th = if h > 0.0 {
                ((tk - t0) * inv_h).clamp(0.0, 1.0)
            } else {
                1.0
            };
            if written > 0 {
                head += 1;
                if head == cap {
                    head = 0;
                }
            }
            ring[head] = seg.at(th);
            written += 1;
            // Whole mesh periods counted up (or down when the speed is negative).
            let period = p0 + th * (period1 - p0);
            let new_period = clock.tick(period);
            let erp = erp0 + th * (erp1 - erp0);
            erp_fast += ff * (erp - erp_fast);
            erp_sum += erp;
            // The receivers share one window count (the first's).
            if let Some(r) = self.receivers.first() {
                if new_period && r.level.count + 1 >= WINDOW_SAMPLES {
                    erp_steady = erp_sum / (r.level.count + 1) as f64;
                    erp_sum = 0.0;
                }
            }
            for r in self.receivers.iter_mut() {
                let p = delayed(ring, head, written, r) * r.inv_r;
                r.level.add(p * p, ff, new_period, WINDOW_SAMPLES);
            }
            self.period_grid = period;
        }
        self.head = head;
        self.written = written;
        self.next_period = clock.next_period;
        self.erp_fast = erp_fast;
        self.erp_sum = erp_sum;
        self.erp_steady = erp_steady;
        self.t_last = t1;
        self.s_last = e1.a;
        self.prev = (h > 0.0).then_some((t0, e0));
        self.seg_t = t1;
        self.seg = e1;
        self.period_last = period1;
    }

    /// The source jumps at the current time (an impact changes the acceleration; displacement
    /// and velocity are continuous).
    pub fn jump(&mut self, a: f64) {
        self.s_last = a;
        self.seg.a = a;
        self.prev = None;
    }

    /// Pressure at receiver `k` at time `t` (the current time).
    pub fn pressure(&self, k: usize, t: f64) -> f64 {
        let r = &self.receivers[k];
        self.source_at(t - r.delay) / r.r
    }

    pub fn spl_fast(&self, k: usize) -> f64 {
        self.receivers[k].level.fast_db()
    }

    pub fn spl_steady(&self, k: usize) -> f64 {
        self.receivers[k].level.steady_db()
    }

    /// The patches' ERP level, dB re 1 pW: fast weighting (0.125 s) and the mean over the
    /// latest window of whole mesh periods (that of `spl_steady`).
    pub fn erp_levels(&self) -> (f64, f64) {
        (power_level(self.erp_fast), power_level(self.erp_steady))
    }

    pub fn write(&self, w: &mut Writer) {
        w.f64s(&self.ring);
        w.f64(self.t0);
        w.u64(self.written);
        w.f64(self.t_last);
        w.f64(self.s_last);
        w.f64(self.seg_t);
        w.f64(self.seg.x);
        w.f64(self.seg.v);
        w.f64(self.seg.a);
        let (t, e) = self.prev.unwrap_or((f64::NAN, Emission::default()));
        w.f64(t);
        w.f64(e.x);
        w.f64(e.v);
        w.f64(e.a);
        w.f64(self.period_last);
        w.f64(self.period_grid);
        for r in &self.receivers {
            r.level.write(w);
        }
        w.f64(self.seg.erp);
        w.f64(e.erp);
        w.f64(self.erp_fast);
        w.f64(self.erp_sum);
        w.f64(self.erp_steady);
    }

    pub fn read(&mut self, rd: &mut Reader<'_>) -> Result<(), String> {
        rd.f64s_into(&mut self.ring, "acoustic buffer")?;
        self.t0 = rd.f64()?;
        self.written = rd.u64()?;
        self.t_last = rd.f64()?;
        self.s_last = rd.f64()?;
        self.seg_t = rd.f64()?;
        self.seg.x = rd.f64()?;
        self.seg.v = rd.f64()?;
        self.seg.a = rd.f64()?;
        let t = rd.f64()?;
        let mut e = Emission {
            x: rd.f64()?,
            v: rd.f64()?,
            a: rd.f64()?,
            erp: 0.0,
        };
        self.period_last = rd.f64()?;
        self.period_grid = rd.f64()?;
        self.next_period = self.period_grid.floor() + 1.0;
        let cap = self.ring.len() as u64;
        self.head = if cap == 0 {
            0
        } else {
            (self.written.max(1) - 1).checked_rem(cap).unwrap_or(0) as usize
        };
        for r in &mut self.receivers {
            r.level.read(rd)?;
        }
        self.seg.erp = rd.f64()?;
        e.erp = rd.f64()?;
        // No segment before is written as a NaN time.
        self.prev = (!t.is_nan()).then_some((t, e));
        self.erp_fast = rd.f64()?;
        self.erp_sum = rd.f64()?;
        self.erp_steady = rd.f64()?;
        Ok(())
    }
}

impl Acoustics {
    /// The invariants of a written state at simulation time `t`: the segment ends at `t`, the
    /// grid holds exactly the samples up to `t`, the values are finite.
    pub fn check_restored(&self, t: f64) -> Result<(), String> {
        if self.receivers.is_empty() {
            return Ok(());
        }
        let values = [
            self.t0,
            self.s_last,
            self.seg.x,
            self.seg.v,
            self.seg.a,
            self.period_last,
            self.period_grid,
        ];
        let levels = self
            .receivers
            .iter()
            .flat_map(|r| [r.level.p2_fast, r.level.sum_p2, r.level.steady_p2])
            .chain([self.erp_fast, self.erp_sum, self.erp_steady, self.seg.erp]);
        let finite = values.iter().chain(&self.ring).all(|v| v.is_finite())
            && levels.clone().all(|v| v.is_finite() && v >= 0.0);
        if !finite {
            return Err("an acoustic value is not finite (or a level negative)".into());
        }
        let prev_ok = self
            .prev
            .is_none_or(|(tp, e)| tp < t && [e.x, e.v, e.a].iter().all(|v| v.is_finite()));
        if !prev_ok {
            return Err(
                "the acoustic segment before the current one is not finite or not before it".into(),
            );
        }
        if self.t_last != t || self.seg_t != t {
            return Err(format!(
                "the acoustic source ends at {} s, not at the state's time {t} s",
                self.t_last
            ));
        }
        let grid = |k: u64| self.t0 + k as f64 * DT;
        // Nothing is sampled before the first step (the first sample is at `t0` itself).
        let on_grid = if self.written == 0 {
            t == self.t0
        } else {
            grid(self.written - 1) <= t && grid(self.written) > t
        };
        if !on_grid || self.receivers.iter().any(|r| r.level.count > self.written) {
            return Err(format!(
                "{} acoustic samples since {} s do not end at the state's time {t} s",
                self.written, self.t0
            ));
        }
        Ok(())
    }
}

/// The source over one step, as a function of the fraction `u` of the step: the second
/// derivative of the quintic Hermite interpolant of the displacement sum over the step, plus,
/// when the start of the step before is known, the degree-8 correction `g(u) m(u)` with
/// `g = u^3 (u - 1)^3` (which leaves the step-end values alone) and the quadratic `m` fitted to
/// the displacement, velocity and acceleration there.
struct Segment {
    h2: f64,
    /// The quintic's second derivative, `q0 + q1 u + q2 u^2 + q3 u^3`, already divided by h^2.
    q: [f64; 4],
    /// `m(u) = m0 + m1 u + m2 u^2` in scaled units (displacement, per step fraction).
    m: [f64; 3],
}

impl Segment {
    fn constant(a: f64) -> Segment {
        Segment {
            h2: 1.0,
            q: [a, 0.0, 0.0, 0.0],
            m: [0.0; 3],
        }
    }

    /// The step of length `h` from `e0` to `e1`, and `before`: the step before's length and
    /// starting emission, if the source is smooth across `e0`.
    fn new(before: Option<(f64, Emission)>, h: f64, e0: &Emission, e1: &Emission) -> Segment {
        // The quintic p(u) = X0 + hV0 u + h^2 A0/2 u^2 + c3 u^3 + c4 u^4 + c5 u^5.
        let h2 = h * h;
        let dx = e1.x - e0.x - h * e0.v - h2 * e0.a / 2.0;
        let dv = h * (e1.v - e0.v) - h2 * e0.a;
        let da = h2 * (e1.a - e0.a);
        let c = [
            e0.x,
            h * e0.v,
            h2 * e0.a / 2.0,
            10.0 * dx - 4.0 * dv + da / 2.0,
            -15.0 * dx + 7.0 * dv - da,
            6.0 * dx - 3.0 * dv + da / 2.0,
        ];
        let q = [e0.a, 6.0 * c[3] / h2, 12.0 * c[4] / h2, 20.0 * c[5] / h2];
        let mut seg = Segment { h2, q, m: [0.0; 3] };
        // What the cubic Hermite of the velocity misses of the displacement change: where it is
        // not known to three digits (tiny steps, large static displacements) the higher terms
        // are rounding noise, and the lower ones accurate anyway.
        let r = e1.x - e0.x - h * (e0.v + e1.v) / 2.0 - h2 * (e0.a - e1.a) / 12.0;
        let noise = 1e3 * f64::EPSILON * (e0.x.abs() + e1.x.abs() + h * (e0.v.abs() + e1.v.abs()));
        if r.abs() <= noise {
            seg.q = [
                e0.a,
                -6.0 * (e0.v - e1.v) / h - 4.0 * e0.a - 2.0 * e1.a,
                6.0 * (e0.v - e1.v) / h + 3.0 * (e0.a + e1.a),
                0.0,
            ];
            return seg;
        }
        let Some((hb, eb)) = before else {
            return seg;
        };
        // Fit m at u = -rho; steps of very different lengths would make that an extrapolation
        // far out of the step, so the quintic stays alone there.
        let rho = hb / h;
        if !(0.1..=10.0).contains(&rho) {
            return seg;
        }
        let u = -rho;
        let p = |u: f64| c.iter().rev().fold(0.0, |acc, &ck| acc * u + ck);
        let dp = |u: f64| (1..6).rev().fold(0.0, |acc, k| acc * u + k as f64 * c[k]);
        let ddp = |u: f64| {
            (2..6)
                .rev()
                .fold(0.0, |acc, k| acc * u + (k * (k - 1)) as f64 * c[k])
        };
        let (r0, r1, r2) = (eb.x - p(u), h * eb.v - dp(u), h2 * eb.a - ddp(u));
        let (g, g1, g2) = g_and_derivatives(u);
        let m0 = r0 / g;
        let m1 = (r1 - g1 * m0) / g;
        let m2 = (r2 - g2 * m0 - 2.0 * g1 * m1) / g;
        // m(u) about u = -rho, expanded in powers of u.
        let half = m2 / 2.0;
        seg.m = [m0 - m1 * u + half * u * u, m1 - 2.0 * half * u, half];
        seg
    }

    /// The source at fraction `u` of the step.
    #[inline]
    fn at(&self, u: f64) -> f64 {
        let q = &self.q;
        let quintic = q[0] + u * (q[1] + u * (q[2] + u * q[3]));
        let m = &self.m;
        if m == &[0.0; 3] {
            return quintic;
        }
        let (g, g1, g2) = g_and_derivatives(u);
        let (mv, m1, m2) = (
            m[0] + u * (m[1] + u * m[2]),
            m[1] + 2.0 * u * m[2],
            2.0 * m[2],
        );
        quintic + (g2 * mv + 2.0 * g1 * m1 + g * m2) / self.h2
    }
}

/// `g = u^3 (u - 1)^3` and its first two derivatives.
#[inline]
fn g_and_derivatives(u: f64) -> (f64, f64, f64) {
    let p = u * (u - 1.0);
    let dp = 2.0 * u - 1.0;
    (p * p * p, 3.0 * p * p * dp, 6.0 * p * dp * dp + 6.0 * p * p)
}

/// Weights of the `STENCIL`-point Lagrange interpolation at `u` (in samples after the first
/// point).
fn lagrange(u: f64) -> [f64; STENCIL] {
    let mut w = [1.0; STENCIL];
    for (j, wj) in w.iter_mut().enumerate() {
        for m in (0..STENCIL).filter(|&m| m != j) {
            *wj *= (u - m as f64) / (j as f64 - m as f64);
        }
    }
    w
}

/// Source `delay` before the newest grid sample (at ring index `head`, `written` samples so
/// far), from the receiver's stencil; 0 until the first sample has travelled that far.
#[inline(always)]
fn delayed(ring: &[f64], head: usize, written: u64, r: &Receiver) -> f64 {
    if written <= r.lag as u64 {
        return 0.0;
    }
    let cap = ring.len();
    let mut i = if head >= r.back {
        head - r.back
    } else {
        head + cap - r.back
    };
    let mut p = 0.0;
    for w in r.weights {
        p += w * ring[i];
        i += 1;
        if i == cap {
            i = 0;
        }
    }
    p
}

fn level(p2: f64) -> f64 {
    10.0 * (p2.max(FLOOR_P2) / (P_REF * P_REF)).log10()
}

/// Power level re 1 pW, floored like the pressure levels (-100 dB).
fn power_level(w: f64) -> f64 {
    10.0 * (w.max(1e-22) / crate::analysis::acoustics::W_REF).log10()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn emission_of(x: impl Fn(f64) -> [f64; 3], t: f64) -> Emission {
        let [x, v, a] = x(t);
        Emission { x, v, a, erp: 0.0 }
    }

    /// Displacement `sum c_k t^k` with its two derivatives.
    fn poly(c: &'static [f64]) -> impl Fn(f64) -> [f64; 3] {
        move |t| {
            let mut out = [0.0; 3];
            for (k, &ck) in c.iter().enumerate() {
                let k = k as i32;
                out[0] += ck * t.powi(k);
                out[1] += ck * f64::from(k) * t.powi(k - 1);
                out[2] += ck * f64::from(k * (k - 1)) * t.powi(k - 2);
            }
            out
        }
    }

    fn max_error(seg: &Segment, x: &impl Fn(f64) -> [f64; 3], t0: f64, h: f64) -> f64 {
        (0..=20)
            .map(|k| {
                let u = k as f64 / 20.0;
                (seg.at(u) - x(t0 + u * h)[2]).abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_step_alone_is_exact_for_quintic_displacements() {
        let x = poly(&[0.0, 1.0, 0.0, -2.0, 0.0, 1.0]);
        let (t0, h) = (0.5, 0.4);
        let seg = Segment::new(None, h, &emission_of(&x, t0), &emission_of(&x, t0 + h));
        assert!(max_error(&seg, &x, t0, h) < 1e-11);
    }

    #[test]
    fn with_the_step_before_it_is_exact_for_degree_eight_displacements() {
        let x = poly(&[0.3, 1.0, 0.0, -2.0, 0.5, 1.0, -0.7, 0.2, 0.1]);
        for hb in [0.15, 0.4, 0.9] {
            let (t0, h) = (0.5, 0.4);
            let before = Some((hb, emission_of(&x, t0 - hb)));
            let seg = Segment::new(before, h, &emission_of(&x, t0), &emission_of(&x, t0 + h));
            let err = max_error(&seg, &x, t0, h);
            assert!(err < 1e-9, "step before {hb}: {err:e}");
        }
    }

    #[test]
    fn a_sine_at_0_63_rad_per_step_is_read_to_3e_7() {
        // The closed-form errors of the two interpolants for sin(t + 0.3), steps of 0.63.
        let x = |t: f64| [(t + 0.3).sin(), (t + 0.3).cos(), -(t + 0.3).sin()];
        let h = 0.63;
        let alone = Segment::new(None, h, &emission_of(x, 0.0), &emission_of(x, h));
        let both = Segment::new(
            Some((h, emission_of(x, -h))),
            h,
            &emission_of(x, 0.0),
            &emission_of(x, h),
        );
        let (ea, eb) = (max_error(&alone, &x, 0.0, h), max_error(&both, &x, 0.0, h));
        assert!(ea > 1e-5 && ea < 1e-4, "quintic {ea:e}");
        assert!(eb < 3e-7, "degree 8 {eb:e}");
    }

    #[test]
    fn lagrange_weights_reproduce_degree_seven_polynomials() {
        let p = |x: f64| 0.5 - x + 0.1 * x.powi(3) - 0.01 * x.powi(7);
        for u in [0.0, 2.5, 3.7, 7.0] {
            let w = lagrange(u);
            let got: f64 = (0..STENCIL).map(|j| w[j] * p(j as f64)).sum();
            assert!(
                (got - p(u)).abs() < 1e-9 * p(u).abs().max(1.0),
                "{got} vs {}",
                p(u)
            );
        }
    }
}
