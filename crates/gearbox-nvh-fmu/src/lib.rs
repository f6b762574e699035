//! The FMI 2.0 Co-Simulation boundary of GearboxNVH: the variable table, the generated
//! modelDescription, the safe instance with its state machine, and the exported C API (`ffi`,
//! the only module of the crate that contains `unsafe`). Built as the FMU's shared library.
#![deny(unsafe_code)]

pub mod description;
pub mod ffi;
pub mod instance;
pub mod state;
pub mod uri;
pub mod variables;

pub use description::model_description;
pub use instance::Instance;
pub use variables::VariableTable;
