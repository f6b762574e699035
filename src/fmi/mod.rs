//! The FMI 2.0 Co-Simulation boundary: the variable table, the modelDescription, the safe
//! instance with its state machine, and the exported C API (`ffi`, the only module of the crate
//! that contains `unsafe`).

pub mod crosscheck;
pub mod description;
pub mod ffi;
pub mod instance;
pub mod package;
pub mod state;
pub mod uri;
pub mod variables;

pub use description::model_description;
pub use instance::Instance;
pub use variables::VariableTable;
