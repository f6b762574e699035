//! A generic `modelDescription.xml` writer (FMI 2.0 Co-Simulation): the header attributes, the
//! capability flags, unit and type definitions, log categories and the default experiment are
//! passed as data; the variables are [`ScalarVariable`] specs. Knows no model: the FMU supplies
//! everything it declares.

use crate::variable::{Causality, IntegerType, ScalarVariable, VarType};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

/// The attributes of `fmiModelDescription` (besides `fmiVersion` and `guid`).
#[derive(Debug, Clone)]
pub struct Header<'a> {
    pub model_name: &'a str,
    pub description: &'a str,
    pub author: &'a str,
    pub version: &'a str,
    pub license: &'a str,
    pub generation_tool: &'a str,
    pub variable_naming_convention: &'a str,
}

/// The attributes of the `CoSimulation` element.
#[derive(Debug, Clone)]
pub struct CoSimulation<'a> {
    pub model_identifier: &'a str,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: i32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// Names of the SI base units in the order of [`BaseUnit::exponents`].
pub const BASE_UNITS: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// A unit in SI base units: exponents of kg m s A K mol cd rad, and the factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    pub exponents: [i32; 8],
    pub factor: f64,
}

/// One `Unit` of the UnitDefinitions; `base: None` writes the name only.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitDefinition<'a> {
    pub name: &'a str,
    pub base: Option<BaseUnit>,
}

/// A Real `SimpleType` for a unit; an empty quantity is not written.
#[derive(Debug, Clone, PartialEq)]
pub struct RealType<'a> {
    pub name: String,
    pub quantity: &'a str,
    pub unit: &'a str,
}

/// The `DefaultExperiment`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub tolerance: f64,
    pub step_size: f64,
}

/// Everything a modelDescription declares.
///
/// Real variables take their `declaredType` from the first of `real_types` with their unit
/// (a type whose name was written before is not written twice); Integer variables from their
/// [`ScalarVariable::declared_type`].
pub struct ModelDescription<'a, B> {
    pub header: Header<'a>,
    pub co_simulation: CoSimulation<'a>,
    pub units: Vec<UnitDefinition<'a>>,
    pub real_types: Vec<RealType<'a>>,
    pub integer_types: Vec<&'a IntegerType>,
    /// (name, description) of each log category.
    pub log_categories: &'a [(&'a str, &'a str)],
    pub default_experiment: Option<DefaultExperiment>,
    pub variables: &'a [ScalarVariable<B>],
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

/// The units of the Real variables, in first-use order.
pub fn used_units<B>(vars: &[ScalarVariable<B>]) -> Vec<&'static str> {
    let mut units: Vec<&'static str> = Vec::new();
    for v in vars {
        if v.ty == VarType::Real && !units.contains(&v.unit) {
            units.push(v.unit);
        }
    }
    units
}

/// The Integer types some variable declares, in the order given.
pub fn used_integer_types<'a, B>(
    types: &[&'a IntegerType],
    vars: &[ScalarVariable<B>],
) -> Vec<&'a IntegerType> {
    types
        .iter()
        .copied()
        .filter(|t| vars.iter().any(|v| v.declared_type == Some(*t)))
        .collect()
}

fn flag(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

struct Xml {
    w: Writer<Vec<u8>>,
}

impl Xml {
    fn element(name: &str, attrs: &[(&str, &str)]) -> BytesStart<'static> {
        let mut e = BytesStart::new(name.to_string());
        for (k, v) in attrs {
            e.push_attribute((*k, *v));
        }
        e
    }
    fn start(&mut self, name: &str, attrs: &[(&str, &str)]) {
        self.event(Event::Start(Self::element(name, attrs)));
    }
    fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) {
        self.event(Event::Empty(Self::element(name, attrs)));
    }
    fn end(&mut self, name: &str) {
        self.event(Event::End(BytesEnd::new(name)));
    }
    fn event(&mut self, e: Event) {
        // Writing into a Vec<u8> cannot fail.
        let _ = self.w.write_event(e);
    }
}

impl<B> ModelDescription<'_, B> {
    /// The XML text with the given GUID (an FMU may derive its GUID from the text written with
    /// an empty one).
    pub fn write(&self, guid: &str) -> String {
        let mut x = Xml {
            w: Writer::new_with_indent(Vec::new(), b' ', 2),
        };
        x.event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
        let h = &self.header;
        x.start(
            "fmiModelDescription",
            &[
                ("fmiVersion", "2.0"),
                ("modelName", h.model_name),
                ("guid", guid),
                ("description", h.description),
                ("author", h.author),
                ("version", h.version),
                ("license", h.license),
                ("generationTool", h.generation_tool),
                ("variableNamingConvention", h.variable_naming_convention),
                ("numberOfEventIndicators", "0"),
            ],
        );
        self.write_co_simulation(&mut x);
        self.write_units(&mut x);
        self.write_types(&mut x);
        x.start("LogCategories", &[]);
        for (name, d) in self.log_categories {
            x.empty("Category", &[("name", name), ("description", d)]);
        }
        x.end("LogCategories");
        if let Some(e) = self.default_experiment {
            let (a, b, c, d) = (
                real_str(e.start_time),
                real_str(e.stop_time),
                real_str(e.tolerance),
                real_str(e.step_size),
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
        }
        self.write_variables(&mut x);
        self.write_structure(&mut x);
        x.end("fmiModelDescription");
        let mut s = String::from_utf8(x.w.into_inner()).unwrap_or_default();
        s.push('\n');
        s
    }

    fn write_co_simulation(&self, x: &mut Xml) {
        let c = &self.co_simulation;
        let order = c.max_output_derivative_order.to_string();
        x.empty(
            "CoSimulation",
            &[
                ("modelIdentifier", c.model_identifier),
                ("needsExecutionTool", flag(c.needs_execution_tool)),
                (
                    "canHandleVariableCommunicationStepSize",
                    flag(c.can_handle_variable_communication_step_size),
                ),
                ("canInterpolateInputs", flag(c.can_interpolate_inputs)),
                ("maxOutputDerivativeOrder", &order),
                ("canRunAsynchronuously", flag(c.can_run_asynchronuously)),
                (
                    "canBeInstantiatedOnlyOncePerProcess",
                    flag(c.can_be_instantiated_only_once_per_process),
                ),
                (
                    "canNotUseMemoryManagementFunctions",
                    flag(c.can_not_use_memory_management_functions),
                ),
                ("canGetAndSetFMUstate", flag(c.can_get_and_set_fmu_state)),
                ("canSerializeFMUstate", flag(c.can_serialize_fmu_state)),
                (
                    "providesDirectionalDerivative",
                    flag(c.provides_directional_derivative),
                ),
            ],
        );
    }

    fn write_units(&self, x: &mut Xml) {
        x.start("UnitDefinitions", &[]);
        for u in &self.units {
            let Some(base) = u.base else {
                x.empty("Unit", &[("name", u.name)]);
                continue;
            };
            x.start("Unit", &[("name", u.name)]);
            let strs: Vec<(&str, String)> = BASE_UNITS
                .iter()
                .zip(base.exponents)
                .filter(|(_, e)| *e != 0)
                .map(|(n, e)| (*n, e.to_string()))
                .collect();
            let mut attrs: Vec<(&str, &str)> = strs.iter().map(|(a, b)| (*a, b.as_str())).collect();
            let f = real_str(base.factor);
            if base.factor != 1.0 {
                attrs.push(("factor", &f));
            }
            x.empty("BaseUnit", &attrs);
            x.end("Unit");
        }
        x.end("UnitDefinitions");
    }

    fn write_types(&self, x: &mut Xml) {
        x.start("TypeDefinitions", &[]);
        let mut written: Vec<&str> = Vec::new();
        for t in &self.real_types {
            if written.contains(&t.name.as_str()) {
                continue;
            }
            x.start("SimpleType", &[("name", &t.name)]);
            if t.quantity.is_empty() {
                x.empty("Real", &[("unit", t.unit)]);
            } else {
                x.empty("Real", &[("quantity", t.quantity), ("unit", t.unit)]);
            }
            x.end("SimpleType");
            written.push(&t.name);
        }
        for t in &self.integer_types {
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
    }

    fn real_type(&self, unit: &str) -> &str {
        self.real_types
            .iter()
            .find(|t| t.unit == unit)
            .map_or("", |t| t.name.as_str())
    }

    fn write_variables(&self, x: &mut Xml) {
        x.start("ModelVariables", &[]);
        for v in self.variables {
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
            let mut a: Vec<(&str, &str)> = Vec::new();
            match v.ty {
                VarType::Real => {
                    a.push(("declaredType", self.real_type(v.unit)));
                    a.push(("unit", v.unit));
                    a.extend(start.as_deref().map(|s| ("start", s)));
                }
                VarType::Integer => {
                    a.extend(v.declared_type.map(|t| ("declaredType", t.name)));
                    a.extend(start.as_deref().map(|s| ("start", s)));
                }
                VarType::String => a.push(("start", v.start_string.as_deref().unwrap_or(""))),
                VarType::Boolean => {
                    let s = v.start.map(|s| if s != 0.0 { "true" } else { "false" });
                    a.extend(s.map(|s| ("start", s)));
                }
            }
            x.empty(v.ty.as_str(), &a);
            x.end("ScalarVariable");
        }
        x.end("ModelVariables");
    }

    /// ModelStructure: indices are 1-based positions in ModelVariables (= value references).
    /// Outputs: every output. InitialUnknowns (FMI 2.0 section 3.3.1 for Co-Simulation):
    /// outputs with initial="approx" or "calculated" and calculated parameters; the writer
    /// lists every output. Dependencies are not declared (= may depend on all knowns).
    fn write_structure(&self, x: &mut Xml) {
        x.start("ModelStructure", &[]);
        let outputs: Vec<String> = self
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.vr.to_string())
            .collect();
        for list in ["Outputs", "InitialUnknowns"] {
            x.start(list, &[]);
            for i in &outputs {
                x.empty("Unknown", &[("index", i)]);
            }
            x.end(list);
        }
        x.end("ModelStructure");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn var(vr: u32, name: &str, causality: Causality, start: Option<f64>) -> ScalarVariable<()> {
        ScalarVariable {
            description: format!("the {name}"),
            unit: "s",
            start,
            ..ScalarVariable::new(vr, name, VarType::Real, causality, ())
        }
    }

    #[test]
    fn writes_a_toy_description() {
        let vars = [
            var(1, "u", Causality::Input, Some(0.5)),
            var(2, "y", Causality::Output, None),
        ];
        let units = used_units(&vars);
        assert_eq!(units, ["s"]);
        let md = ModelDescription {
            header: Header {
                model_name: "Lag",
                description: "a first-order lag",
                author: "me",
                version: "1",
                license: "MIT",
                generation_tool: "test",
                variable_naming_convention: "flat",
            },
            co_simulation: CoSimulation {
                model_identifier: "Lag",
                needs_execution_tool: false,
                can_handle_variable_communication_step_size: true,
                can_interpolate_inputs: false,
                max_output_derivative_order: 0,
                can_run_asynchronuously: false,
                can_be_instantiated_only_once_per_process: false,
                can_not_use_memory_management_functions: true,
                can_get_and_set_fmu_state: false,
                can_serialize_fmu_state: false,
                provides_directional_derivative: false,
            },
            units: vec![UnitDefinition {
                name: "s",
                base: Some(BaseUnit {
                    exponents: [0, 0, 1, 0, 0, 0, 0, 0],
                    factor: 1.0,
                }),
            }],
            real_types: vec![
                RealType {
                    name: "Time".into(),
                    quantity: "Time",
                    unit: "s",
                },
                RealType {
                    name: "Time".into(),
                    quantity: "Time",
                    unit: "s",
                },
            ],
            integer_types: vec![],
            log_categories: &[("logAll", "everything")],
            default_experiment: Some(DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                tolerance: 1e-6,
                step_size: 0.01,
            }),
            variables: &vars,
        };
        let xml = md.write("{g}");
        for want in [
            r#"<fmiModelDescription fmiVersion="2.0" modelName="Lag" guid="{g}""#,
            r#"<CoSimulation modelIdentifier="Lag" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true""#,
            r#"<BaseUnit s="1"/>"#,
            r#"<Real quantity="Time" unit="s"/>"#,
            r#"<Category name="logAll" description="everything"/>"#,
            r#"<DefaultExperiment startTime="0.0" stopTime="1.0" tolerance="1e-6" stepSize="0.01"/>"#,
            r#"<ScalarVariable name="u" valueReference="1" description="the u" causality="input" variability="continuous">"#,
            r#"<Real declaredType="Time" unit="s" start="0.5"/>"#,
            r#"initial="calculated">"#,
            "<Outputs>\n      <Unknown index=\"2\"/>\n    </Outputs>",
        ] {
            assert!(xml.contains(want), "{want} not in\n{xml}");
        }
        assert_eq!(xml.matches("<SimpleType").count(), 1);
        assert!(xml.ends_with("</fmiModelDescription>\n"));
    }

    #[test]
    fn real_format_round_trips() {
        for v in [0.0, 1.0, 3.0e8, 2.864e-6, 84.97, 1e-14, -0.5] {
            assert_eq!(real_str(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
        }
    }
}
