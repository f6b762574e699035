//! Generic FMI 2.0 Co-Simulation plumbing, independent of any model: the state machine
//! ([`state`]), status codes and errors ([`status`]), logging categories ([`logging`]), typed
//! variable attributes with the standard's legal-combination check ([`variable`]) and the
//! registry of FMU states handed out to a master ([`registry`]) and the modelDescription
//! writer ([`description`]).
//!
//! The C boundary is [`ffi`], the only module with `unsafe`: pointer conversions, the
//! master's logger, and [`export_fmi2!`], which emits every `#[no_mangle]` function of an FMU
//! for its [`Slave`] type.
#![deny(unsafe_code)]

pub mod description;
pub mod ffi;
pub mod logging;
pub mod registry;
pub mod slave;
pub mod state;
pub mod status;
pub mod variable;

pub use logging::{Categories, LogCategory, LogSink};
pub use registry::StateRegistry;
pub use slave::{run, Logger, Slave};
pub use state::{Call, State};
pub use status::{discard, error, FmiError, FmiResult, Status};
pub use variable::{
    check_attributes, check_table, refuse_output, resolve, Causality, Initial, IntegerType,
    ScalarVariable, VarType, Variability,
};
