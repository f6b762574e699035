//! Regenerates the SYNTHETIC sample descriptor `examples/data/spur_23x67_synthetic.{json,csv}`
//! from the analytic spur-gear model of `gearbox_nvh::excitation::spur` (the benchmark's 23/67
//! pair, module 3 mm, 20 deg, face width 58 mm, 12 um long tip relief), at 2.5, 5, 10 and 20 kN.
//!
//!     cargo run --release --example make_spur_descriptor [OUT_DIR]

use gearbox_nvh::excitation::spur::{sample_descriptor, to_csv, SpurPair};
use gearbox_nvh::excitation::Descriptor;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("examples/data"), PathBuf::from);
    std::fs::create_dir_all(&dir)?;
    let file = sample_descriptor();
    let json = serde_json::to_string_pretty(&file)? + "\n";
    let csv = to_csv(&file);
    // Refuse to write what the loader would refuse.
    let d = Descriptor::from_json(&json, "generated json")?;
    gearbox_nvh::excitation::csv::from_csv(&csv, "generated csv")?;
    std::fs::write(dir.join("spur_23x67_synthetic.json"), json)?;
    std::fs::write(dir.join("spur_23x67_synthetic.csv"), csv)?;
    let pair = SpurPair::benchmark_23x67();
    println!(
        "contact ratio {:.4}, ISO mean mesh stiffness {:.4e} N/m",
        pair.contact_ratio(),
        pair.mesh_stiffness_per_width() * pair.face_width
    );
    for l in &d.levels {
        let (lo, hi) =
            l.te.iter()
                .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
        let k = l.stiffness.iter().sum::<f64>() / l.stiffness.len() as f64;
        println!(
            "{:6.0} N: unloaded TE peak-to-peak {:.3} um, mean mesh stiffness {k:.4e} N/m",
            l.load,
            (hi - lo) * 1e6
        );
    }
    println!("written to {}", dir.display());
    Ok(())
}
