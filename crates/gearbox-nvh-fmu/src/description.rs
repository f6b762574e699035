//! `modelDescription.xml`, generated from the model and the variable table (quick-xml), and the
//! GUID derived from it.
//!
//! The GUID is the SHA-256 of the complete description written with an empty GUID, formatted as
//! a UUID: any change of the interface (names, value references, types, units, start values,
//! capabilities) changes it, and the same model always gives the same GUID. No generation date
//! is written, so the file is reproducible and can be checked in and compared by a test.

use crate::variables::{Causality, VarType, VariableTable, INTEGER_TYPES};
use fmi2_cs::LogCategory;
use gearbox_nvh::model::Model;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;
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

/// Format a Real so that it reads back bit-identically (Rust's shortest round-trip form).
pub fn real_str(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-3..1e6).contains(&a) {
        format!("{v:?}")
    } else {
        format!("{v:e}")
    }
}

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
        "s" => ("Time", k(0, 0, 1, 0), 1.0),
        "rad" => ("Angle", k(0, 0, 0, 1), 1.0),
        "rpm" => (
            "RotationalSpeed",
            k(0, 0, -1, 1),
            std::f64::consts::PI / 30.0,
        ),
        "Pa" => ("Pressure", k(1, -1, -2, 0), 1.0),
        "J" => ("Energy", k(1, 2, -2, 0), 1.0),
        "kg/m3" => ("Density", k(1, -3, 0, 0), 1.0),
        "m2" => ("Area", k(0, 2, 0, 0), 1.0),
        "1" => ("Ratio", k(0, 0, 0, 0), 1.0),
        "dB" => ("SoundPressureLevel", k(0, 0, 0, 0), 1.0),
        _ => return None,
    })
}

const BASE_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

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

struct Xml {
    w: Writer<Vec<u8>>,
}

impl Xml {
    fn start(&mut self, name: &str, attrs: &[(&str, &str)]) {
        let mut e = BytesStart::new(name);
        for (k, v) in attrs {
            e.push_attribute((*k, *v));
        }
        self.event(Event::Start(e));
    }
    fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) {
        let mut e = BytesStart::new(name);
        for (k, v) in attrs {
            e.push_attribute((*k, *v));
        }
        self.event(Event::Empty(e));
    }
    fn end(&mut self, name: &str) {
        self.event(Event::End(BytesEnd::new(name)));
    }
    fn event(&mut self, e: Event) {
        // Writing into a Vec<u8> cannot fail.
        let _ = self.w.write_event(e);
    }
}

fn write(model: &Model, table: &VariableTable, guid: &str) -> String {
    let spec = model.spec();
    let mut x = Xml {
        w: Writer::new_with_indent(Vec::new(), b' ', 2),
    };
    x.event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
    let description = if spec.description.is_empty() {
        format!("GearboxNVH model {}", spec.name)
    } else {
        spec.description.clone()
    };
    let tool = format!("GearboxNVH {}", env!("CARGO_PKG_VERSION"));
    x.start(
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0"),
            ("modelName", &spec.name),
            ("guid", guid),
            ("description", &description),
            ("author", "GearboxNVH"),
            ("version", env!("CARGO_PKG_VERSION")),
            ("license", env!("CARGO_PKG_LICENSE")),
            ("generationTool", &tool),
            ("variableNamingConvention", "structured"),
            ("numberOfEventIndicators", "0"),
        ],
    );
    let order = MAX_OUTPUT_DERIVATIVE_ORDER.to_string();
    x.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", &spec.name),
            ("needsExecutionTool", "false"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canInterpolateInputs", "true"),
            ("maxOutputDerivativeOrder", &order),
            ("canRunAsynchronuously", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", "false"),
        ],
    );

    // Units and types actually used, in first-use order.
    let mut units: Vec<&'static str> = Vec::new();
    for v in &table.vars {
        if v.ty == VarType::Real && !units.contains(&v.unit) {
            units.push(v.unit);
        }
    }
    x.start("UnitDefinitions", &[]);
    for u in &units {
        match unit_info(u) {
            Some((_, exps, factor)) if exps.iter().any(|&e| e != 0) => {
                x.start("Unit", &[("name", u)]);
                let strs: Vec<(String, String)> = BASE_NAMES
                    .iter()
                    .zip(exps)
                    .filter(|(_, e)| *e != 0)
                    .map(|(n, e)| (n.to_string(), e.to_string()))
                    .collect();
                let mut attrs: Vec<(&str, &str)> =
                    strs.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
                let f = real_str(factor);
                if factor != 1.0 {
                    attrs.push(("factor", &f));
                }
                x.empty("BaseUnit", &attrs);
                x.end("Unit");
            }
            _ => x.empty("Unit", &[("name", u)]),
        }
    }
    x.end("UnitDefinitions");

    x.start("TypeDefinitions", &[]);
    let mut types: Vec<String> = Vec::new();
    for u in &units {
        let name = real_type_name(u);
        if types.contains(&name) {
            continue;
        }
        x.start("SimpleType", &[("name", &name)]);
        let q = unit_info(u).map(|i| i.0).unwrap_or("");
        if q.is_empty() {
            x.empty("Real", &[("unit", u)]);
        } else {
            x.empty("Real", &[("quantity", q), ("unit", u)]);
        }
        x.end("SimpleType");
        types.push(name);
    }
    for t in INTEGER_TYPES {
        if !table.vars.iter().any(|v| v.declared_type == Some(t)) {
            continue;
        }
        x.start(
            "SimpleType",
            &[("name", t.name), ("description", t.description)],
        );
        let min = t.min.to_string();
        match t.max.map(|m| m.to_string()) {
            Some(m) => x.empty("Integer", &[("min", &min), ("max", &m)]),
            None => x.empty("Integer", &[("min", &min)]),
        }
        x.end("SimpleType");
    }
    x.end("TypeDefinitions");

    x.start("LogCategories", &[]);
    for (name, d) in LOG_CATEGORIES {
        x.empty("Category", &[("name", name), ("description", d)]);
    }
    x.end("LogCategories");

    let (a, b, c, d) = (
        real_str(DEFAULT_START),
        real_str(DEFAULT_STOP),
        real_str(gearbox_nvh::transient::SolverOptions::default().rtol),
        real_str(DEFAULT_STEP),
    );
    x.empty(
        "DefaultExperiment",
        &[
            ("startTime", &a),
            ("stopTime", &b),
            ("tolerance", &c),
            ("stepSize", &d),
        ],
    );

    x.start("ModelVariables", &[]);
    for v in &table.vars {
        let vr = v.vr.to_string();
        let mut attrs: Vec<(&str, &str)> = vec![
            ("name", &v.name),
            ("valueReference", &vr),
            ("description", &v.description),
            ("causality", v.causality.as_str()),
            ("variability", v.variability.as_str()),
        ];
        if let Some(i) = v.initial {
            attrs.push(("initial", i.as_str()));
        }
        x.start("ScalarVariable", &attrs);
        let start = v.start.map(|s| match v.ty {
            VarType::Real => real_str(s),
            VarType::Integer => (s as i64).to_string(),
            VarType::String | VarType::Boolean => String::new(),
        });
        match v.ty {
            VarType::Real => {
                let t = real_type_name(v.unit);
                let mut a: Vec<(&str, &str)> = vec![("declaredType", &t), ("unit", v.unit)];
                if let Some(s) = &start {
                    a.push(("start", s));
                }
                x.empty("Real", &a);
            }
            VarType::Integer => {
                let mut a: Vec<(&str, &str)> = Vec::new();
                if let Some(t) = v.declared_type {
                    a.push(("declaredType", t.name));
                }
                if let Some(s) = &start {
                    a.push(("start", s));
                }
                x.empty("Integer", &a);
            }
            VarType::String => {
                let s = v.start_string.as_deref().unwrap_or("");
                x.empty("String", &[("start", s)]);
            }
            VarType::Boolean => {
                let s = v.start.map(|s| if s != 0.0 { "true" } else { "false" });
                x.empty(
                    "Boolean",
                    &s.map(|s| vec![("start", s)]).unwrap_or_default(),
                );
            }
        }
        x.end("ScalarVariable");
    }
    x.end("ModelVariables");

    // ModelStructure: indices are 1-based positions in ModelVariables (= value references).
    // Outputs: every output. InitialUnknowns (FMI 2.0 section 3.3.1 for Co-Simulation): outputs
    // with initial="approx" or "calculated" and calculated parameters; we have only the
    // former, so every output. Dependencies are not declared (= may depend on all knowns).
    x.start("ModelStructure", &[]);
    let outputs: Vec<String> = table
        .vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr.to_string())
        .collect();
    x.start("Outputs", &[]);
    for i in &outputs {
        x.empty("Unknown", &[("index", i)]);
    }
    x.end("Outputs");
    x.start("InitialUnknowns", &[]);
    for i in &outputs {
        x.empty("Unknown", &[("index", i)]);
    }
    x.end("InitialUnknowns");
    x.end("ModelStructure");
    x.end("fmiModelDescription");
    let mut s = String::from_utf8(x.w.into_inner()).unwrap_or_default();
    s.push('\n');
    s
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
