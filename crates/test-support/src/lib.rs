//! Helpers shared by the integration tests of the GearboxNVH crates: the FMU's C API loaded
//! from the cdylib cargo built for the test run ([`fmi`]), a counting global allocator
//! ([`alloc`]) a runner for the command-line binary with scratch directories ([`cli`]) and the
//! benchmark with a computed superelement housing ([`housing`]).
#![allow(unsafe_code)]

pub mod alloc;
pub mod cli;
pub mod fmi;
pub mod housing;
