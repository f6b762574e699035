//! Receivers of acoustic transfer vectors in the transient: the causal FIR equivalent of each
//! table (`analysis::atv`), convolved with the patches' normal displacements.
//!
//! Design, by frequency sampling. The kernel is the pressure per unit normal *displacement*,
//! `G(f) = i w ATV(f) W(f)`: displacements are the smoothest input (their spectrum falls off
//! fastest, so what lies above the sampling's Nyquist frequency and folds back is smallest).
//! Inside the table the vectors are interpolated as in the frequency domain (magnitude and
//! unwrapped phase linear); below its first frequency the magnitude falls linearly to 0 at 0 Hz
//! and the phase continues with the first interval's slope (a compact radiator's vector is then
//! exact there too); above its top frequency `f_top` the last magnitude is kept, the phase
//! continues with the last slope, and `W` tapers it with a raised cosine to 0 at `1.5 f_top`:
//! the FIR's band is the table's, content above it is not extrapolated but faded out. The
//! sampling rate is `4 f_top`, so `G` vanishes well below the Nyquist frequency and the
//! sampled kernel `c_m = g(m / f_s) / f_s` is the continuous impulse response itself, read on
//! a fine grid (`PHASES` points per sample) as well for output times between samples.
//!
//! The kernel is causal by truncation: the taps keep every sample from 0 up to where the rest
//! holds less than 1e-14 of its energy; what is dropped (the part before t = 0 and the tail)
//! is reported as `<name>_fir_error`, the root of the dropped energy over the whole. A vector
//! with a propagation delay longer than its pulse width loses nothing.
//!
//! Running: the patches' normal displacements are sampled on the FIR's grid from the quintic
//! Hermite interpolant of displacement, velocity and acceleration at the step ends (the FSAL
//! accelerations: no extra right-hand side), kept in a history of the taps' length, and each
//! new sample gives each receiver's pressure (and its levels, like the compact receivers').
//! Before the start the displacements are taken as the start's (a structure at rest there).
//! The pressure at an output time between samples uses the kernel shifted by the fraction
//! (the fine grid, cubic between its points): the newest samples' contributions are exact.

use super::acoustic::{Level, PeriodClock, STEADY_WINDOW, TAU_FAST};
use super::state_io::{Reader, Writer};
use super::system::Patches;
use crate::analysis::atv::Table;
use num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// The FIR's sampling rate as a multiple of the table's top frequency.
pub const RATE_PER_TOP: f64 = 4.0;
/// The band edge above the top frequency: centre and width in multiples of it (half-way to the
/// Nyquist frequency, 1/12 of the gap).
const TAPER_CENTRE: f64 = 1.5;
const TAPER_SIGMA: f64 = 1.0 / 12.0;
/// Points of the fine kernel per sample.
const PHASES: usize = 32;
/// The causal tail after the last tap holds at most this fraction of the kernel's energy.
const TAIL_ENERGY: f64 = 1e-14;
/// The design's period (FFT length) and the taps are bounded.
const MAX_PERIOD: usize = 1 << 18;
pub const MAX_TAPS: usize = 1 << 16;

/// One receiver's FIR: per patch, the taps and the fine kernel.
#[derive(Debug, Clone, PartialEq)]
pub struct Fir {
    pub rate_hz: f64,
    pub taps: usize,
    /// Per patch, `c((i / PHASES) / rate)` for `i` in `0 .. (taps + 2) * PHASES`.
    fine: Vec<Vec<f64>>,
    /// Per patch, the taps newest-last: `c_(taps-1), ..., c_1, c_0` (a dot product with the
    /// history in time order).
    reversed: Vec<Vec<f64>>,
    /// Root of the dropped over the whole kernel energy (all patches).
    pub error: f64,
}

/// The FIR of `table` sampled at `rate_hz` (at least `RATE_PER_TOP` times its top frequency).
pub fn design(table: &Table, rate_hz: f64) -> Result<Fir, String> {
    let hi = table.range().1;
    if hi <= 0.0 {
        return Err("the table's top frequency must be above 0 Hz".into());
    }
    let patches = table.values[0].len();
    let f = &table.frequencies_hz;
    let df = f.windows(2).map(|w| w[1] - w[0]).fold(hi, f64::min);
    let delay = (0..patches)
        .map(|j| group_delay(table, j))
        .fold(0.0, f64::max);
    let period = (2.0 / df).max(2.0 * delay + 200.0 / hi);
    let n = ((period * rate_hz).ceil() as usize)
        .next_power_of_two()
        .max(64);
    if n > MAX_PERIOD {
        return Err(format!(
            "its FIR would need {n} samples per period (frequency spacing {df} Hz, delay {delay:.3e} s at {rate_hz} Hz); at most {MAX_PERIOD}"
        ));
    }
    let ifft = FftPlanner::new().plan_fft_inverse(n);
    let mut buf = vec![Complex64::new(0.0, 0.0); n];
    let spectra: Vec<Vec<Complex64>> = (0..patches)
        .map(|j| kernel_spectrum(table, j, rate_hz, n))
        .collect();
    // The coarse kernels (phase 0): the taps and the energy.
    let mut coarse = Vec::with_capacity(patches);
    for g in &spectra {
        hermitian(g, 0.0, &mut buf);
        ifft.process(&mut buf);
        coarse.push(buf.iter().map(|z| z.re / n as f64).collect::<Vec<f64>>());
    }
    let total: f64 = coarse.iter().flatten().map(|c| c * c).sum();
    let taps = coarse
        .iter()
        .map(|c| causal_length(c, TAIL_ENERGY * total / patches as f64))
        .max()
        .unwrap_or(1)
        .max(1);
    if taps > MAX_TAPS {
        return Err(format!(
            "its FIR needs {taps} taps at {rate_hz} Hz; at most {MAX_TAPS}"
        ));
    }
    let kept: f64 = coarse.iter().flat_map(|c| &c[..taps]).map(|c| c * c).sum();
    let error = if total > 0.0 {
        ((total - kept).max(0.0) / total).sqrt()
    } else {
        0.0
    };
    let mut fine = vec![vec![0.0; (taps + 2) * PHASES]; patches];
    for phase in 0..PHASES {
        let shift = phase as f64 / (PHASES as f64 * n as f64);
        for (g, out) in spectra.iter().zip(&mut fine) {
            hermitian(g, shift, &mut buf);
            ifft.process(&mut buf);
            for m in 0..taps + 2 {
                out[m * PHASES + phase] = buf[m].re / n as f64;
            }
        }
    }
    let reversed = coarse
        .iter()
        .map(|c| c[..taps].iter().rev().copied().collect())
        .collect();
    Ok(Fir {
        rate_hz,
        taps,
        fine,
        reversed,
        error,
    })
}

/// The mean group delay of patch `j` over the table, s (0 for one frequency or an advance).
fn group_delay(t: &Table, j: usize) -> f64 {
    let f = &t.frequencies_hz;
    if f.len() < 2 {
        return 0.0;
    }
    let phase: f64 = t
        .values
        .windows(2)
        .map(|w| short_step(w[0][j], w[1][j]))
        .sum();
    (-phase / (2.0 * PI * (f[f.len() - 1] - f[0]))).max(0.0)
}

/// The phase step from `a` to `b` taken the short way round.
fn short_step(a: Complex64, b: Complex64) -> f64 {
    let s = b.arg() - a.arg();
    s - 2.0 * PI * (s / (2.0 * PI)).round()
}

/// `G(f_k) = i w ATV(f_k) W(f_k)` at `f_k = k rate / n`, `k = 0 ..= n/2`. Outside the table
/// the magnitude and the phase continue linearly with the slopes of its edge intervals (the
/// magnitude not below 0): no kink at its ends, which would leave a slowly decaying kernel.
fn kernel_spectrum(t: &Table, j: usize, rate: f64, n: usize) -> Vec<Complex64> {
    let (lo, hi) = t.range();
    let f = &t.frequencies_hz;
    let last = f.len() - 1;
    // (magnitude slope, phase slope) of the interval from `a` to `b`.
    let slopes = |a: usize, b: usize| {
        if a == b {
            return (0.0, 0.0);
        }
        let (za, zb) = (t.values[a][j], t.values[b][j]);
        let df = f[b] - f[a];
        ((zb.norm() - za.norm()) / df, short_step(za, zb) / df)
    };
    let edge = |k: usize, (dm, dp): (f64, f64), fk: f64| {
        let z = t.values[k][j];
        let d = fk - f[k];
        Complex64::from_polar((z.norm() + dm * d).max(0.0), z.arg() + dp * d)
    };
    let (low, high) = (slopes(0, last.min(1)), slopes(last.saturating_sub(1), last));
    (0..=n / 2)
        .map(|k| {
            let fk = k as f64 * rate / n as f64;
            let h = if fk < lo {
                edge(0, low, fk)
            } else if fk > hi {
                edge(last, high, fk)
            } else {
                t.at(j, fk).expect("inside the table")
            };
            Complex64::new(0.0, 2.0 * PI * fk) * h * taper(fk / hi)
        })
        .collect()
}

/// The band edge at `x` times the top frequency: a step from 1 to 0 at `TAPER_CENTRE` smoothed
/// by a Gaussian of standard deviation `TAPER_SIGMA`, `erfc((x - x_c) / (sqrt 2 sigma)) / 2`.
/// In time that is a sinc under a Gaussian envelope `e^(-2 (pi sigma f_top t)^2)`, the
/// tightest a band edge can be: the kernel dies out within a short time on both sides of its
/// delay, and its causal truncation drops little. Within 1e-9 of 1 at the top frequency and of
/// 0 at the Nyquist frequency (6 sigma on either side).
fn taper(x: f64) -> f64 {
    0.5 * erfc((x - TAPER_CENTRE) / (std::f64::consts::SQRT_2 * TAPER_SIGMA))
}

/// The complementary error function to 1.2e-7 relative (Chebyshev fit, Numerical Recipes
/// `erfcc`); smooth, which is what the taper needs.
fn erfc(z: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.5 * z.abs());
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if z >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// The full spectrum of the real kernel `g(t + shift n / rate)` from its non-negative
/// frequencies `g` (`n/2 + 1` values): each bin times `e^(2 pi i k shift)` with `k` signed,
/// the negative ones conjugate.
fn hermitian(g: &[Complex64], shift: f64, out: &mut [Complex64]) {
    let n = out.len();
    out.fill(Complex64::new(0.0, 0.0));
    for (k, gk) in g.iter().enumerate() {
        let z = gk * Complex64::from_polar(1.0, 2.0 * PI * k as f64 * shift);
        if k == 0 || k == n / 2 {
            out[k] = Complex64::new(z.re, 0.0);
        } else {
            out[k] = z;
            out[n - k] = z.conj();
        }
    }
}

/// The fewest leading taps of the periodic kernel `c` (its second half is before t = 0) whose
/// causal rest holds at most `tail` energy.
fn causal_length(c: &[f64], tail: f64) -> usize {
    let half = c.len() / 2;
    let mut rest = 0.0;
    for m in (0..half).rev() {
        rest += c[m] * c[m];
        if rest > tail {
            return m + 1;
        }
    }
    1
}

/// The transfer-vector receivers of a transient: one FIR per table on a common grid, the
/// patches' displacement history, and the levels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AtvReceivers {
    names: Vec<String>,
    firs: Vec<Fir>,
    /// Common grid step, s, and the history length (the longest FIR's taps).
    dt: f64,
    len: usize,
    /// The levels' fast weighting factor per sample and the steady window in samples.
    fast_factor: f64,
    window: u64,
    /// Per patch a history of `2 len` values: each sample is written at `head` and
    /// `head + len`, so the latest `len` are the slice `head + 1 ..= head + len`.
    history: Vec<Vec<f64>>,
    head: usize,
    t0: f64,
    written: u64,
    /// The current segment's start: time and per patch (x, v, a).
    seg_t: f64,
    seg: Vec<[f64; 3]>,
    /// The kinematics at the step end being processed.
    next: Vec<[f64; 3]>,
    period_last: f64,
    clock: PeriodClock,
    levels: Vec<Level>,
    /// The newest sample's pressure per receiver.
    pressure: Vec<f64>,
}

impl AtvReceivers {
    /// The receivers of the loaded tables `tables` over `patches` patches.
    pub fn new(tables: &[(&str, &Table)], patches: usize) -> Result<AtvReceivers, String> {
        if tables.is_empty() {
            return Ok(AtvReceivers::default());
        }
        let top = tables.iter().map(|(_, t)| t.range().1).fold(0.0, f64::max);
        let rate = RATE_PER_TOP * top;
        let firs = tables
            .iter()
            .map(|(name, t)| design(t, rate).map_err(|e| format!("transfer vectors `{name}`: {e}")))
            .collect::<Result<Vec<_>, _>>()?;
        let len = firs.iter().map(|f| f.taps).max().unwrap_or(1);
        let receivers = firs.len();
        Ok(AtvReceivers {
            names: tables.iter().map(|(n, _)| n.to_string()).collect(),
            firs,
            dt: 1.0 / rate,
            fast_factor: 1.0 - (-(1.0 / rate) / TAU_FAST).exp(),
            window: (STEADY_WINDOW / (1.0 / rate)).round() as u64,
            len,
            history: vec![vec![0.0; 2 * len]; patches],
            seg: vec![[0.0; 3]; patches],
            next: vec![[0.0; 3]; patches],
            levels: vec![Level::default(); receivers],
            pressure: vec![0.0; receivers],
            ..AtvReceivers::default()
        })
    }

    pub fn receivers(&self) -> usize {
        self.firs.len()
    }

    pub fn fir_error(&self, k: usize) -> f64 {
        self.firs[k].error
    }

    /// Receiver `k`'s name and FIR.
    pub fn fir(&self, k: usize) -> (&str, &Fir) {
        (&self.names[k], &self.firs[k])
    }

    /// The grid's sampling rate, Hz (0 without receivers).
    pub fn rate_hz(&self) -> f64 {
        self.firs.first().map_or(0.0, |f| f.rate_hz)
    }

    fn stage(&mut self, patches: Option<&Patches>, y: &[f64], a: &[f64]) {
        if let Some(p) = patches {
            p.kinematics(y, a, &mut self.next);
        }
    }

    /// Restart at `t` from the state `y` with accelerations `a`: the history is the start's
    /// displacement.
    pub fn restart(
        &mut self,
        t: f64,
        patches: Option<&Patches>,
        y: &[f64],
        a: &[f64],
        period: f64,
    ) {
        if self.firs.is_empty() {
            return;
        }
        self.stage(patches, y, a);
        for (h, x) in self.history.iter_mut().zip(&self.next) {
            h.fill(x[0]);
        }
        self.seg.copy_from_slice(&self.next);
        (self.t0, self.seg_t, self.period_last) = (t, t, period);
        self.head = 0;
        self.written = 1;
        self.clock = PeriodClock::new(period);
        self.levels.fill(Level::default());
        self.convolve();
    }

    /// The accelerations jump at the current time (an impact).
    pub fn jump(&mut self, patches: Option<&Patches>, y: &[f64], a: &[f64]) {
        if self.firs.is_empty() {
            return;
        }
        self.stage(patches, y, a);
        self.seg.copy_from_slice(&self.next);
    }

    /// Process the step from the last step end to `t1` with the state `y` and accelerations
    /// `a` there, the first mesh's phase in periods `period1`. Allocates nothing.
    pub fn advance(
        &mut self,
        t1: f64,
        patches: Option<&Patches>,
        y: &[f64],
        a: &[f64],
        period1: f64,
    ) {
        if self.firs.is_empty() {
            return;
        }
        self.stage(patches, y, a);
        let (t0, p0) = (self.seg_t, self.period_last);
        let h = t1 - t0;
        let (ff, window) = (self.fast_factor, self.window);
        loop {
            let tk = self.t0 + self.written as f64 * self.dt;
            if tk > t1 {
                break;
            }
            let u = if h > 0.0 {
                ((tk - t0) / h).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let w = hermite5(u, h);
            self.head = (self.head + 1) % self.len;
            for ((hist, s0), s1) in self.history.iter_mut().zip(&self.seg).zip(&self.next) {
                let x = w[0] * s0[0]
                    + w[1] * s0[1]
                    + w[2] * s0[2]
                    + w[3] * s1[0]
                    + w[4] * s1[1]
                    + w[5] * s1[2];
                hist[self.head] = x;
                hist[self.head + self.len] = x;
            }
            self.written += 1;
            self.convolve();
            let new_period = self.clock.tick(p0 + u * (period1 - p0));
            for (l, p) in self.levels.iter_mut().zip(&self.pressure) {
                l.add(p * p, ff, new_period, window);
            }
        }
        self.seg.copy_from_slice(&self.next);
        self.seg_t = t1;
        self.period_last = period1;
    }

    /// Each receiver's pressure at the newest sample.
    fn convolve(&mut self) {
        for (fir, p) in self.firs.iter().zip(&mut self.pressure) {
            let from = self.head + 1 + self.len - fir.taps;
            *p = fir
                .reversed
                .iter()
                .zip(&self.history)
                .map(|(c, h)| dot(c, &h[from..from + fir.taps]))
                .sum();
        }
    }

    /// Pressure at receiver `k` at time `t` (the current time, at or after the newest sample).
    pub fn pressure(&self, k: usize, t: f64) -> f64 {
        let fir = &self.firs[k];
        // The first sample is written at the start (`restart`); before it there is no sound.
        let newest = self.t0 + (self.written.max(1) - 1) as f64 * self.dt;
        let d = ((t - newest) / self.dt).clamp(0.0, 1.0) * PHASES as f64;
        if d == 0.0 {
            return self.pressure[k];
        }
        let (i0, w) = fraction(d);
        let mut p = 0.0;
        for (fine, hist) in fir.fine.iter().zip(&self.history) {
            for m in 0..fir.taps {
                p += shifted_tap(fine, m, i0, &w) * hist[self.head + self.len - m];
            }
        }
        p
    }

    pub fn spl_fast(&self, k: usize) -> f64 {
        self.levels[k].fast_db()
    }

    pub fn spl_steady(&self, k: usize) -> f64 {
        self.levels[k].steady_db()
    }

    pub fn write(&self, w: &mut Writer) {
        if self.firs.is_empty() {
            return;
        }
        for h in &self.history {
            w.f64s(h);
        }
        w.u64(self.head as u64);
        w.f64(self.t0);
        w.u64(self.written);
        w.f64(self.seg_t);
        for s in &self.seg {
            w.f64s(s);
        }
        w.f64(self.period_last);
        w.f64(self.clock.next_period);
        for l in &self.levels {
            l.write(w);
        }
        w.f64s(&self.pressure);
    }

    pub fn read(&mut self, rd: &mut Reader<'_>) -> Result<(), String> {
        if self.firs.is_empty() {
            return Ok(());
        }
        for h in &mut self.history {
            rd.f64s_into(h, "transfer-vector history")?;
        }
        self.head = rd.u64()? as usize;
        self.t0 = rd.f64()?;
        self.written = rd.u64()?;
        self.seg_t = rd.f64()?;
        for s in &mut self.seg {
            rd.f64s_into(s, "transfer-vector segment")?;
        }
        self.period_last = rd.f64()?;
        self.clock.next_period = rd.f64()?;
        for l in &mut self.levels {
            l.read(rd)?;
        }
        rd.f64s_into(&mut self.pressure, "transfer-vector pressures")?;
        Ok(())
    }

    /// The invariants of a restored state at time `t`.
    pub fn check_restored(&self, t: f64) -> Result<(), String> {
        if self.firs.is_empty() {
            return Ok(());
        }
        let finite = self.history.iter().flatten().all(|v| v.is_finite())
            && self.seg.iter().flatten().all(|v| v.is_finite())
            && self.pressure.iter().all(|v| v.is_finite())
            && self.levels.iter().all(Level::is_valid)
            && self.t0.is_finite()
            && self.period_last.is_finite();
        if !finite {
            return Err("a transfer-vector receiver's value is not finite".into());
        }
        let newest = self.t0 + (self.written.max(1) - 1) as f64 * self.dt;
        let on_grid = self.written >= 1 && newest <= t && newest + self.dt > t;
        if self.head >= self.len || self.seg_t != t || !on_grid {
            return Err(format!(
                "the transfer-vector history ({} samples since {} s) does not end at the state's time {t} s",
                self.written, self.t0
            ));
        }
        Ok(())
    }
}

/// The fine-grid point below `d` (in fine steps) and the cubic Lagrange weights of the four
/// points around it.
fn fraction(d: f64) -> (usize, [f64; 4]) {
    let (i0, s) = (d.floor() as usize, d - d.floor());
    let w = [
        -s * (s - 1.0) * (s - 2.0) / 6.0,
        (s + 1.0) * (s - 1.0) * (s - 2.0) / 2.0,
        -(s + 1.0) * s * (s - 2.0) / 2.0,
        (s + 1.0) * s * (s - 1.0) / 6.0,
    ];
    (i0, w)
}

/// Tap `m` of the kernel shifted by `i0` fine steps and the fraction of `w`; the kernel before
/// t = 0 is dropped (causal).
#[inline]
fn shifted_tap(fine: &[f64], m: usize, i0: usize, w: &[f64; 4]) -> f64 {
    let i = m * PHASES + i0;
    let before = if i == 0 { 0.0 } else { fine[i - 1] };
    w[0] * before + w[1] * fine[i] + w[2] * fine[i + 1] + w[3] * fine[i + 2]
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Weights of the quintic Hermite interpolant at fraction `u` of a step `h` on
/// `(x0, v0, a0, x1, v1, a1)`.
#[inline]
fn hermite5(u: f64, h: f64) -> [f64; 6] {
    let (u2, u3) = (u * u, u * u * u);
    let (u4, u5) = (u3 * u, u3 * u2);
    [
        1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5,
        h * (u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5),
        h * h * 0.5 * (u2 - 3.0 * u3 + 3.0 * u4 - u5),
        10.0 * u3 - 15.0 * u4 + 6.0 * u5,
        h * (-4.0 * u3 + 7.0 * u4 - 3.0 * u5),
        h * h * 0.5 * (u3 - 2.0 * u4 + u5),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite5_reproduces_quintics() {
        let x = |t: f64| {
            0.3 - 1.2 * t + 0.7 * t * t + 2.0 * t.powi(3) - 1.5 * t.powi(4) + 0.9 * t.powi(5)
        };
        let v = |t: f64| -1.2 + 1.4 * t + 6.0 * t * t - 6.0 * t.powi(3) + 4.5 * t.powi(4);
        let a = |t: f64| 1.4 + 12.0 * t - 18.0 * t * t + 18.0 * t.powi(3);
        let (t0, h) = (0.4, 0.7);
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            let w = hermite5(u, h);
            let y = w[0] * x(t0)
                + w[1] * v(t0)
                + w[2] * a(t0)
                + w[3] * x(t0 + h)
                + w[4] * v(t0 + h)
                + w[5] * a(t0 + h);
            assert!(
                (y - x(t0 + u * h)).abs() < 1e-13,
                "u {u}: {y} vs {}",
                x(t0 + u * h)
            );
        }
    }

    /// A delayed compact radiator's vector `i w C e^(-i w tau)`: the kernel per unit
    /// displacement is `-C w^2 e^(-i w tau)` band-limited, i.e. `C` times the second derivative
    /// of the taper's pulse centred at `tau`; its response to a sine inside the band is
    /// `-C w^2 sin(w (t - tau))` to the truncation.
    #[test]
    fn a_delayed_compact_vector_filters_a_sine_to_its_delayed_second_derivative() {
        let (c, tau) = (0.0154, 1.0 / 343.0);
        let f: Vec<f64> = (0..=400).map(|k| 10.0 + 10.0 * k as f64).collect();
        let values = f
            .iter()
            .map(|&f| {
                let w = 2.0 * PI * f;
                vec![Complex64::new(0.0, w * c) * Complex64::from_polar(1.0, -w * tau)]
            })
            .collect();
        let table = Table {
            frequencies_hz: f,
            values,
        };
        let fir = design(&table, RATE_PER_TOP * 4010.0).unwrap();
        assert!(fir.error < 3e-7, "dropped {}", fir.error);
        let dt = 1.0 / fir.rate_hz;
        let w = 2.0 * PI * 1234.5;
        let x = |t: f64| (w * t).sin();
        let exact = |t: f64| -c * w * w * (w * (t - tau)).sin();
        // On the grid, and between samples by the fine kernel.
        let mut worst: f64 = 0.0;
        for n in [3000usize, 3001, 3333] {
            for frac in [0.0, 0.25, 0.61] {
                let t = (n as f64 + frac) * dt;
                let (i0, wt) = fraction(frac * PHASES as f64);
                let p: f64 = (0..fir.taps)
                    .map(|m| shifted_tap(&fir.fine[0], m, i0, &wt) * x((n - m) as f64 * dt))
                    .sum();
                worst = worst.max((p - exact(t)).abs() / (c * w * w));
            }
        }
        assert!(worst < 1e-6, "relative error {worst}");
    }
}
