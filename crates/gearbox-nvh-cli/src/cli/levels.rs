//! `gearbox-nvh levels RUN.csv [--column ac_p] [--from T] [--bands third|octave] [--out CSV]`:
//! the octave or one-third-octave band levels (IEC 61260-1, base 10) and the overall dB(Z) and
//! dB(A) (IEC 61672-1), re 20 uPa, of a pressure column of a transient CSV (`simulate --out`,
//! or an FMU master's result with a `time` column). Read as a stream: only the two columns are
//! kept.

use clap::{Args, ValueEnum};
use gearbox_nvh::analysis::levels::{levels_of_lines, signal_lines, Fraction};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BandsArg {
    /// Whole octaves, 16 Hz to 16 kHz.
    Octave,
    /// One-third octaves, 10 Hz to 20 kHz.
    Third,
}

#[derive(Args)]
pub struct LevelsArgs {
    /// Transient CSV with a `time` column, s, and the pressure column, Pa.
    #[arg(value_name = "RUN.csv")]
    pub csv: PathBuf,
    /// The pressure column.
    #[arg(long, default_value = "ac_p")]
    pub column: String,
    /// Analyse from this time on, s (default: the second half of the run, past the start).
    #[arg(long, allow_negative_numbers = true)]
    pub from: Option<f64>,
    #[arg(long, value_enum, default_value = "third")]
    pub bands: BandsArg,
    /// CSV of the bands: nominal, exact, lower and upper frequency (Hz), level dB and dB(A).
    #[arg(long, value_name = "CSV")]
    pub out: Option<PathBuf>,
}

/// At most this many samples are analysed.
const MAX_SAMPLES: usize = 20_000_000;

pub fn run(a: &LevelsArgs) -> Result<(), String> {
    let (t, p) = read_columns(a)?;
    let from = a
        .from
        .unwrap_or_else(|| t[0] + 0.5 * (t[t.len() - 1] - t[0]));
    let start = t.partition_point(|&x| x < from);
    let (t, p) = (&t[start..], &p[start..]);
    if t.len() < 16 {
        return Err(format!(
            "{}: {} samples from {from} s on; at least 16 are needed",
            a.csv.display(),
            t.len()
        ));
    }
    let dt = uniform_step(t).map_err(|e| format!("{}: {e}", a.csv.display()))?;
    let fraction = match a.bands {
        BandsArg::Octave => Fraction::Octave,
        BandsArg::Third => Fraction::Third,
    };
    let lines = signal_lines(p, dt);
    let levels = levels_of_lines(&lines, fraction);
    let nyquist = 0.5 / dt;
    println!(
        "{}: {} from {:.6} s to {:.6} s ({} samples at {:.0} Hz, Hann window)",
        a.csv.display(),
        a.column,
        t[0],
        t[t.len() - 1],
        t.len(),
        1.0 / dt
    );
    println!(
        "overall: {:.2} dB(Z), {:.2} dB(A) re 20 µPa",
        levels.overall_z_db(),
        levels.overall_a_db()
    );
    let mut csv = String::from("nominal_hz,exact_hz,lower_hz,upper_hz,level_db,level_dba\n");
    for b in &levels.bands {
        let la = b.level_a_db();
        // Bands the sampling covers.
        if b.upper_hz > nyquist {
            continue;
        }
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            b.nominal_hz,
            b.exact_hz,
            b.lower_hz,
            b.upper_hz,
            b.level_db(),
            la
        );
        if b.p2 > 0.0 && b.level_db() > levels.overall_z_db() - 60.0 {
            println!(
                "  {:>7} Hz band: {:7.2} dB, {:7.2} dB(A)",
                b.nominal_hz,
                b.level_db(),
                la
            );
        }
    }
    if let Some(path) = &a.out {
        super::write_file(path, &csv)?;
    }
    Ok(())
}

/// The `time` and the pressure column, streamed.
fn read_columns(a: &LevelsArgs) -> Result<(Vec<f64>, Vec<f64>), String> {
    let name = a.csv.display();
    let mut reader = csv::Reader::from_path(&a.csv).map_err(|e| format!("{name}: {e}"))?;
    let header = reader
        .headers()
        .map_err(|e| format!("{name}: {e}"))?
        .clone();
    let find = |c: &str| {
        header.iter().position(|h| h.trim() == c).ok_or_else(|| {
            format!(
                "{name}: no column `{c}` (the header has {} columns: {}...)",
                header.len(),
                header.iter().take(8).collect::<Vec<_>>().join(",")
            )
        })
    };
    let (it, ip) = (find("time")?, find(&a.column)?);
    let (mut t, mut p) = (Vec::new(), Vec::new());
    for (k, record) in reader.records().enumerate() {
        let line = k + 2;
        let r = record.map_err(|e| format!("{name}: {e}"))?;
        let num = |i: usize, what: &str| -> Result<f64, String> {
            let cell = r.get(i).unwrap_or("").trim();
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!(
                    "{name}, line {line}: {what} `{cell}` is not a finite number"
                )),
            }
        };
        t.push(num(it, "time")?);
        p.push(num(ip, &a.column)?);
        if t.len() > MAX_SAMPLES {
            return Err(format!("{name}: more than {MAX_SAMPLES} samples"));
        }
    }
    if t.is_empty() {
        return Err(format!("{name}: no rows"));
    }
    Ok((t, p))
}

/// The sampling step of `t`, when uniform to 1e-6 of itself.
fn uniform_step(t: &[f64]) -> Result<f64, String> {
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if dt.is_nan() || dt <= 0.0 {
        return Err("the times do not increase".into());
    }
    for (k, w) in t.windows(2).enumerate() {
        if ((w[1] - w[0]) - dt).abs() > 1e-6 * dt {
            return Err(format!(
                "the time column is not uniformly sampled (step {} s after {} s, mean step {dt} s): band levels need a uniform grid",
                w[1] - w[0],
                t[k]
            ));
        }
    }
    Ok(dt)
}
