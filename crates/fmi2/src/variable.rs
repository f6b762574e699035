//! Typed attributes of a scalar variable and the legal combinations of FMI 2.0 (section 2.2.7,
//! the table of causality, variability and initial), scalar variables and their tables.

use crate::status::{error, FmiResult};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// Start value given, used as is (parameters).
    Exact,
    /// Start value given as a guess.
    Approx,
    /// No start value; computed in initialization mode (outputs).
    Calculated,
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

impl VarType {
    pub fn as_str(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

/// A named Integer type of the TypeDefinitions (an enumeration-like code or a counter), with its
/// range; variables of the type take `min`/`max` from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntegerType {
    pub name: &'static str,
    pub description: &'static str,
    pub min: i32,
    pub max: Option<i32>,
}

/// Check one variable's attributes against FMI 2.0 section 2.2.7: the combination of causality,
/// variability and initial, `continuous` only for Real, and a start value exactly where the
/// combination needs one. `initial: None` means the attribute is not written.
pub fn check_attributes(
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    ty: VarType,
    has_start: bool,
) -> Result<(), String> {
    use Causality as C;
    use Variability as V;
    if variability == V::Continuous && ty != VarType::Real {
        return Err(format!(
            "variability continuous is only allowed for Real, not {}",
            ty.as_str()
        ));
    }
    let combination = match (causality, variability) {
        (C::Parameter, V::Fixed | V::Tunable) => matches!(initial, None | Some(Initial::Exact)),
        (C::Input, V::Discrete | V::Continuous) => initial.is_none(),
        (C::Output, V::Discrete | V::Continuous) => true,
        _ => false,
    };
    if !combination {
        return Err(format!(
            "causality {} with variability {} and initial {} is not a legal combination",
            causality.as_str(),
            variability.as_str(),
            initial.map_or("(none)", Initial::as_str)
        ));
    }
    // Default of initial where it is not written: exact for parameters, none for inputs,
    // calculated for outputs.
    let needs_start = match (causality, initial) {
        (C::Input, _) => true,
        (_, Some(Initial::Calculated)) => false,
        (C::Output, None) => false,
        _ => true,
    };
    if needs_start != has_start {
        return Err(if needs_start {
            "a start value is required".to_string()
        } else {
            "a start value is not allowed with initial calculated".to_string()
        });
    }
    Ok(())
}

/// A scalar variable with its typed attributes; `B` is what the FMU binds it to (the model's
/// own business). Value references are the 1-based position in a table of them.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable<B> {
    pub vr: u32,
    pub name: String,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    /// `None`: the attribute is not written (inputs).
    pub initial: Option<Initial>,
    pub ty: VarType,
    pub unit: &'static str,
    /// Start value (parameters and inputs, Booleans as 0/1); outputs have none. String
    /// variables use `start_string`.
    pub start: Option<f64>,
    /// Start value of a String variable.
    pub start_string: Option<String>,
    /// Inclusive range of legal values.
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// A written value must be > 0.
    pub positive: bool,
    /// The declared Integer type (its range is `min`/`max`).
    pub declared_type: Option<&'static IntegerType>,
    pub binding: B,
}

impl<B> ScalarVariable<B> {
    /// A variable without description, unit, start value, range or declared type, with the
    /// `initial` the standard defaults to for outputs (calculated) written and none otherwise.
    pub fn new(vr: u32, name: &str, ty: VarType, causality: Causality, binding: B) -> Self {
        ScalarVariable {
            vr,
            name: name.into(),
            description: String::new(),
            causality,
            variability: Variability::Continuous,
            initial: (causality == Causality::Output).then_some(Initial::Calculated),
            ty,
            unit: "",
            start: None,
            start_string: None,
            min: None,
            max: None,
            positive: false,
            declared_type: None,
            binding,
        }
    }

    /// The legal-combination check ([`check_attributes`]) and a declared type whose range is
    /// the variable's.
    pub fn check(&self) -> Result<(), String> {
        let has_start = self.start.is_some() || self.start_string.is_some();
        check_attributes(
            self.causality,
            self.variability,
            self.initial,
            self.ty,
            has_start,
        )
        .map_err(|e| format!("{}: {e}", self.name))?;
        if let Some(t) = self.declared_type {
            let range = (Some(f64::from(t.min)), t.max.map(f64::from));
            if self.ty != VarType::Integer || (self.min, self.max) != range {
                return Err(format!(
                    "{}: range differs from its type {}",
                    self.name, t.name
                ));
            }
        }
        Ok(())
    }
}

/// Check a table: value references are positions, names are unique, every variable passes
/// [`ScalarVariable::check`].
pub fn check_table<B>(vars: &[ScalarVariable<B>]) -> Result<(), String> {
    for (i, v) in vars.iter().enumerate() {
        if v.vr as usize != i + 1 {
            return Err(format!(
                "{}: value reference {} is not its position",
                v.name, v.vr
            ));
        }
        v.check()?;
    }
    let mut names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    names.sort_unstable();
    match names.windows(2).find(|w| w[0] == w[1]) {
        Some(w) => Err(format!("{} is declared twice", w[0])),
        None => Ok(()),
    }
}

/// The variable of a value reference.
pub fn by_vr<B>(vars: &[ScalarVariable<B>], vr: u32) -> Option<&ScalarVariable<B>> {
    (vr as usize).checked_sub(1).and_then(|i| vars.get(i))
}

/// Value dispatch: the index of the variable `vr` names, if it has type `ty`.
pub fn resolve<B>(vars: &[ScalarVariable<B>], vr: u32, ty: VarType) -> FmiResult<usize> {
    let v = by_vr(vars, vr).ok_or_else(|| error(format!("unknown value reference {vr}")))?;
    if v.ty != ty {
        return Err(error(format!(
            "value reference {vr} ({}) is {}, not {}",
            v.name,
            v.ty.as_str(),
            ty.as_str()
        )));
    }
    Ok(vr as usize - 1)
}

/// Refuse a write to an output (outputs are computed by the FMU).
pub fn refuse_output<B>(v: &ScalarVariable<B>) -> FmiResult<()> {
    if v.causality == Causality::Output {
        return Err(error(format!(
            "{} (value reference {}) is an output and cannot be set",
            v.name, v.vr
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use Causality as C;
    use Variability as V;

    #[test]
    fn legal_combinations() {
        let ok = |c, v, i, t, s| check_attributes(c, v, i, t, s).is_ok();
        assert!(ok(
            C::Parameter,
            V::Fixed,
            Some(Initial::Exact),
            VarType::Real,
            true
        ));
        assert!(ok(C::Parameter, V::Tunable, None, VarType::Integer, true));
        assert!(ok(C::Input, V::Continuous, None, VarType::Real, true));
        assert!(ok(C::Input, V::Discrete, None, VarType::Integer, true));
        assert!(ok(
            C::Output,
            V::Continuous,
            Some(Initial::Calculated),
            VarType::Real,
            false
        ));
        assert!(ok(
            C::Output,
            V::Discrete,
            Some(Initial::Calculated),
            VarType::Integer,
            false
        ));
        assert!(ok(
            C::Output,
            V::Discrete,
            Some(Initial::Exact),
            VarType::Integer,
            true
        ));
    }

    fn var(name: &str, ty: VarType, t: Option<&'static IntegerType>) -> ScalarVariable<()> {
        ScalarVariable {
            vr: 1,
            name: name.into(),
            description: String::new(),
            causality: C::Parameter,
            variability: V::Fixed,
            initial: Some(Initial::Exact),
            ty,
            unit: "",
            start: Some(0.0),
            start_string: None,
            min: t.map(|t| f64::from(t.min)),
            max: t.and_then(|t| t.max.map(f64::from)),
            positive: false,
            declared_type: t,
            binding: (),
        }
    }

    const CODE: IntegerType = IntegerType {
        name: "Code",
        description: "",
        min: 0,
        max: Some(2),
    };

    #[test]
    fn tables_and_dispatch() {
        let mut a = var("a", VarType::Real, None);
        let mut b = var("b", VarType::Integer, Some(&CODE));
        b.vr = 2;
        check_table(&[a.clone(), b.clone()]).unwrap();
        assert_eq!(
            resolve(&[a.clone(), b.clone()], 2, VarType::Integer).unwrap(),
            1
        );
        let e = resolve(&[a.clone(), b.clone()], 2, VarType::Real).unwrap_err();
        assert!(
            e.message.contains("(b) is Integer, not Real"),
            "{}",
            e.message
        );
        assert!(resolve(&[a.clone()], 0, VarType::Real).is_err());
        assert!(by_vr(&[a.clone()], 2).is_none());
        // a name twice, a vr out of place, a range that is not its type's
        b.name = "a".into();
        assert!(check_table(&[a.clone(), b.clone()])
            .unwrap_err()
            .contains("declared twice"));
        b.name = "b".into();
        b.max = None;
        assert!(check_table(&[a.clone(), b.clone()])
            .unwrap_err()
            .contains("range"));
        a.vr = 3;
        assert!(check_table(&[a]).is_err());
    }

    #[test]
    fn illegal_combinations() {
        use Initial::{Calculated, Exact};
        use VarType::{Integer, Real};
        // (causality, variability, initial, type, has a start value): each one is refused.
        let illegal = [
            // parameters are fixed or tunable, with initial exact and a start
            (C::Parameter, V::Continuous, Some(Exact), Real, true),
            (C::Parameter, V::Fixed, Some(Calculated), Real, false),
            (C::Parameter, V::Fixed, Some(Exact), Real, false),
            // inputs have no initial attribute and need a start
            (C::Input, V::Continuous, Some(Exact), Real, true),
            (C::Input, V::Continuous, None, Real, false),
            (C::Input, V::Fixed, None, Real, true),
            // continuous is Real only
            (C::Output, V::Continuous, Some(Calculated), Integer, false),
            // calculated outputs have no start, exact ones need one
            (C::Output, V::Continuous, Some(Calculated), Real, true),
            (C::Output, V::Discrete, Some(Exact), Integer, false),
            (C::Output, V::Fixed, Some(Exact), Real, true),
        ];
        for (c, v, i, t, start) in illegal {
            assert!(
                check_attributes(c, v, i, t, start).is_err(),
                "{c:?} {v:?} {i:?} {t:?} start {start}"
            );
        }
    }
}
