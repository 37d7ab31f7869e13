//! The parts of SSP 1.0's SystemStructure.ssd (and of inline or referenced .ssv parameter
//! sets) that this master writes and runs. Element names are written with the standard's
//! prefixes; they are read by local name, so a file with other prefixes reads the same.
//! Anything the master cannot run faithfully (nested systems, signal dictionaries, connection
//! transformations, parameter mappings) is read so that it can be refused by name.

use fmi2_description::BaseUnit;
use serde::de::IgnoredAny;
use serde::{Deserialize, Serialize};

pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
pub const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";
/// OMSimulator's namespace for its vendor annotations.
pub const NS_OMS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";
/// The `type` of OMSimulator's vendor annotation.
pub const OMS_ANNOTATION_TYPE: &str = "org.openmodelica";

fn is_false(b: &bool) -> bool {
    !*b
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct SystemStructureDescription {
    #[serde(rename = "@xmlns:ssd", skip_deserializing, default)]
    pub xmlns_ssd: String,
    #[serde(rename = "@xmlns:ssc", skip_deserializing, default)]
    pub xmlns_ssc: String,
    /// declared where a vendor annotation of OMSimulator's is written
    #[serde(
        rename = "@xmlns:oms",
        skip_deserializing,
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub xmlns_oms: Option<String>,
    #[serde(rename = "@version")]
    pub version: String,
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename(serialize = "ssd:System", deserialize = "System"))]
    pub system: System,
    #[serde(
        rename(serialize = "ssd:Units", deserialize = "Units"),
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub units: Option<Units>,
    #[serde(
        rename(serialize = "ssd:DefaultExperiment", deserialize = "DefaultExperiment"),
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub default_experiment: Option<DefaultExperiment>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct System {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@description",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub description: Option<String>,
    #[serde(
        rename(serialize = "ssd:Connectors", deserialize = "Connectors"),
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub connectors: Option<Connectors>,
    /// read only: the systems this master writes bind no parameters
    #[serde(rename = "ParameterBindings", skip_serializing, default)]
    pub parameter_bindings: Option<ParameterBindings>,
    #[serde(
        rename(serialize = "ssd:Elements", deserialize = "Elements"),
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub elements: Option<Elements>,
    #[serde(
        rename(serialize = "ssd:Connections", deserialize = "Connections"),
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub connections: Option<Connections>,
    #[serde(rename = "SignalDictionaries", skip_serializing, default)]
    pub signal_dictionaries: Option<IgnoredAny>,
    /// written only: vendor annotations mean nothing to this master, so whatever a file
    /// holds here is skipped. Last in ssd:System, as the SSP 1.0 schema orders it.
    #[serde(
        rename(serialize = "ssd:Annotations"),
        skip_deserializing,
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub annotations: Option<Annotations>,
}

impl System {
    /// The names of the system's input connectors.
    pub fn input_connectors(&self) -> Vec<&str> {
        self.connectors
            .iter()
            .flat_map(|c| &c.connectors)
            .filter(|c| c.kind == "input")
            .map(|c| c.name.as_str())
            .collect()
    }
}

/// ssc:Annotations: vendor annotations (SSP 1.0: any content under an `ssc:Annotation` of a
/// reverse-domain `type`); here only OMSimulator's.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Annotations {
    #[serde(rename = "ssc:Annotation")]
    pub annotations: Vec<Annotation>,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct Annotation {
    #[serde(rename = "@type")]
    pub kind: String,
    #[serde(rename = "oms:Annotations", skip_serializing_if = "Option::is_none")]
    pub oms: Option<OmsAnnotations>,
}

/// OMSimulator's annotation of a system: it takes the system's type (here a weakly coupled
/// co-simulation with its fixed-step master) from this, and from nothing else.
#[derive(Debug, Clone, Default, Serialize)]
pub struct OmsAnnotations {
    #[serde(rename = "oms:SimulationInformation")]
    pub simulation_information: OmsSimulationInformation,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct OmsSimulationInformation {
    #[serde(rename = "oms:FixedStepMaster")]
    pub fixed_step_master: FixedStepMaster,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct FixedStepMaster {
    /// the master algorithm: `oms-ma`
    #[serde(rename = "@description")]
    pub description: String,
    #[serde(rename = "@stepSize")]
    pub step_size: f64,
    #[serde(rename = "@absoluteTolerance")]
    pub absolute_tolerance: f64,
    #[serde(rename = "@relativeTolerance")]
    pub relative_tolerance: f64,
}

impl Annotation {
    /// OMSimulator's annotation: a fixed-step master stepping every `step_size` seconds.
    pub fn oms_fixed_step(step_size: f64, tolerance: f64) -> Annotation {
        Annotation {
            kind: OMS_ANNOTATION_TYPE.into(),
            oms: Some(OmsAnnotations {
                simulation_information: OmsSimulationInformation {
                    fixed_step_master: FixedStepMaster {
                        description: "oms-ma".into(),
                        step_size,
                        absolute_tolerance: tolerance,
                        relative_tolerance: tolerance,
                    },
                },
            }),
        }
    }
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Connectors {
    #[serde(
        rename(serialize = "ssd:Connector", deserialize = "Connector"),
        default
    )]
    pub connectors: Vec<Connector>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Connector {
    #[serde(rename = "@name")]
    pub name: String,
    /// input, output, parameter, calculatedParameter, inout
    #[serde(rename = "@kind")]
    pub kind: String,
    #[serde(
        rename = "@description",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub description: Option<String>,
    #[serde(
        rename(serialize = "ssc:Real", deserialize = "Real"),
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub real: Option<RealType>,
    #[serde(
        rename(serialize = "ssc:Integer", deserialize = "Integer"),
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub integer: Option<Empty>,
    #[serde(
        rename(serialize = "ssc:Boolean", deserialize = "Boolean"),
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub boolean: Option<Empty>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct RealType {
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none", default)]
    pub unit: Option<String>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Empty {}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Elements {
    #[serde(
        rename(serialize = "ssd:Component", deserialize = "Component"),
        default
    )]
    pub components: Vec<Component>,
    #[serde(rename = "System", skip_serializing, default)]
    pub systems: Vec<IgnoredAny>,
    #[serde(rename = "SignalDictionaryReference", skip_serializing, default)]
    pub signal_dictionary_references: Vec<IgnoredAny>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Component {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@type", skip_serializing_if = "Option::is_none", default)]
    pub mime_type: Option<String>,
    #[serde(rename = "@source")]
    pub source: String,
    #[serde(
        rename = "@implementation",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub implementation: Option<String>,
    #[serde(
        rename(serialize = "ssd:Connectors", deserialize = "Connectors"),
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub connectors: Option<Connectors>,
    /// read only: the systems this master writes bind no parameters
    #[serde(rename = "ParameterBindings", skip_serializing, default)]
    pub parameter_bindings: Option<ParameterBindings>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Connections {
    #[serde(
        rename(serialize = "ssd:Connection", deserialize = "Connection"),
        default
    )]
    pub connections: Vec<Connection>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Connection {
    /// None: a connector of the system itself
    #[serde(
        rename = "@startElement",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub start_element: Option<String>,
    #[serde(rename = "@startConnector")]
    pub start_connector: String,
    #[serde(
        rename = "@endElement",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub end_element: Option<String>,
    #[serde(rename = "@endConnector")]
    pub end_connector: String,
    #[serde(
        rename = "@suppressUnitConversion",
        skip_serializing_if = "is_false",
        default
    )]
    pub suppress_unit_conversion: bool,
    #[serde(rename = "LinearTransformation", skip_serializing, default)]
    pub linear_transformation: Option<LinearTransformation>,
    #[serde(rename = "BooleanMappingTransformation", skip_serializing, default)]
    pub boolean_mapping: Option<IgnoredAny>,
    #[serde(rename = "IntegerMappingTransformation", skip_serializing, default)]
    pub integer_mapping: Option<IgnoredAny>,
    #[serde(rename = "EnumerationMappingTransformation", skip_serializing, default)]
    pub enumeration_mapping: Option<IgnoredAny>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct LinearTransformation {
    #[serde(rename = "@factor", default)]
    pub factor: Option<f64>,
    #[serde(rename = "@offset", default)]
    pub offset: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct ParameterBindings {
    #[serde(rename = "ParameterBinding", default)]
    pub bindings: Vec<ParameterBinding>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct ParameterBinding {
    /// an .ssv inside the archive (or an unsupported external URI)
    #[serde(rename = "@source", default)]
    pub source: Option<String>,
    #[serde(rename = "@prefix", default)]
    pub prefix: Option<String>,
    #[serde(rename = "ParameterValues", default)]
    pub values: Option<ParameterValues>,
    #[serde(rename = "ParameterMapping", default)]
    pub mapping: Option<IgnoredAny>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct ParameterValues {
    #[serde(rename = "ParameterSet")]
    pub set: ParameterSet,
}

/// ssv:ParameterSet, inline or as the root of an .ssv file.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ParameterSet {
    #[serde(rename = "@name", default)]
    pub name: String,
    #[serde(rename = "Parameters", default)]
    pub parameters: Parameters,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct Parameters {
    #[serde(rename = "Parameter", default)]
    pub parameters: Vec<Parameter>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct Parameter {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Real", default)]
    pub real: Option<ValueAttribute<f64>>,
    #[serde(rename = "Integer", default)]
    pub integer: Option<ValueAttribute<i64>>,
    #[serde(rename = "Boolean", default)]
    pub boolean: Option<ValueAttribute<bool>>,
    #[serde(rename = "Enumeration", default)]
    pub enumeration: Option<ValueAttribute<String>>,
    #[serde(rename = "String", default)]
    pub string: Option<ValueAttribute<String>>,
    #[serde(rename = "Binary", default)]
    pub binary: Option<IgnoredAny>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct ValueAttribute<T> {
    #[serde(rename = "@value")]
    pub value: T,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Units {
    #[serde(rename(serialize = "ssc:Unit", deserialize = "Unit"), default)]
    pub units: Vec<Unit>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename(serialize = "ssc:BaseUnit", deserialize = "BaseUnit"))]
    pub base_unit: BaseUnit,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct DefaultExperiment {
    #[serde(
        rename = "@startTime",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub start_time: Option<f64>,
    #[serde(rename = "@stopTime", skip_serializing_if = "Option::is_none", default)]
    pub stop_time: Option<f64>,
}

/// An SSP XML document that does not parse (`what`: the document, as messages name it).
#[derive(Debug, thiserror::Error)]
#[error("{what}: {reason}")]
pub struct XmlError {
    pub what: String,
    pub reason: quick_xml::DeError,
}

impl SystemStructureDescription {
    pub fn parse(xml: &str) -> Result<Self, XmlError> {
        quick_xml::de::from_str(xml).map_err(|reason| XmlError {
            what: "SystemStructure.ssd".into(),
            reason,
        })
    }

    pub fn to_xml(&self) -> Result<String, quick_xml::SeError> {
        let mut body = String::new();
        let mut serializer = quick_xml::se::Serializer::with_root(
            &mut body,
            Some("ssd:SystemStructureDescription"),
        )?;
        serializer.indent(' ', 2);
        self.serialize(serializer)?;
        Ok(format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"
        ))
    }
}

impl ParameterSet {
    pub fn parse(xml: &str, what: &str) -> Result<Self, XmlError> {
        quick_xml::de::from_str(xml).map_err(|reason| XmlError {
            what: what.to_string(),
            reason,
        })
    }
}
