//! Helpers shared by the integration tests of the GearboxNVH crates: the FMU's C API loaded
//! from the cdylib cargo built for the test run ([`fmi`]).
#![allow(unsafe_code)]

pub mod fmi;
