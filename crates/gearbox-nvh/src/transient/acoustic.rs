//! Receiver pressure of the compact baffled radiators, `p_k(t) = s(t - r_k/c) / r_k` with the
//! source term `s = sum rho*S*a_rad / (2*pi)`, and the levels.
//!
//! The source is sampled on a uniform grid (`DT`): within each internal step the radiators'
//! velocity is the cubic Hermite interpolant of the exact step-end velocities and accelerations
//! (the FSAL stage), and the source is its derivative (third-order accurate, matching both
//! step-end accelerations); a fixed-size ring buffer holds the last `max r/c` seconds. Levels are computed on the same grid:
//! `ac_spl_fast` is the exponential "fast" weighting (tau = 0.125 s) of p^2; `ac_spl_steady`
//! the mean of p^2 over the latest completed window of whole mesh periods (at least
//! `STEADY_WINDOW` long; the window closes when the first mesh's phase passes a multiple of
//! 2 pi).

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

#[derive(Debug, Clone, PartialEq)]
struct Receiver {
    r: f64,
    inv_r: f64,
    delay: f64,
    /// The delay on the grid: `delay = (lag - frac) * DT`, `lag` whole samples.
    lag: usize,
    frac: f64,
    p2_fast: f64,
    sum_p2: f64,
    count: u64,
    steady_p2: f64,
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
    /// The current segment's start: time, source, source velocity (`sum c * v_rad`).
    seg_t: f64,
    seg_s: f64,
    seg_sv: f64,
    period_last: f64,
    /// Mesh period count at the newest grid sample (window boundaries).
    period_grid: f64,
    fast_factor: f64,
}

impl Acoustics {
    pub fn new(model: &Model) -> Acoustics {
        let s = model.structure();
        let (radiators, receivers) = match &model.spec().acoustics {
            Some(a) => (
                a.radiators
                    .iter()
                    .filter_map(|r| {
                        s.index_of(&r.coordinate)
                            .map(|i| (i, a.density * r.area / (2.0 * PI)))
                    })
                    .collect(),
                a.receivers
                    .iter()
                    .map(|r| {
                        let delay = r.distance / a.sound_speed;
                        // At least one sample: distances are positive.
                        let d = delay / DT;
                        Receiver {
                            r: r.distance,
                            inv_r: 1.0 / r.distance,
                            delay,
                            lag: (d.ceil() as usize).max(1),
                            frac: d.ceil() - d,
                            p2_fast: 0.0,
                            sum_p2: 0.0,
                            count: 0,
                            steady_p2: 0.0,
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
            (max_delay / DT).ceil() as usize + 4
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
            seg_s: 0.0,
            seg_sv: 0.0,
            period_last: 0.0,
            period_grid: 0.0,
            fast_factor: 1.0 - (-DT / TAU_FAST).exp(),
        }
    }

    pub fn receivers(&self) -> usize {
        self.receivers.len()
    }

    /// Restart at time `t` with source `s` and source velocity `sv` (nothing is heard before
    /// `t + r/c`).
    pub fn restart(&mut self, t: f64, s: f64, sv: f64, period: f64) {
        self.ring.fill(0.0);
        self.t0 = t;
        self.written = 0;
        self.head = 0;
        self.next_period = period.floor() + 1.0;
        self.t_last = t;
        self.s_last = s;
        self.seg_t = t;
        self.seg_s = s;
        self.seg_sv = sv;
        self.period_last = period;
        self.period_grid = period;
        for r in &mut self.receivers {
            r.p2_fast = 0.0;
            r.sum_p2 = 0.0;
            r.count = 0;
            r.steady_p2 = 0.0;
        }
    }

    /// Source term from the accelerations `a`.
    #[inline]
    pub fn source(&self, a: &[f64]) -> f64 {
        self.radiators.iter().map(|&(i, c)| c * a[i]).sum()
    }

    /// Source value at grid index `k` (0 before the start), linear between grid samples;
    /// `k` must not be ahead of the newest sample.
    #[inline]
    fn sample(&self, k: u64) -> f64 {
        let cap = self.ring.len() as u64;
        self.ring[(k % cap) as usize]
    }

    /// Source at time `td <= t_last`, interpolated on the grid; the newest stretch after the
    /// last grid sample uses the last processed value.
    fn source_at(&self, td: f64) -> f64 {
        if td < self.t0 || self.written == 0 {
            return 0.0;
        }
        let x = (td - self.t0) / DT;
        let i = x.floor() as u64;
        let last = self.written - 1;
        if i >= last {
            let t_grid = self.t0 + last as f64 * DT;
            let s_grid = self.sample(last);
            let span = self.t_last - t_grid;
            if span <= 0.0 {
                return s_grid;
            }
            let w = ((td - t_grid) / span).clamp(0.0, 1.0);
            return s_grid + w * (self.s_last - s_grid);
        }
        let w = x - i as f64;
        self.sample(i) + w * (self.sample(i + 1) - self.sample(i))
    }

    /// Process the step from the last step end to `t1`, where the source is `s1`, the source
    /// velocity `sv1` and the first mesh's phase in periods `period1` (linear in between).
    pub fn advance(&mut self, t1: f64, s1: f64, sv1: f64, period1: f64) {
        if self.receivers.is_empty() {
            return;
        }
        let (t0, s0, sv0, p0) = (self.seg_t, self.seg_s, self.seg_sv, self.period_last);
        let h = t1 - t0;
        let inv_h = if h > 0.0 { 1.0 / h } else { 0.0 };
        let c = if h > 0.0 {
            hermite_rate(h, s0, sv0, s1, sv1)
        } else {
            [s1, 0.0, 0.0]
        };
        // This runs at 400 kHz of simulated time: the loop keeps its state in locals.
        let (grid0, cap) = (self.t0, self.ring.len());
        let (mut head, mut written) = (self.head, self.written);
        let mut next_period = self.next_period;
        let ff = self.fast_factor;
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
            ring[head] = c[0] + th * (c[1] + th * c[2]);
            written += 1;
            // Whole mesh periods counted up (or down when the speed is negative).
            let period = p0 + th * (period1 - p0);
            let new_period = period >= next_period || period < next_period - 1.0;
            if new_period {
                next_period = period.floor() + 1.0;
            }
            for r in self.receivers.iter_mut() {
                let p = delayed(ring, head, written, r) * r.inv_r;
                r.p2_fast += ff * (p * p - r.p2_fast);
                r.sum_p2 += p * p;
                r.count += 1;
                if new_period && r.count >= WINDOW_SAMPLES {
                    r.steady_p2 = r.sum_p2 / r.count as f64;
                    r.sum_p2 = 0.0;
                    r.count = 0;
                }
            }
            self.period_grid = period;
        }
        self.head = head;
        self.written = written;
        self.next_period = next_period;
        self.t_last = t1;
        self.s_last = s1;
        self.seg_t = t1;
        self.seg_s = s1;
        self.seg_sv = sv1;
        self.period_last = period1;
    }

    /// The source jumps at the current time (an impact changes the acceleration).
    pub fn jump(&mut self, s: f64) {
        self.s_last = s;
        self.seg_s = s;
    }

    /// Pressure at receiver `k` at time `t` (the current time).
    pub fn pressure(&self, k: usize, t: f64) -> f64 {
        let r = &self.receivers[k];
        self.source_at(t - r.delay) / r.r
    }

    pub fn spl_fast(&self, k: usize) -> f64 {
        level(self.receivers[k].p2_fast)
    }

    pub fn spl_steady(&self, k: usize) -> f64 {
        level(self.receivers[k].steady_p2)
    }

    pub fn write(&self, w: &mut Writer) {
        w.f64s(&self.ring);
        w.f64(self.t0);
        w.u64(self.written);
        w.f64(self.t_last);
        w.f64(self.s_last);
        w.f64(self.seg_t);
        w.f64(self.seg_s);
        w.f64(self.seg_sv);
        w.f64(self.period_last);
        w.f64(self.period_grid);
        for r in &self.receivers {
            w.f64(r.p2_fast);
            w.f64(r.sum_p2);
            w.u64(r.count);
            w.f64(r.steady_p2);
        }
    }

    pub fn read(&mut self, rd: &mut Reader<'_>) -> Result<(), String> {
        rd.f64s_into(&mut self.ring, "acoustic buffer")?;
        self.t0 = rd.f64()?;
        self.written = rd.u64()?;
        self.t_last = rd.f64()?;
        self.s_last = rd.f64()?;
        self.seg_t = rd.f64()?;
        self.seg_s = rd.f64()?;
        self.seg_sv = rd.f64()?;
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
            r.p2_fast = rd.f64()?;
            r.sum_p2 = rd.f64()?;
            r.count = rd.u64()?;
            r.steady_p2 = rd.f64()?;
        }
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
            self.seg_s,
            self.seg_sv,
            self.period_last,
            self.period_grid,
        ];
        let levels = self
            .receivers
            .iter()
            .flat_map(|r| [r.p2_fast, r.sum_p2, r.steady_p2]);
        let finite = values.iter().chain(&self.ring).all(|v| v.is_finite())
            && levels.clone().all(|v| v.is_finite() && v >= 0.0);
        if !finite {
            return Err("an acoustic value is not finite (or a level negative)".into());
        }
        if self.t_last != t || self.seg_t != t {
            return Err(format!(
                "the acoustic source ends at {} s, not at the state's time {t} s",
                self.t_last
            ));
        }
        let grid = |k: u64| self.t0 + k as f64 * DT;
        let on_grid = grid(self.written) > t && (self.written == 0 || grid(self.written - 1) <= t);
        if !on_grid || self.receivers.iter().any(|r| r.count > self.written) {
            return Err(format!(
                "{} acoustic samples since {} s do not end at the state's time {t} s",
                self.written, self.t0
            ));
        }
        Ok(())
    }
}

/// Time derivative, as `c0 + c1 th + c2 th^2` in the fraction `th` of the step, of the cubic
/// Hermite interpolant of a quantity with values `v0`, `v1` and rates `r0`, `r1` at the ends of
/// a step of length `h`.
#[inline]
fn hermite_rate(h: f64, r0: f64, v0: f64, r1: f64, v1: f64) -> [f64; 3] {
    let d = if h > 0.0 { 6.0 * (v0 - v1) / h } else { 0.0 };
    [r0, -d - 4.0 * r0 - 2.0 * r1, d + 3.0 * (r0 + r1)]
}

/// Source `delay` before the newest grid sample (at ring index `head`, `written` samples so
/// far): linear between the two grid samples around it, 0 before the start.
#[inline(always)]
fn delayed(ring: &[f64], head: usize, written: u64, r: &Receiver) -> f64 {
    if written <= r.lag as u64 {
        return 0.0;
    }
    let cap = ring.len();
    let i = if head >= r.lag {
        head - r.lag
    } else {
        head + cap - r.lag
    };
    let a = ring[i];
    let b = ring[if i + 1 == cap { 0 } else { i + 1 }];
    a + r.frac * (b - a)
}

fn level(p2: f64) -> f64 {
    10.0 * (p2.max(FLOOR_P2) / (P_REF * P_REF)).log10()
}

#[cfg(test)]
mod tests {
    use super::hermite_rate;

    #[test]
    fn hermite_rate_is_exact_for_cubics() {
        // v = t^3 - 2t on [0.5, 0.9]: rate 3t^2 - 2.
        let (a, b) = (0.5, 0.9);
        let v = |t: f64| t * t * t - 2.0 * t;
        let r = |t: f64| 3.0 * t * t - 2.0;
        for th in [0.0, 0.3, 0.77, 1.0] {
            let t = a + th * (b - a);
            let c = hermite_rate(b - a, r(a), v(a), r(b), v(b));
            let got = c[0] + th * (c[1] + th * c[2]);
            assert!((got - r(t)).abs() < 1e-13, "{got} vs {}", r(t));
        }
    }
}
