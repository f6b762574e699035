//! Levels as engineers report them (`analysis::levels`): the A-weighting against the values
//! IEC 61672-1 tabulates, the band edges of IEC 61260-1, and pure tones through the band
//! analysis of a sampled signal against their closed-form levels.

use gearbox_nvh::analysis::levels::{
    a_weighting_db, bands, levels_of_lines, octave_ratio, signal_lines, Fraction,
};
use std::f64::consts::PI;

/// IEC 61672-1:2013 table 3: the A-weighting at the nominal one-third-octave frequencies
/// 10 Hz to 20 kHz (computed at the exact base-10 frequencies and rounded to 0.1 dB).
const IEC_61672_A: [(f64, f64); 34] = [
    (10.0, -70.4),
    (12.5, -63.4),
    (16.0, -56.7),
    (20.0, -50.5),
    (25.0, -44.7),
    (31.5, -39.4),
    (40.0, -34.6),
    (50.0, -30.2),
    (63.0, -26.2),
    (80.0, -22.5),
    (100.0, -19.1),
    (125.0, -16.1),
    (160.0, -13.4),
    (200.0, -10.9),
    (250.0, -8.6),
    (315.0, -6.6),
    (400.0, -4.8),
    (500.0, -3.2),
    (630.0, -1.9),
    (800.0, -0.8),
    (1000.0, 0.0),
    (1250.0, 0.6),
    (1600.0, 1.0),
    (2000.0, 1.2),
    (2500.0, 1.3),
    (3150.0, 1.2),
    (4000.0, 1.0),
    (5000.0, 0.5),
    (6300.0, -0.1),
    (8000.0, -1.1),
    (10000.0, -2.5),
    (12500.0, -4.3),
    (16000.0, -6.6),
    (20000.0, -9.3),
];

#[test]
fn the_a_weighting_is_iec_61672s() {
    let third = bands(Fraction::Third);
    assert_eq!(third.len(), IEC_61672_A.len());
    for (b, (nominal, table)) in third.iter().zip(IEC_61672_A) {
        assert_eq!(b.nominal_hz, nominal);
        let a = a_weighting_db(b.exact_hz);
        // The table is rounded to 0.1 dB.
        assert!(
            (a - table).abs() <= 0.05 + 1e-9,
            "{nominal} Hz: {a:.3} dB vs {table}"
        );
    }
    assert_eq!(a_weighting_db(1000.0), 0.0);
}

#[test]
fn band_edges_are_iec_61260s() {
    // Base-10 octave ratio and the 1 kHz bands: f_m G^(-+1/(2b)).
    assert!((octave_ratio() - 1.995_262_315).abs() < 1e-9);
    let at = |f: Fraction, nominal: f64| {
        *bands(f)
            .iter()
            .find(|b| b.nominal_hz == nominal)
            .expect("a band")
    };
    let third = at(Fraction::Third, 1000.0);
    assert!(
        (third.lower_hz - 891.250_938).abs() < 1e-5
            && (third.upper_hz - 1_122.018_454).abs() < 1e-5
    );
    let octave = at(Fraction::Octave, 1000.0);
    assert!(
        (octave.lower_hz - 707.945_784).abs() < 1e-5
            && (octave.upper_hz - 1_412.537_545).abs() < 1e-5
    );
    // The base-10 third octave ten bands below 1 kHz is exactly 100 Hz.
    let hundred = at(Fraction::Third, 100.0);
    assert!((hundred.exact_hz - 100.0).abs() < 1e-9);
    assert!((hundred.lower_hz - 89.125_094).abs() < 1e-5);
    // Adjacent bands share their edges.
    for w in bands(Fraction::Third).windows(2) {
        assert!((w[0].upper_hz / w[1].lower_hz - 1.0).abs() < 1e-12);
    }
}

/// `sum a_i sin(2 pi f_i t)` sampled at `fs` for `seconds`.
fn tones(parts: &[(f64, f64)], fs: f64, seconds: f64) -> Vec<f64> {
    let n = (fs * seconds) as usize;
    (0..n)
        .map(|k| {
            let t = k as f64 / fs;
            parts
                .iter()
                .map(|(a, f)| a * (2.0 * PI * f * t).sin())
                .sum()
        })
        .collect()
}

fn db(p2: f64) -> f64 {
    10.0 * (p2 / 4e-10).log10()
}

#[test]
fn pure_tones_have_their_closed_form_band_and_overall_levels() {
    // 1 Pa at 1 kHz and 0.1 Pa at 125.7 Hz (off the DFT's lines), 0.5 s at 51.2 kHz.
    let (fs, seconds) = (51_200.0, 0.5);
    let p = tones(&[(1.0, 1000.0), (0.1, 125.7)], fs, seconds);
    let lines = signal_lines(&p, 1.0 / fs);
    for fraction in [Fraction::Third, Fraction::Octave] {
        let l = levels_of_lines(&lines, fraction);
        let (p2_1k, p2_125) = (0.5, 0.005);
        let band = |nominal: f64| {
            l.bands
                .iter()
                .find(|b| b.nominal_hz == nominal)
                .unwrap()
                .level_db()
        };
        // 90.97 dB and 70.97 dB: the tones' mean squares.
        assert!((band(1000.0) - db(p2_1k)).abs() < 1e-3, "{}", band(1000.0));
        assert!((band(125.0) - db(p2_125)).abs() < 1e-2, "{}", band(125.0));
        assert!((l.overall_z_db() - db(p2_1k + p2_125)).abs() < 1e-3);
        let a = p2_1k * 10f64.powf(a_weighting_db(1000.0) / 10.0)
            + p2_125 * 10f64.powf(a_weighting_db(125.7) / 10.0);
        assert!(
            (l.overall_a_db() - db(a)).abs() < 1e-3,
            "{} vs {}",
            l.overall_a_db(),
            db(a)
        );
        // The other bands hold only the window's leakage: 60 dB below.
        for b in l
            .bands
            .iter()
            .filter(|b| ![1000.0, 125.0].contains(&b.nominal_hz))
        {
            assert!(
                b.p2 < 1e-6 * p2_125,
                "{} Hz band: {}",
                b.nominal_hz,
                b.level_db()
            );
        }
    }
    // A static offset is no sound.
    let offset: Vec<f64> = p.iter().map(|x| x + 1e3).collect();
    let l = levels_of_lines(&signal_lines(&offset, 1.0 / fs), Fraction::Third);
    assert!((l.overall_z_db() - db(0.505)).abs() < 1e-3);
}
