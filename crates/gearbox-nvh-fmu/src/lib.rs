//! The FMI 2.0 Co-Simulation boundary of GearboxNVH, the gearbox adapter of the generic
//! `fmi2-cs` plumbing (state machine, status, log categories, variable attributes, FMU-state
//! registry): the variable table, the generated
//! modelDescription, the safe instance with its state machine, and the exported C API (`ffi`,
//! the only module of the crate that contains `unsafe`). Built as the FMU's shared library.
#![deny(unsafe_code)]

pub mod description;
pub mod ffi;
pub mod instance;
pub mod uri;
pub mod variables;

pub use description::model_description;
/// The generic FMI 2.0 state machine (re-exported from `fmi2-cs`).
pub use fmi2_cs::state;
pub use instance::Instance;
pub use variables::VariableTable;
