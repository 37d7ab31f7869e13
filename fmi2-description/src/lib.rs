//! FMI 2.0 `modelDescription.xml`, typed.
//!
//! One schema serves three readers: the build scripts of our FMUs (which generate their
//! variable tables from the XML in `modelDescription/`), the FMI layer (which enforces
//! causality and variability rules from the same enums) and the master (which imports any
//! FMI 2.0 FMU). Parsing is quick-xml's serde support; attributes carry the `@` prefix.

pub mod check;
pub mod codegen;

use serde::{Deserialize, Serialize};

/// Root element `fmiModelDescription`.
#[derive(Debug, Clone, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
    #[serde(rename = "@author", default)]
    pub author: Option<String>,
    #[serde(rename = "@version", default)]
    pub version: Option<String>,
    #[serde(rename = "@generationTool", default)]
    pub generation_tool: Option<String>,
    #[serde(rename = "@variableNamingConvention", default)]
    pub variable_naming_convention: Option<String>,
    #[serde(rename = "@numberOfEventIndicators", default)]
    pub number_of_event_indicators: Option<u32>,
    #[serde(rename = "ModelExchange", default)]
    pub model_exchange: Option<ModelExchange>,
    #[serde(rename = "CoSimulation", default)]
    pub co_simulation: Option<CoSimulation>,
    #[serde(rename = "UnitDefinitions", default)]
    pub unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", default)]
    pub type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories", default)]
    pub log_categories: Option<LogCategories>,
    #[serde(rename = "DefaultExperiment", default)]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

#[derive(Debug, Clone, Deserialize)]
pub struct ModelExchange {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
}

/// The `CoSimulation` element with its capability flags (all default to false).
#[derive(Debug, Clone, Deserialize)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs", default)]
    pub can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    pub max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously", default)]
    pub can_run_asynchronuously: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default)]
    pub can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit")]
    pub base_unit: Option<BaseUnit>,
}

/// The unit as SI base-unit exponents, a factor and an offset: value in SI units =
/// factor * value + offset.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BaseUnit {
    #[serde(rename = "@kg", default, skip_serializing_if = "is_zero")]
    pub kg: i32,
    #[serde(rename = "@m", default, skip_serializing_if = "is_zero")]
    pub m: i32,
    #[serde(rename = "@s", default, skip_serializing_if = "is_zero")]
    pub s: i32,
    #[serde(rename = "@A", default, skip_serializing_if = "is_zero")]
    pub a: i32,
    #[serde(rename = "@K", default, skip_serializing_if = "is_zero")]
    pub k: i32,
    #[serde(rename = "@mol", default, skip_serializing_if = "is_zero")]
    pub mol: i32,
    #[serde(rename = "@cd", default, skip_serializing_if = "is_zero")]
    pub cd: i32,
    #[serde(rename = "@rad", default, skip_serializing_if = "is_zero")]
    pub rad: i32,
    #[serde(rename = "@factor", skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
    #[serde(rename = "@offset", skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

fn is_zero(x: &i32) -> bool {
    *x == 0
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType", default)]
    pub simple_types: Vec<SimpleType>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct SimpleType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
    #[serde(rename = "Enumeration", default)]
    pub enumeration: Option<EnumerationType>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct EnumerationType {
    #[serde(rename = "Item", default)]
    pub items: Vec<EnumerationItem>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct EnumerationItem {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: i32,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct LogCategories {
    #[serde(rename = "Category", default)]
    pub categories: Vec<LogCategory>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct LogCategory {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct DefaultExperiment {
    #[serde(rename = "@startTime", default)]
    pub start_time: Option<f64>,
    #[serde(rename = "@stopTime", default)]
    pub stop_time: Option<f64>,
    #[serde(rename = "@tolerance", default)]
    pub tolerance: Option<f64>,
    #[serde(rename = "@stepSize", default)]
    pub step_size: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Deserialize, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Deserialize, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    #[default]
    Continuous,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// One `ScalarVariable`; exactly one of the type elements is present.
#[derive(Debug, Clone, Deserialize)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
    #[serde(rename = "@causality", default)]
    pub causality: Causality,
    #[serde(rename = "@variability", default)]
    pub variability: Variability,
    #[serde(rename = "@initial", default)]
    pub initial: Option<Initial>,
    #[serde(rename = "Real", default)]
    pub real: Option<RealAttributes>,
    #[serde(rename = "Integer", default)]
    pub integer: Option<IntegerAttributes>,
    #[serde(rename = "Boolean", default)]
    pub boolean: Option<BooleanAttributes>,
    #[serde(rename = "String", default)]
    pub string: Option<StringAttributes>,
    #[serde(rename = "Enumeration", default)]
    pub enumeration: Option<EnumerationAttributes>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct RealAttributes {
    #[serde(rename = "@declaredType", default)]
    pub declared_type: Option<String>,
    #[serde(rename = "@unit", default)]
    pub unit: Option<String>,
    #[serde(rename = "@start", default)]
    pub start: Option<f64>,
    #[serde(rename = "@min", default)]
    pub min: Option<f64>,
    #[serde(rename = "@max", default)]
    pub max: Option<f64>,
    #[serde(rename = "@nominal", default)]
    pub nominal: Option<f64>,
    #[serde(rename = "@derivative", default)]
    pub derivative: Option<u32>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct IntegerAttributes {
    #[serde(rename = "@start", default)]
    pub start: Option<i32>,
    #[serde(rename = "@min", default)]
    pub min: Option<i32>,
    #[serde(rename = "@max", default)]
    pub max: Option<i32>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct BooleanAttributes {
    #[serde(rename = "@start", default)]
    pub start: Option<bool>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct StringAttributes {
    #[serde(rename = "@start", default)]
    pub start: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct EnumerationAttributes {
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    #[serde(rename = "@start", default)]
    pub start: Option<i32>,
    #[serde(rename = "@min", default)]
    pub min: Option<i32>,
    #[serde(rename = "@max", default)]
    pub max: Option<i32>,
}

/// The base type of a variable, which decides the fmi2Get/Set family that reaches it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ValueKind {
    Real,
    /// Integer and Enumeration variables (both use fmi2GetInteger / fmi2SetInteger).
    Integer,
    Boolean,
    String,
}

impl ScalarVariable {
    pub fn kind(&self) -> Option<ValueKind> {
        match (
            &self.real,
            &self.integer,
            &self.boolean,
            &self.string,
            &self.enumeration,
        ) {
            (Some(_), None, None, None, None) => Some(ValueKind::Real),
            (None, Some(_), None, None, None) | (None, None, None, None, Some(_)) => {
                Some(ValueKind::Integer)
            }
            (None, None, Some(_), None, None) => Some(ValueKind::Boolean),
            (None, None, None, Some(_), None) => Some(ValueKind::String),
            _ => None,
        }
    }

    /// The `initial` attribute, or its default from the FMI 2.0 table (section 2.2.7).
    pub fn effective_initial(&self) -> Option<Initial> {
        if self.initial.is_some() {
            return self.initial;
        }
        use Causality as C;
        use Variability as V;
        match (self.causality, self.variability) {
            (C::Parameter, V::Fixed | V::Tunable) => Some(Initial::Exact),
            (C::CalculatedParameter, V::Fixed | V::Tunable) => Some(Initial::Calculated),
            (C::Output | C::Local, V::Constant) => Some(Initial::Exact),
            (C::Output | C::Local, _) => Some(Initial::Calculated),
            _ => None,
        }
    }

    pub fn start_as_text(&self) -> Option<String> {
        if let Some(r) = &self.real {
            return r.start.map(|v| v.to_string());
        }
        if let Some(i) = &self.integer {
            return i.start.map(|v| v.to_string());
        }
        if let Some(e) = &self.enumeration {
            return e.start.map(|v| v.to_string());
        }
        if let Some(b) = &self.boolean {
            return b.start.map(|v| v.to_string());
        }
        self.string.as_ref().and_then(|s| s.start.clone())
    }
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct ModelStructure {
    #[serde(rename = "Outputs", default)]
    pub outputs: Option<UnknownList>,
    #[serde(rename = "Derivatives", default)]
    pub derivatives: Option<UnknownList>,
    #[serde(rename = "InitialUnknowns", default)]
    pub initial_unknowns: Option<UnknownList>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct UnknownList {
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

/// `Unknown`: a 1-based index into `ModelVariables` and, when given, what it depends on.
#[derive(Debug, Clone, Deserialize)]
pub struct Unknown {
    #[serde(rename = "@index")]
    pub index: usize,
    #[serde(rename = "@dependencies", default)]
    pub dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", default)]
    pub dependencies_kind: Option<String>,
}

impl Unknown {
    /// `None` when the attribute is absent (depends on all knowns), else the 1-based indices.
    pub fn dependency_indices(&self) -> Option<Result<Vec<usize>, String>> {
        self.dependencies.as_ref().map(|text| {
            text.split_whitespace()
                .map(|t| {
                    t.parse::<usize>()
                        .map_err(|_| format!("dependency '{t}' is not an index"))
                })
                .collect()
        })
    }
}

#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    #[error("modelDescription.xml is not valid FMI 2.0 XML: {0}")]
    Xml(String),
    #[error("modelDescription.xml is inconsistent: {0}")]
    Inconsistent(String),
}

impl ModelDescription {
    /// Parses the XML text. Structural problems are reported, not panicked on.
    pub fn parse(xml: &str) -> Result<Self, DescriptionError> {
        quick_xml::de::from_str(xml).map_err(|e| DescriptionError::Xml(e.to_string()))
    }

    pub fn variables(&self) -> &[ScalarVariable] {
        &self.model_variables.variables
    }

    pub fn variable_by_name(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables().iter().find(|v| v.name == name)
    }

    pub fn log_category_names(&self) -> Vec<String> {
        self.log_categories
            .as_ref()
            .map(|c| c.categories.iter().map(|c| c.name.clone()).collect())
            .unwrap_or_default()
    }
}
