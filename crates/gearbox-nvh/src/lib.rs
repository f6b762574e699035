//! GearboxNVH physics core: gearbox vibration and noise for NVH engineers, without FFI.
//!
//! Layers: [`model`] (the physics definition and its validation), [`drivetrain`] (shafts,
//! gears, bearings and planetary stages compiled into a model), [`excitation`] (mesh
//! excitation from Fourier series, LTCA/measurement descriptors and streamed inputs),
//! [`analysis`] (linear analyses at the operating point), [`transient`] (the nonlinear
//! time-domain model), [`ode`] (the integrators, apart from any gearbox model), [`signal`] (the input signal with FMI input
//! interpolation), [`benchmark`] (the seed paper's acceptance table).
//! The FMI boundary (`gearbox-nvh-fmu`) and the command-line tool (`gearbox-nvh-cli`) are
//! crates of their own that build on this one.
#![deny(unsafe_code)]

pub mod analysis;
pub mod benchmark;
pub mod codec;
pub mod drivetrain;
pub mod excitation;
pub mod files;
pub mod linalg;
pub mod model;
pub mod ode;
pub mod signal;
pub mod superelement;
pub mod transient;
