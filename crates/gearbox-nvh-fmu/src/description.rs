//! `modelDescription.xml` of a gearbox model: its data (header, capabilities, the unit table,
//! log categories, default experiment, the variable table) for the generic writer of `fmi2-cs`,
//! and the GUID derived from it.
//!
//! The GUID is the SHA-256 of the complete description written with an empty GUID, formatted as
//! a UUID: any change of the interface (names, value references, types, units, start values,
//! capabilities) changes it, and the same model always gives the same GUID. No generation date
//! is written, so the file is reproducible and can be checked in and compared by a test.

use crate::variables::{VariableTable, INTEGER_TYPES};
use fmi2_cs::description::{
    used_integer_types, used_units, BaseUnit, CoSimulation, DefaultExperiment, Header,
    ModelDescription, RealType, UnitDefinition,
};
use fmi2_cs::LogCategory;
use gearbox_nvh::model::Model;
use sha2::{Digest, Sha256};

/// Log categories declared in the modelDescription (in the order of [`LogCategory::ALL`]), with
/// their descriptions.
pub const LOG_CATEGORIES: [(&str, &str); 7] = [
    (
        LogCategory::Events.name(),
        "contact events (mesh flank changes) found during a communication step",
    ),
    (
        LogCategory::StatusWarning.name(),
        "messages of calls that return fmi2Warning",
    ),
    (
        LogCategory::StatusDiscard.name(),
        "messages of calls that return fmi2Discard (solver failure in fmi2DoStep)",
    ),
    (
        LogCategory::StatusError.name(),
        "messages of calls that return fmi2Error (always reported)",
    ),
    (
        LogCategory::StatusFatal.name(),
        "messages of calls that return fmi2Fatal (always reported)",
    ),
    (
        LogCategory::Calls.name(),
        "every call of the FMI API with its arguments",
    ),
    (LogCategory::All.name(), "all of the above"),
];

/// Default experiment: long enough for the benchmark's slowest mode (415 Hz, 2 % damping, time
/// constant 19 ms) to settle; the output step resolves the 1150 Hz mesh frequency.
pub const DEFAULT_START: f64 = 0.0;
pub const DEFAULT_STOP: f64 = 0.2;
pub const DEFAULT_STEP: f64 = 1e-5;

/// Largest order of `fmi2GetRealOutputDerivatives` implemented.
pub const MAX_OUTPUT_DERIVATIVE_ORDER: i32 = 1;

/// The GUID of a model's FMU.
pub fn guid(model: &Model, table: &VariableTable) -> String {
    let body = write(model, table, "");
    let digest = Sha256::digest(body.as_bytes());
    let h: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    )
}

/// The complete modelDescription.xml of a model.
pub fn model_description(model: &Model) -> String {
    let table = VariableTable::new(model);
    let g = guid(model, &table);
    write(model, &table, &g)
}

pub use fmi2_cs::description::real_str;

/// (quantity / type name, SI base-unit exponents kg m s A K mol cd rad, factor) of a unit.
fn unit_info(unit: &str) -> Option<(&'static str, [i32; 8], f64)> {
    let k = |kg, m, s, rad| [kg, m, s, 0, 0, 0, 0, rad];
    Some(match unit {
        "m" => ("Length", k(0, 1, 0, 0), 1.0),
        "m/s" => ("Velocity", k(0, 1, -1, 0), 1.0),
        "m/s2" => ("Acceleration", k(0, 1, -2, 0), 1.0),
        "N" => ("Force", k(1, 1, -2, 0), 1.0),
        "N/m" => ("TranslationalStiffness", k(1, 0, -2, 0), 1.0),
        "N.s/m" => ("TranslationalDamping", k(1, 0, -1, 0), 1.0),
        "kg" => ("Mass", k(1, 0, 0, 0), 1.0),
        "kg.m2" => ("MomentOfInertia", k(1, 2, 0, 0), 1.0),
        "N.m/rad" => ("RotationalStiffness", k(1, 2, -2, -1), 1.0),
        "1/s" => ("InverseTime", k(0, 0, -1, 0), 1.0),
        "Hz" => ("Frequency", k(0, 0, -1, 0), 1.0),
        "1/s2" => ("InverseTimeSquared", k(0, 0, -2, 0), 1.0),
        "N.m.s/rad" => ("RotationalDamping", k(1, 2, -1, -1), 1.0),
        "s" => ("Time", k(0, 0, 1, 0), 1.0),
        "rad" => ("Angle", k(0, 0, 0, 1), 1.0),
        "rpm" => (
            "RotationalSpeed",
            k(0, 0, -1, 1),
            std::f64::consts::PI / 30.0,
        ),
        "Pa" => ("Pressure", k(1, -1, -2, 0), 1.0),
        "J" => ("Energy", k(1, 2, -2, 0), 1.0),
        "W" => ("Power", k(1, 2, -3, 0), 1.0),
        "kg/m3" => ("Density", k(1, -3, 0, 0), 1.0),
        "m2" => ("Area", k(0, 2, 0, 0), 1.0),
        "1" => ("Ratio", k(0, 0, 0, 0), 1.0),
        "dB" => ("SoundPressureLevel", k(0, 0, 0, 0), 1.0),
        _ => return None,
    })
}

/// Type name of a Real variable's declaredType.
fn real_type_name(unit: &str) -> String {
    match unit_info(unit) {
        Some((q, _, _)) => q.to_string(),
        None => format!(
            "Unit_{}",
            unit.replace(|c: char| !c.is_ascii_alphanumeric(), "_")
        ),
    }
}

/// The model's declarations as data for the generic writer.
fn write(model: &Model, table: &VariableTable, guid: &str) -> String {
    let spec = model.spec();
    let description = if spec.description.is_empty() {
        format!("GearboxNVH model {}", spec.name)
    } else {
        spec.description.clone()
    };
    let tool = format!("GearboxNVH {}", env!("CARGO_PKG_VERSION"));
    // Units and types actually used, in first-use order; a dimensionless unit is written by
    // name only.
    let units = used_units(&table.vars);
    let unit_defs = units
        .iter()
        .map(|u| UnitDefinition {
            name: u,
            base: unit_info(u)
                .filter(|(_, exps, _)| exps.iter().any(|&e| e != 0))
                .map(|(_, exponents, factor)| BaseUnit { exponents, factor }),
        })
        .collect();
    let real_types = units
        .iter()
        .map(|u| RealType {
            name: real_type_name(u),
            quantity: unit_info(u).map_or("", |i| i.0),
            unit: u,
        })
        .collect();
    ModelDescription {
        header: Header {
            model_name: &spec.name,
            description: &description,
            author: "GearboxNVH",
            version: env!("CARGO_PKG_VERSION"),
            license: env!("CARGO_PKG_LICENSE"),
            generation_tool: &tool,
            variable_naming_convention: "structured",
        },
        co_simulation: CoSimulation {
            model_identifier: &spec.name,
            needs_execution_tool: false,
            can_handle_variable_communication_step_size: true,
            can_interpolate_inputs: true,
            max_output_derivative_order: MAX_OUTPUT_DERIVATIVE_ORDER,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
        },
        units: unit_defs,
        real_types,
        integer_types: used_integer_types(&INTEGER_TYPES, &table.vars),
        log_categories: &LOG_CATEGORIES,
        default_experiment: Some(DefaultExperiment {
            start_time: DEFAULT_START,
            stop_time: DEFAULT_STOP,
            tolerance: gearbox_nvh::transient::SolverOptions::default().rtol,
            step_size: DEFAULT_STEP,
        }),
        variables: &table.vars,
    }
    .write(guid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guid_is_stable_and_interface_dependent() {
        let m = Model::benchmark();
        let t = VariableTable::new(&m);
        let g1 = guid(&m, &t);
        assert_eq!(g1, guid(&m, &t));
        assert_eq!(g1.len(), 38);
        let m2 = m.with_parameter("hsg_k4", 1.6e8).unwrap();
        assert_ne!(g1, guid(&m2, &VariableTable::new(&m2)));
    }

    #[test]
    fn real_format_round_trips() {
        for v in [
            0.0,
            1.0,
            3.0e8,
            2.864e-6,
            84.97,
            1e-14,
            -0.5,
            std::f64::consts::PI / 30.0,
        ] {
            assert_eq!(
                real_str(v).parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{v}"
            );
        }
    }
}
