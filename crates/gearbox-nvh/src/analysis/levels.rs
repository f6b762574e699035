//! Levels as NVH engineers report them: the A-weighting of IEC 61672-1, octave and one-third
//! octave bands of IEC 61260-1 (base-10 system), and the overall levels dB(Z) (unweighted) and
//! dB(A), all re 20 uPa, from tones (an order sweep's harmonic response) or from a sampled
//! pressure signal (a transient receiver's `ac_p`).
//!
//! Bands are ideal: a spectral line belongs to the band whose edges enclose it (the lower edge
//! inclusive). A signal's spectrum is its Hann-windowed DFT scaled so that the lines' mean
//! squares add up to the signal's (Parseval, the window's power restored): a tone's power lands
//! in the lines around it, in its band unless it lies within a few lines of an edge.

use super::acoustics::P_REF;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The A-weighting at `f_hz`, dB: IEC 61672-1's closed form with poles at 20.6, 107.7, 737.9 and
/// 12194 Hz, normalised to exactly 0 dB at 1 kHz (the standard's constant `A1000 = -2.000 dB` is
/// that normalisation rounded; its tabulated values round the exact one).
pub fn a_weighting_db(f_hz: f64) -> f64 {
    20.0 * (response_a(f_hz) / response_a(1000.0)).log10()
}

/// `R_A(f)` of IEC 61672-1.
fn response_a(f: f64) -> f64 {
    let f2 = f * f;
    let (p1, p2, p3, p4) = (
        20.598_997_f64,
        107.652_65_f64,
        737.862_23_f64,
        12_194.217_f64,
    );
    p4 * p4 * f2 * f2 / ((f2 + p1 * p1) * ((f2 + p2 * p2) * (f2 + p3 * p3)).sqrt() * (f2 + p4 * p4))
}

/// Band width: whole octaves or one-third octaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fraction {
    Octave,
    Third,
}

impl Fraction {
    /// Bands per octave `b`.
    fn per_octave(self) -> i32 {
        match self {
            Fraction::Octave => 1,
            Fraction::Third => 3,
        }
    }
}

/// The octave ratio of the base-10 system, `G = 10^(3/10)`.
pub fn octave_ratio() -> f64 {
    10f64.powf(0.3)
}

/// One band: its nominal and exact mid-band frequencies, edges, Hz, and the mean square
/// pressure in it, Pa^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    pub nominal_hz: f64,
    pub exact_hz: f64,
    pub lower_hz: f64,
    pub upper_hz: f64,
    pub p2: f64,
    /// The A-weighted mean square, its lines weighted at their own frequencies, Pa^2.
    pub p2_a: f64,
}

impl Band {
    /// The band's level, dB re 20 uPa (-inf when empty).
    pub fn level_db(&self) -> f64 {
        level_of(self.p2)
    }

    /// The band's A-weighted level, dB(A) re 20 uPa.
    pub fn level_a_db(&self) -> f64 {
        level_of(self.p2_a)
    }
}

/// The bands of `fraction` from 10 Hz (third octaves; 16 Hz octaves) to 20 kHz, empty: exact
/// mid-band frequencies `1000 G^(x/b)`, edges `f_m G^(-+1/(2b))` (IEC 61260-1, b odd), nominal
/// frequencies the preferred numbers of IEC 61260-1 (R10 series: 1, 1.25, 1.6, 2, 2.5, 3.15, 4,
/// 5, 6.3, 8).
pub fn bands(fraction: Fraction) -> Vec<Band> {
    let b = fraction.per_octave();
    let g = octave_ratio();
    // Third-octave index x: 10 Hz is x = -20, 1 kHz x = 0, 20 kHz x = 13; octaves every third
    // one from 16 Hz (x = -18) to 16 kHz (x = 12).
    let xs: Vec<i32> = match fraction {
        Fraction::Third => (-20..=13).collect(),
        Fraction::Octave => (-18..=12).step_by(3).collect(),
    };
    let half = g.powf(1.0 / (2.0 * f64::from(b)));
    xs.into_iter()
        .map(|x| {
            let exact = 1000.0 * g.powf(f64::from(x) / 3.0);
            Band {
                nominal_hz: nominal(x),
                exact_hz: exact,
                lower_hz: exact / half,
                upper_hz: exact * half,
                p2: 0.0,
                p2_a: 0.0,
            }
        })
        .collect()
}

/// The nominal frequency of the third-octave band `x` (exact `1000 * 10^(x/10)`).
fn nominal(x: i32) -> f64 {
    const R10: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];
    // 1000 Hz is decade 3, step 0.
    let (decade, step) = ((x + 30).div_euclid(10), (x + 30).rem_euclid(10));
    R10[step as usize] * 10f64.powi(decade)
}

/// Band levels and the overall levels of a set of spectral lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Levels {
    pub bands: Vec<Band>,
    /// Overall mean square, Pa^2, unweighted and A-weighted (line by line).
    pub p2_z: f64,
    pub p2_a: f64,
}

impl Levels {
    /// dB(Z) re 20 uPa.
    pub fn overall_z_db(&self) -> f64 {
        level_of(self.p2_z)
    }

    /// dB(A) re 20 uPa.
    pub fn overall_a_db(&self) -> f64 {
        level_of(self.p2_a)
    }
}

/// The levels of spectral lines `(frequency Hz, mean square Pa^2)` (a tone of peak amplitude
/// `p` has the mean square `p^2 / 2`). Lines at 0 Hz count in dB(Z) but in no band and not in
/// dB(A) (the weighting is 0 there).
pub fn levels_of_lines(lines: &[(f64, f64)], fraction: Fraction) -> Levels {
    let mut bands = bands(fraction);
    let (mut p2_z, mut p2_a) = (0.0, 0.0);
    for &(f, p2) in lines {
        p2_z += p2;
        let weighted = if f > 0.0 {
            p2 * 10f64.powf(a_weighting_db(f) / 10.0)
        } else {
            0.0
        };
        p2_a += weighted;
        if let Some(b) = bands
            .iter_mut()
            .find(|b| (b.lower_hz..b.upper_hz).contains(&f))
        {
            b.p2 += p2;
            b.p2_a += weighted;
        }
    }
    Levels { bands, p2_z, p2_a }
}

/// The spectral lines of the signal `p` sampled every `dt` s: Hann-windowed DFT, one-sided,
/// scaled so that the lines' mean squares sum to the windowed signal's mean square restored by
/// the window's power (for a stationary signal: its mean square). The mean is removed first
/// (a static pressure is no sound).
pub fn signal_lines(p: &[f64], dt: f64) -> Vec<(f64, f64)> {
    let n = p.len();
    if n < 2 || dt.is_nan() || dt <= 0.0 {
        return Vec::new();
    }
    let mean = p.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|k| 0.5 - 0.5 * (2.0 * PI * k as f64 / n as f64).cos())
        .collect();
    let power: f64 = w.iter().map(|x| x * x).sum::<f64>() / n as f64;
    let mut buf: Vec<Complex64> = p
        .iter()
        .zip(&w)
        .map(|(x, w)| Complex64::new((x - mean) * w, 0.0))
        .collect();
    rustfft::FftPlanner::new()
        .plan_fft_forward(n)
        .process(&mut buf);
    // Parseval: mean of x^2 = sum |X_k|^2 / n^2 over all k; one-sided doubles 0 < k < n/2.
    let scale = 1.0 / (n as f64 * n as f64 * power);
    (0..=n / 2)
        .map(|k| {
            let two_sided = if k == 0 || 2 * k == n { 1.0 } else { 2.0 };
            (
                k as f64 / (n as f64 * dt),
                two_sided * buf[k].norm_sqr() * scale,
            )
        })
        .collect()
}

fn level_of(p2: f64) -> f64 {
    10.0 * (p2 / (P_REF * P_REF)).log10()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_frequencies_are_the_preferred_numbers() {
        let third: Vec<f64> = bands(Fraction::Third)
            .iter()
            .map(|b| b.nominal_hz)
            .collect();
        assert_eq!(third.len(), 34);
        assert_eq!(&third[..4], &[10.0, 12.5, 16.0, 20.0]);
        assert_eq!(third[20], 1000.0);
        assert_eq!(third[33], 20000.0);
        let octave: Vec<f64> = bands(Fraction::Octave)
            .iter()
            .map(|b| b.nominal_hz)
            .collect();
        assert_eq!(
            octave,
            [16.0, 31.5, 63.0, 125.0, 250.0, 500.0, 1000.0, 2000.0, 4000.0, 8000.0, 16000.0]
        );
    }
}
