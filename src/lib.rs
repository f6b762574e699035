//! GearboxNVH: gearbox vibration and noise physics for NVH engineers.
//!
//! Layers: [`model`] (the physics definition, no FFI), [`excitation`] (mesh excitation from
//! Fourier series, LTCA/measurement descriptors and streamed inputs), [`analysis`] (linear analyses),
//! [`benchmark`] (the seed paper's acceptance table), [`fmi`] (the FMI 2.0 Co-Simulation boundary,
//! the only module with `unsafe`).
#![deny(unsafe_code)]

pub mod analysis;
pub mod benchmark;
pub mod excitation;
pub mod fmi;
pub mod linalg;
pub mod model;
pub mod transient;
