//! Generic assembly of FMI 2.0 CS FMUs for the engine: parameter values of any type set
//! through the setter of the variable's type, the same-name wiring rule, feedthrough from the
//! ModelStructure, instantiation for a run. Nothing here knows what the FMUs model.

use crate::{Fmu, ImportError, Slave};
use fmi2_description::{Causality, Initial, ModelDescription, ValueKind};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Why a value, a parameter or a variable reference cannot be used on an FMU: each message is
/// a whole line for the user, naming the variable and the rule.
#[derive(Debug, thiserror::Error)]
pub enum WiringError {
    #[error("{model} has no variable '{name}'")]
    NoVariable { model: String, name: String },
    #[error("'{name}' of {model} is not a parameter (causality {causality:?})")]
    NotAParameter {
        name: String,
        model: String,
        causality: Causality,
    },
    #[error("'{name}' has no type the master knows")]
    UnknownType { name: String },
    #[error("'{name}' is {expected}")]
    WrongType {
        name: String,
        expected: &'static str,
    },
    #[error("'{name}' is {expected}, and {value} is outside the 32-bit range")]
    OutOfRange {
        name: String,
        expected: &'static str,
        value: i64,
    },
    #[error("'{name}' is {causality:?} with initial {initial:?}: it cannot be given a value")]
    NotSettable {
        name: String,
        causality: Causality,
        initial: Option<Initial>,
    },
    #[error("'{name}' is {expected}; '{text}' is not one")]
    NotParsed {
        name: String,
        expected: &'static str,
        text: String,
    },
    /// `items`: each item as `name (value)`.
    #[error("'{name}' is an Enumeration of {}; '{text}' is none of them", items.join(", "))]
    NoSuchItem {
        name: String,
        items: Vec<String>,
        text: String,
    },
    #[error("{context}: no component '{component}' (this run has {names:?})")]
    NoComponent {
        context: String,
        component: String,
        names: Vec<String>,
    },
    #[error("{context} = \"{qualified}\": expected \"component:variable\"")]
    NotQualified { context: String, qualified: String },
    #[error("{context} = \"{qualified}\": {model} has no {causality:?} '{variable}'")]
    NoSuchVariable {
        context: String,
        qualified: String,
        model: String,
        causality: Causality,
        variable: String,
    },
    #[error("{context} = \"{qualified}\": '{variable}' has no type the master knows")]
    UntypedVariable {
        context: String,
        qualified: String,
        variable: String,
    },
    /// A parameter (`parameters.<component>.<name>`) that cannot be set.
    #[error("{key}: {reason}")]
    Parameter {
        key: String,
        reason: Box<WiringError>,
    },
    /// A parameter's value that is not one of its variable's type.
    #[error("{key} = {value}: {reason}")]
    ParameterValue {
        key: String,
        value: ParameterValue,
        reason: Box<WiringError>,
    },
    /// The FMU refused a call (a set, an instantiation).
    #[error("{0}")]
    Fmu(#[from] ImportError),
}

/// A parameter value from a scenario file or an SSP parameter binding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParameterValue {
    Boolean(bool),
    Integer(i64),
    Real(f64),
    /// A String, or an Enumeration's item by name
    String(String),
}

impl std::fmt::Display for ParameterValue {
    /// As it is written in a scenario file.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParameterValue::Boolean(b) => write!(f, "{b}"),
            ParameterValue::Integer(i) => write!(f, "{i}"),
            ParameterValue::Real(x) => write!(f, "{x:?}"),
            ParameterValue::String(s) => write!(f, "{s:?}"),
        }
    }
}

/// Sets each value on the variable of its name, through the setter of the variable's declared
/// type, after checking that the variable is a parameter and the value of its type; errors
/// name `parameters.<component>.<name>`.
pub fn set_parameters(
    fmu: &Fmu,
    slave: &mut Slave,
    component: &str,
    values: &BTreeMap<String, ParameterValue>,
) -> Result<(), WiringError> {
    for (name, value) in values {
        let key = || format!("parameters.{component}.{name}");
        let of_key = |reason: WiringError| WiringError::Parameter {
            key: key(),
            reason: Box::new(reason),
        };
        let variable = fmu.description.variable_by_name(name).ok_or_else(|| {
            of_key(WiringError::NoVariable {
                model: fmu.model_name().to_string(),
                name: name.clone(),
            })
        })?;
        if variable.causality != Causality::Parameter {
            return Err(of_key(WiringError::NotAParameter {
                name: name.clone(),
                model: fmu.model_name().to_string(),
                causality: variable.causality,
            }));
        }
        let typed = typed_value(&fmu.description, name, value).map_err(|reason| {
            WiringError::ParameterValue {
                key: key(),
                value: value.clone(),
                reason: Box::new(reason),
            }
        })?;
        set_value(slave, variable.value_reference, &typed).map_err(of_key)?;
    }
    Ok(())
}

/// A scenario's value as a value of the variable's declared type: a Real from a number (an
/// integer is exact), an Integer from an integer in range, an Enumeration from an item's value
/// or name, a Boolean from true or false, a String from a string.
pub fn typed_value(
    md: &ModelDescription,
    name: &str,
    value: &ParameterValue,
) -> Result<cosim::Value, WiringError> {
    let v = variable(md, name)?;
    let is_enumeration = v.enumeration.is_some();
    let expected = match v.kind() {
        Some(ValueKind::Real) => "a Real (a number)",
        Some(ValueKind::Integer) if is_enumeration => "an Enumeration (an item's value or name)",
        Some(ValueKind::Integer) => "an Integer (a whole number, no decimal point)",
        Some(ValueKind::Boolean) => "a Boolean (true or false)",
        Some(ValueKind::String) => "a String (in quotes)",
        None => return Err(unknown_type(name)),
    };
    let wrong = || WiringError::WrongType {
        name: name.to_string(),
        expected,
    };
    match (v.kind(), value) {
        (Some(ValueKind::Real), ParameterValue::Real(x)) if x.is_finite() => {
            Ok(cosim::Value::Real(*x))
        }
        (Some(ValueKind::Real), ParameterValue::Integer(i)) => Ok(cosim::Value::Real(*i as f64)),
        (Some(ValueKind::Integer), ParameterValue::Integer(i)) => i32::try_from(*i)
            .map(cosim::Value::Integer)
            .map_err(|_| WiringError::OutOfRange {
                name: name.to_string(),
                expected,
                value: *i,
            }),
        (Some(ValueKind::Integer), ParameterValue::String(item)) if is_enumeration => {
            parse_value(md, name, item)
        }
        (Some(ValueKind::Boolean), ParameterValue::Boolean(b)) => Ok(cosim::Value::Boolean(*b)),
        (Some(ValueKind::String), ParameterValue::String(text)) => {
            Ok(cosim::Value::String(text.clone()))
        }
        _ => Err(wrong()),
    }
}

/// One connection of the same-name rule: the input `name` of component `to` fed by the output
/// of the same name (and type) of component `from`.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub from: usize,
    pub to: usize,
    pub name: String,
}

/// The same-name rule, which scenario runs and the SSP export both wire by: each input of one
/// component fed by the output of the same name and type of the first other component that
/// has one. Inputs no other component feeds are left out.
pub fn same_name_links(descriptions: &[&ModelDescription]) -> Vec<Link> {
    let mut links = Vec::new();
    for (to, md) in descriptions.iter().enumerate() {
        for input in md
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Input)
        {
            let source = descriptions.iter().enumerate().position(|(from, other)| {
                from != to
                    && other.variable_by_name(&input.name).is_some_and(|v| {
                        v.causality == Causality::Output && v.kind() == input.kind()
                    })
            });
            if let Some(from) = source {
                links.push(Link {
                    from,
                    to,
                    name: input.name.clone(),
                });
            }
        }
    }
    links
}

/// Whether the output `name` depends directly on an input, as the ModelStructure declares
/// (no declaration, or no dependencies attribute, counts as yes).
pub fn feeds_through(fmu: &Fmu, name: &str) -> bool {
    let md = &fmu.description;
    let Some(index) = md.variables().iter().position(|v| v.name == name) else {
        return true;
    };
    let declared = md
        .model_structure
        .outputs
        .as_ref()
        .and_then(|o| o.unknowns.iter().find(|u| u.index == index + 1));
    match declared.and_then(|u| u.dependency_indices()) {
        Some(Ok(deps)) => deps.iter().any(|&d| {
            md.variables()
                .get(d.wrapping_sub(1))
                .is_some_and(|v| v.causality == Causality::Input)
        }),
        _ => true,
    }
}

pub fn component_index(
    names: &[&str],
    component: &str,
    context: &str,
) -> Result<usize, WiringError> {
    names
        .iter()
        .position(|n| *n == component)
        .ok_or_else(|| WiringError::NoComponent {
            context: context.to_string(),
            component: component.to_string(),
            names: names.iter().map(|n| n.to_string()).collect(),
        })
}

fn variable<'m>(
    md: &'m ModelDescription,
    name: &str,
) -> Result<&'m fmi2_description::ScalarVariable, WiringError> {
    md.variable_by_name(name)
        .ok_or_else(|| WiringError::NoVariable {
            model: md.model_name.clone(),
            name: name.to_string(),
        })
}

fn unknown_type(name: &str) -> WiringError {
    WiringError::UnknownType {
        name: name.to_string(),
    }
}

/// A value for variable `name` of `md` from its text (`--set name=text`), parsed by the
/// variable's declared type: a finite Real; an Integer; an Enumeration's item value or item
/// name; a Boolean as true/false/1/0; a String as it is. Only what may be given a value before
/// a run qualifies: parameters, inputs, and variables with initial = exact or approx.
pub fn parse_value(
    md: &ModelDescription,
    name: &str,
    text: &str,
) -> Result<cosim::Value, WiringError> {
    let v = variable(md, name)?;
    let settable = matches!(v.causality, Causality::Parameter | Causality::Input)
        || matches!(
            v.effective_initial(),
            Some(fmi2_description::Initial::Exact | fmi2_description::Initial::Approx)
        );
    if !settable {
        return Err(WiringError::NotSettable {
            name: name.to_string(),
            causality: v.causality,
            initial: v.effective_initial(),
        });
    }
    let text = text.trim();
    let kind = v.kind();
    let wrong = |expected: &'static str| WiringError::NotParsed {
        name: name.to_string(),
        expected,
        text: text.to_string(),
    };
    match kind {
        Some(ValueKind::Real) => text
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .map(cosim::Value::Real)
            .ok_or_else(|| wrong("a Real (a finite number)")),
        Some(ValueKind::Integer) => {
            if let Ok(i) = text.parse::<i32>() {
                return Ok(cosim::Value::Integer(i));
            }
            // an Enumeration's item by name
            let items = v.enumeration.as_ref().and_then(|e| {
                md.type_definitions
                    .iter()
                    .flat_map(|t| &t.simple_types)
                    .find(|t| t.name == e.declared_type)
                    .and_then(|t| t.enumeration.as_ref())
            });
            match items {
                Some(items) => items
                    .items
                    .iter()
                    .find(|i| i.name == text)
                    .map(|i| cosim::Value::Integer(i.value))
                    .ok_or_else(|| WiringError::NoSuchItem {
                        name: name.to_string(),
                        items: items
                            .items
                            .iter()
                            .map(|i| format!("{} ({})", i.name, i.value))
                            .collect(),
                        text: text.to_string(),
                    }),
                None => Err(wrong("an Integer")),
            }
        }
        Some(ValueKind::Boolean) => match text {
            "true" | "1" => Ok(cosim::Value::Boolean(true)),
            "false" | "0" => Ok(cosim::Value::Boolean(false)),
            _ => Err(wrong("a Boolean (true, false, 1 or 0)")),
        },
        Some(ValueKind::String) => Ok(cosim::Value::String(text.to_string())),
        None => Err(unknown_type(name)),
    }
}

/// Sets one value through the setter of its type.
pub fn set_value(
    slave: &mut Slave,
    value_reference: u32,
    value: &cosim::Value,
) -> Result<(), WiringError> {
    let vr = [value_reference];
    let result = match value {
        cosim::Value::Real(x) => slave.set_real(&vr, &[*x]),
        cosim::Value::Integer(i) => slave.set_integer(&vr, &[*i]),
        cosim::Value::Boolean(b) => slave.set_boolean(&vr, &[*b]),
        cosim::Value::String(s) => slave.set_string(&vr, std::slice::from_ref(s)),
    };
    result.map(drop).map_err(WiringError::Fmu)
}

/// The engine's type of a variable (an Enumeration travels as an Integer).
pub fn kind_of(kind: Option<ValueKind>) -> Option<cosim::Kind> {
    match kind? {
        ValueKind::Real => Some(cosim::Kind::Real),
        ValueKind::Integer => Some(cosim::Kind::Integer),
        ValueKind::Boolean => Some(cosim::Kind::Boolean),
        ValueKind::String => Some(cosim::Kind::String),
    }
}

/// `component:variable` of the given causality, as (component index, value reference, type).
pub fn variable_ref(
    fmus: &[&Fmu],
    names: &[&str],
    qualified: &str,
    causality: Causality,
    context: &str,
) -> Result<(usize, u32, cosim::Kind), WiringError> {
    let (component, variable) =
        qualified
            .split_once(':')
            .ok_or_else(|| WiringError::NotQualified {
                context: context.to_string(),
                qualified: qualified.to_string(),
            })?;
    let c = component_index(names, component, context)?;
    let v = fmus[c]
        .description
        .variable_by_name(variable)
        .filter(|v| v.causality == causality)
        .ok_or_else(|| WiringError::NoSuchVariable {
            context: context.to_string(),
            qualified: qualified.to_string(),
            model: fmus[c].model_name().to_string(),
            causality,
            variable: variable.to_string(),
        })?;
    let kind = kind_of(v.kind()).ok_or_else(|| WiringError::UntypedVariable {
        context: context.to_string(),
        qualified: qualified.to_string(),
        variable: variable.to_string(),
    })?;
    Ok((c, v.value_reference, kind))
}

/// Instantiates `fmu` as `name` with every log category on but the per-call trace, which
/// would cost more than the step itself.
pub fn instantiate_for_run(fmu: &Fmu, name: &str) -> Result<Slave, ImportError> {
    let mut slave = fmu.instantiate(name, true)?;
    let categories: Vec<String> = fmu
        .description
        .log_category_names()
        .into_iter()
        .filter(|c| c != "logCalls" && c != "logAll")
        .collect();
    if !categories.is_empty() {
        // all off, then the wanted ones on: right whether an FMU reads a list as "only
        // these" or as "these too"
        let names: Vec<&str> = categories.iter().map(String::as_str).collect();
        slave
            .set_debug_logging(false, &[])
            .and_then(|_| slave.set_debug_logging(true, &names))?;
    }
    Ok(slave)
}
