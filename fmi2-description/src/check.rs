//! Consistency rules of FMI 2.0 (sections 2.2.7 and 2.2.8) that a hand-written
//! modelDescription can break. Our build scripts refuse to build an FMU whose XML breaks any
//! of them, so the published description and the compiled tables cannot disagree.

use crate::{Causality, Initial, ModelDescription, ScalarVariable, ValueKind, Variability};
use std::collections::{HashMap, HashSet};

/// Every problem found, as one sentence each; empty means consistent.
pub fn problems(md: &ModelDescription) -> Vec<String> {
    let mut out = Vec::new();
    if md.fmi_version != "2.0" {
        out.push(format!(
            "fmiVersion is '{}', expected '2.0'",
            md.fmi_version
        ));
    }
    match &md.co_simulation {
        None => out.push("no CoSimulation element".into()),
        Some(cs) => {
            let id = &cs.model_identifier;
            let valid = !id.is_empty()
                && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !id.starts_with(|c: char| c.is_ascii_digit());
            if !valid {
                out.push(format!("modelIdentifier '{id}' is not a C identifier"));
            }
        }
    }
    let units: HashSet<&str> = md
        .unit_definitions
        .iter()
        .flat_map(|u| u.units.iter().map(|u| u.name.as_str()))
        .collect();
    let enum_types: HashSet<&str> = md
        .type_definitions
        .iter()
        .flat_map(|t| t.simple_types.iter())
        .filter(|t| t.enumeration.is_some())
        .map(|t| t.name.as_str())
        .collect();

    let mut names = HashSet::new();
    let mut refs: HashMap<(ValueKind, u32), &str> = HashMap::new();
    for v in md.variables() {
        if !names.insert(v.name.as_str()) {
            out.push(format!("variable name '{}' is used twice", v.name));
        }
        let Some(kind) = v.kind() else {
            out.push(format!(
                "variable '{}' must have exactly one type element",
                v.name
            ));
            continue;
        };
        if let Some(other) = refs.insert((kind, v.value_reference), &v.name) {
            out.push(format!(
                "value reference {} of {:?} is shared by '{}' and '{}'",
                v.value_reference, kind, other, v.name
            ));
        }
        if let Some(unit) = v.real.as_ref().and_then(|r| r.unit.as_deref()) {
            if !units.contains(unit) {
                out.push(format!(
                    "variable '{}' uses undeclared unit '{unit}'",
                    v.name
                ));
            }
        }
        if let Some(e) = &v.enumeration {
            if !enum_types.contains(e.declared_type.as_str()) {
                out.push(format!(
                    "variable '{}' uses undeclared enumeration type '{}'",
                    v.name, e.declared_type
                ));
            }
        }
        check_variable(v, &mut out);
    }

    let cats: Vec<String> = md.log_category_names();
    let unique: HashSet<&String> = cats.iter().collect();
    if unique.len() != cats.len() {
        out.push("a log category is declared twice".into());
    }

    check_structure(md, &mut out);
    out
}

fn check_variable(v: &ScalarVariable, out: &mut Vec<String>) {
    use Causality as C;
    use Variability as V;
    let legal = match v.causality {
        C::Parameter | C::CalculatedParameter => matches!(v.variability, V::Fixed | V::Tunable),
        C::Input => matches!(v.variability, V::Discrete | V::Continuous),
        C::Independent => v.variability == V::Continuous,
        C::Output | C::Local => true,
    };
    if !legal {
        out.push(format!(
            "variable '{}': causality {:?} with variability {:?} is not allowed",
            v.name, v.causality, v.variability
        ));
    }
    if v.variability == V::Continuous && !matches!(v.kind(), Some(ValueKind::Real)) {
        out.push(format!(
            "variable '{}': only Real variables can be continuous",
            v.name
        ));
    }
    let initial = v.effective_initial();
    let has_start = v.start_as_text().is_some();
    let needs_start = matches!(initial, Some(Initial::Exact | Initial::Approx))
        || matches!(v.causality, C::Input | C::Parameter);
    if needs_start && !has_start {
        out.push(format!("variable '{}' needs a start value", v.name));
    }
    if initial == Some(Initial::Calculated) && has_start {
        out.push(format!(
            "variable '{}' is initial=calculated and must not have a start value",
            v.name
        ));
    }
    if v.causality == C::Parameter && initial != Some(Initial::Exact) {
        out.push(format!("parameter '{}' must be initial=exact", v.name));
    }
    if let Some(r) = &v.real {
        if let (Some(lo), Some(hi)) = (r.min, r.max) {
            if lo > hi {
                out.push(format!("variable '{}': min {lo} > max {hi}", v.name));
            }
        }
        if let Some(s) = r.start {
            if r.min.is_some_and(|lo| s < lo) || r.max.is_some_and(|hi| s > hi) {
                out.push(format!(
                    "variable '{}': start {s} is outside [min, max]",
                    v.name
                ));
            }
        }
    }
}

fn check_structure(md: &ModelDescription, out: &mut Vec<String>) {
    let vars = md.variables();
    let by_index =
        |i: usize| -> Option<&ScalarVariable> { i.checked_sub(1).and_then(|k| vars.get(k)) };

    let expected_outputs: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(k, _)| k + 1)
        .collect();
    let listed_outputs: Vec<usize> = md
        .model_structure
        .outputs
        .iter()
        .flat_map(|l| l.unknowns.iter().map(|u| u.index))
        .collect();
    if listed_outputs != expected_outputs {
        out.push(format!(
            "ModelStructure/Outputs lists {listed_outputs:?}, but the outputs are at {expected_outputs:?}"
        ));
    }
    for u in md.model_structure.outputs.iter().flat_map(|l| &l.unknowns) {
        check_dependencies(u, "Outputs", out, |dep| {
            by_index(dep).is_some_and(|d| d.causality == Causality::Input)
        });
    }

    let expected_initial: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(
                    v.effective_initial(),
                    Some(Initial::Approx | Initial::Calculated)
                ))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(k, _)| k + 1)
        .collect();
    let listed_initial: Vec<usize> = md
        .model_structure
        .initial_unknowns
        .iter()
        .flat_map(|l| l.unknowns.iter().map(|u| u.index))
        .collect();
    if listed_initial != expected_initial {
        out.push(format!(
            "ModelStructure/InitialUnknowns lists {listed_initial:?}, expected {expected_initial:?}"
        ));
    }
    for u in md
        .model_structure
        .initial_unknowns
        .iter()
        .flat_map(|l| &l.unknowns)
    {
        check_dependencies(u, "InitialUnknowns", out, |dep| {
            by_index(dep).is_some_and(|d| {
                d.causality == Causality::Input || d.effective_initial() == Some(Initial::Exact)
            })
        });
    }
}

fn check_dependencies(
    u: &crate::Unknown,
    section: &str,
    out: &mut Vec<String>,
    allowed: impl Fn(usize) -> bool,
) {
    let Some(parsed) = u.dependency_indices() else {
        return;
    };
    match parsed {
        Err(e) => out.push(format!("{section} index {}: {e}", u.index)),
        Ok(deps) => {
            for d in &deps {
                if !allowed(*d) {
                    out.push(format!(
                        "{section} index {} depends on index {d}, which is not a known it may depend on",
                        u.index
                    ));
                }
            }
            let sorted = deps.windows(2).all(|w| w[0] < w[1]);
            if !sorted {
                out.push(format!(
                    "{section} index {}: dependencies must be strictly increasing",
                    u.index
                ));
            }
            if let Some(kinds) = &u.dependencies_kind {
                if kinds.split_whitespace().count() != deps.len() {
                    out.push(format!(
                        "{section} index {}: dependenciesKind and dependencies differ in length",
                        u.index
                    ));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plant_xml() -> String {
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../modelDescription/QuarterCarPlant.xml"
        ))
        .expect("the plant's modelDescription is in the repository")
    }

    #[test]
    fn the_plant_description_is_consistent() {
        let md = ModelDescription::parse(&plant_xml()).unwrap();
        assert_eq!(problems(&md), Vec::<String>::new());
        assert_eq!(md.variables().len(), 42);
    }

    #[test]
    fn drift_between_variables_and_structure_is_caught() {
        let xml = plant_xml();
        let cases = [
            (
                "an output missing from Outputs",
                xml.replace(
                    "<Unknown index=\"12\" dependencies=\"1\" dependenciesKind=\"constant\"/>",
                    "",
                ),
            ),
            (
                "a duplicated value reference",
                xml.replace("valueReference=\"101\"", "valueReference=\"100\""),
            ),
            (
                "an undeclared unit",
                xml.replace(
                    "<Real unit=\"kg\" start=\"40\"",
                    "<Real unit=\"stone\" start=\"40\"",
                ),
            ),
            (
                "an output depending on an output",
                xml.replace(
                    "dependencies=\"1\" dependenciesKind",
                    "dependencies=\"3\" dependenciesKind",
                ),
            ),
            (
                "a parameter without start",
                xml.replace(
                    "<Real unit=\"kg\" start=\"443\" min=\"1e-3\"/>",
                    "<Real unit=\"kg\" min=\"1e-3\"/>",
                ),
            ),
            (
                "a start outside its range",
                xml.replace("start=\"443\" min=\"1e-3\"", "start=\"-1\" min=\"1e-3\""),
            ),
        ];
        for (what, text) in cases {
            assert_ne!(text, xml, "{what}: the edit did not apply");
            let md = ModelDescription::parse(&text).unwrap();
            assert!(!problems(&md).is_empty(), "{what} was not caught");
        }
    }
}
