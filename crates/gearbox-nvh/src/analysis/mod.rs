//! Linear analyses of a model at its loaded operating point: modes, harmonic response (direct
//! and by modal superposition), the acoustic surrogate, order sweeps and variability.

pub mod acoustics;
pub mod atv;
pub mod campbell;
pub mod harmonic;
pub mod levels;
pub mod modes;
pub mod sidebands;
pub mod stats;
pub mod sweep;
pub mod variability;

/// Gear-mesh frequency in Hz of mesh order `order` for pinion speed `rpm` (seed eq. 1).
pub fn mesh_frequency(order: f64, pinion_teeth: u32, rpm: f64) -> f64 {
    order * f64::from(pinion_teeth) * rpm / 60.0
}
