//! Typed attributes of a scalar variable and the legal combinations of FMI 2.0 (section 2.2.7,
//! the table of causality, variability and initial).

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

    #[test]
    fn illegal_combinations() {
        let bad = |c, v, i, t, s| check_attributes(c, v, i, t, s).is_err();
        // parameters are fixed or tunable, with initial exact
        assert!(bad(
            C::Parameter,
            V::Continuous,
            Some(Initial::Exact),
            VarType::Real,
            true
        ));
        assert!(bad(
            C::Parameter,
            V::Fixed,
            Some(Initial::Calculated),
            VarType::Real,
            false
        ));
        // inputs have no initial attribute and need a start
        assert!(bad(
            C::Input,
            V::Continuous,
            Some(Initial::Exact),
            VarType::Real,
            true
        ));
        assert!(bad(C::Input, V::Continuous, None, VarType::Real, false));
        assert!(bad(C::Input, V::Fixed, None, VarType::Real, true));
        // continuous is Real only
        assert!(bad(
            C::Output,
            V::Continuous,
            Some(Initial::Calculated),
            VarType::Integer,
            false
        ));
        // calculated outputs have no start, exact ones need one
        assert!(bad(
            C::Output,
            V::Continuous,
            Some(Initial::Calculated),
            VarType::Real,
            true
        ));
        assert!(bad(
            C::Output,
            V::Discrete,
            Some(Initial::Exact),
            VarType::Integer,
            false
        ));
        assert!(bad(
            C::Output,
            V::Fixed,
            Some(Initial::Exact),
            VarType::Real,
            true
        ));
        assert!(bad(
            C::Parameter,
            V::Fixed,
            Some(Initial::Exact),
            VarType::Real,
            false
        ));
    }
}
