//! The master running SSP archives: ours (`target/fmu/ActiveSuspension.ssp`, written by
//! `cargo run --release -- package`) against the same system from a scenario file, parameter
//! bindings against the same parameters set by a scenario, and variants of our SSD that this
//! master cannot run faithfully, each refused with a message naming what it does not support.

mod common;

use active_suspension::scenario::{ParameterValue, Scenario};
use active_suspension::system::{run_scenario, system_run};
use common::entries;
use cosim::Results;
use ssp::{self, ssd::SystemStructureDescription, LoadedSystem};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The SSP beside the FMUs this build carries (written on first use).
fn packaged_ssp() -> PathBuf {
    active_suspension::package::ssp_path().unwrap_or_else(|e| panic!("{e}"))
}

fn paper_bump(seconds: f64) -> Scenario {
    let mut s = active_suspension::scenario::load_named("paper-bump").expect("paper-bump loads");
    s.duration = seconds;
    s
}

fn with_system(mut s: Scenario, ssp: &Path) -> Scenario {
    s.fmus.system = Some(ssp.to_path_buf());
    s
}

/// A copy of our SSP with its SSD edited by `edit` (and extra entries), in `dir`.
fn variant(
    dir: &Path,
    name: &str,
    edit: impl Fn(String) -> String,
    extra: &[(&str, &str)],
) -> PathBuf {
    let path = dir.join(name);
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).expect("create"));
    let options = zip::write::SimpleFileOptions::default();
    for (entry, bytes) in entries(&packaged_ssp()) {
        let bytes = if entry == "SystemStructure.ssd" {
            let text = String::from_utf8(bytes).expect("utf-8");
            let edited = edit(text.clone());
            assert_ne!(edited, text, "{name}: the edit changed nothing");
            edited.into_bytes()
        } else {
            bytes
        };
        zip.start_file(entry, options).expect("start");
        zip.write_all(&bytes).expect("write");
    }
    for (entry, text) in extra {
        zip.start_file(*entry, options).expect("start");
        zip.write_all(text.as_bytes()).expect("write");
    }
    zip.finish().expect("finish");
    path
}

fn column(results: &Results, name: &str) -> Vec<f64> {
    results
        .column(name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", results.columns))
}

fn assert_same_run(a: &Results, b: &Results, what: &str) {
    let shared: Vec<&String> = a
        .columns
        .iter()
        .filter(|c| *c != "time" && b.columns.contains(c))
        .collect();
    // the plant's 9 default columns and the road; the controller's 4 in an active run
    assert!(shared.len() >= 10, "{what}: only {shared:?} in common");
    for c in shared {
        assert_eq!(column(a, c), column(b, c), "{what}: column {c}");
    }
    assert_eq!(column(a, "time"), column(b, "time"), "{what}: time");
}

#[test]
fn ssp_run_equals_the_scenario_run_bit_for_bit() {
    let ssp = packaged_ssp();
    let own = run_scenario(&paper_bump(3.0), true).expect("scenario runs");
    let from_ssp = run_scenario(&with_system(paper_bump(3.0), &ssp), true).expect("ssp runs");
    assert_same_run(&own, &from_ssp, "active");
    // the SSP's measures component is recorded too, and its system outputs by name
    assert!(from_ssp.column("rms_body_acceleration").is_some());
    let passive = run_scenario(&paper_bump(3.0), false).expect("passive runs");
    let passive_ssp =
        run_scenario(&with_system(paper_bump(3.0), &ssp), false).expect("ssp passive runs");
    assert_same_run(&passive, &passive_ssp, "passive");
}

#[test]
fn written_ssd_reads_back() {
    let ssp = packaged_ssp();
    let system = LoadedSystem::load(&ssp).expect("loads");
    let names: Vec<&str> = system.components.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["plant", "controller", "measures"]);
    let d: &SystemStructureDescription = &system.description;
    let connectors = &d.system.connectors.as_ref().expect("connectors").connectors;
    let inputs: Vec<&str> = connectors
        .iter()
        .filter(|c| c.kind == "input")
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(inputs, ["road_elevation"]);
    let outputs = connectors.iter().filter(|c| c.kind == "output").count();
    assert_eq!(outputs, 14);
}

#[test]
fn parameter_bindings_set_what_a_scenario_sets() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut by_scenario = paper_bump(2.0);
    by_scenario
        .parameters
        .controller
        .insert("preset".into(), ParameterValue::Integer(2));
    by_scenario
        .parameters
        .plant
        .insert("sprung_mass".into(), ParameterValue::Real(400.0));
    let expected = run_scenario(&by_scenario, true).expect("runs");

    let parameter_set = |prefix: &str| {
        format!(
            r#"<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="paper">
  <ssv:Parameters>
    <ssv:Parameter name="{prefix}preset"><ssv:Integer value="2"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>"#
        )
    };
    // inline on the controller component
    let inline = parameter_set("");
    let on_component = variant(
        dir.path(),
        "component.ssp",
        |ssd| {
            ssd            .replacen(
                "</ssd:Connectors>\n      </ssd:Component>\n      <ssd:Component name=\"measures\"",
                &format!("</ssd:Connectors>\n        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>{inline}</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>\n      </ssd:Component>\n      <ssd:Component name=\"measures\""),
                1,
            )
        },
        &[],
    );
    // from an .ssv in the archive, bound at system level with a prefix; the plant parameter by
    // its hierarchical name
    let file_set = parameter_set("");
    let on_system = variant(
        dir.path(),
        "system.ssp",
        |ssd| {
            ssd.replacen(
                "    </ssd:Connectors>\n    <ssd:Elements>",
                r#"    </ssd:Connectors>
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="resources/paper.ssv" prefix="controller."/>
      <ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="mass"><ssv:Parameters><ssv:Parameter name="plant.sprung_mass"><ssv:Real value="400"/></ssv:Parameter><ssv:Parameter name="nobody.nothing"><ssv:Real value="1"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>
    </ssd:ParameterBindings>
    <ssd:Elements>"#,
                1,
            )
        },
        &[("resources/paper.ssv", &file_set)],
    );
    let mut plain = paper_bump(2.0);
    plain
        .parameters
        .plant
        .insert("sprung_mass".into(), ParameterValue::Real(400.0));
    let component_run = run_scenario(&with_system(plain, &on_component), true).expect("runs");
    assert_same_run(&expected, &component_run, "component-level binding");
    let system_run = run_scenario(&with_system(paper_bump(2.0), &on_system), true).expect("runs");
    assert_same_run(&expected, &system_run, "system-level binding");
    // the paper preset really is in effect: it differs from the tuned run
    let tuned = run_scenario(&paper_bump(2.0), true).expect("runs");
    assert_ne!(
        column(&tuned, "controller:valve.current"),
        column(&system_run, "controller:valve.current")
    );
}

fn refused(ssp: &Path) -> String {
    match LoadedSystem::load(ssp) {
        Err(e) => e.to_string(),
        Ok(system) => match system_run(&system, &paper_bump(0.01))
            .map_err(|e| e.to_string())
            .and_then(|run| system.run(&run).map_err(|f| f.error.to_string()))
        {
            Err(e) => e,
            Ok(_) => panic!("{} ran", ssp.display()),
        },
    }
}

#[test]
fn unsupported_systems_are_refused_by_name() {
    let dir = tempfile::tempdir().expect("tempdir");
    type Edit = Box<dyn Fn(String) -> String>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "nested.ssp",
            Box::new(|s: String| {
                s.replacen(
                    "<ssd:Elements>",
                    "<ssd:Elements>\n      <ssd:System name=\"inner\"/>",
                    1,
                )
            }),
            "nested systems",
        ),
        (
            "transform.ssp",
            Box::new(|s: String| {
                s.replacen(
                    "endConnector=\"road.elevation\"/>",
                    "endConnector=\"road.elevation\"><ssd:LinearTransformation factor=\"2\"/></ssd:Connection>",
                    1,
                )
            }),
            "transformations on connections are not supported",
        ),
        (
            "missing.ssp",
            Box::new(|s: String| {
                s.replacen("resources/QuarterCarPlant.fmu", "resources/Gone.fmu", 1)
            }),
            "resources/Gone.fmu",
        ),
        (
            "external.ssp",
            Box::new(|s: String| {
                s.replacen(
                    "resources/QuarterCarPlant.fmu",
                    "https://example.org/QuarterCarPlant.fmu",
                    1,
                )
            }),
            "outside the archive",
        ),
        (
            "not-an-fmu.ssp",
            Box::new(|s: String| {
                s.replacen(
                    "type=\"application/x-fmu-sharedlibrary\"",
                    "type=\"application/x-ssp-package\"",
                    1,
                )
            }),
            "not an FMU",
        ),
        (
            "second-input.ssp",
            // a system input on the plant's valve current (in place of the controller's):
            // only the input connected to road.elevation has a signal
            Box::new(|s: String| {
                s.replacen(
                    "<ssd:Connector name=\"road_elevation\" kind=\"input\">",
                    "<ssd:Connector name=\"wind\" kind=\"input\"><ssc:Real/></ssd:Connector>\n      <ssd:Connector name=\"road_elevation\" kind=\"input\">",
                    1,
                )
                .replacen(
                    "startElement=\"controller\" startConnector=\"valve.current\" endElement=\"plant\"",
                    "startConnector=\"wind\" endElement=\"plant\"",
                    1,
                )
            }),
            "system input 'wind' has no signal",
        ),
        (
            "unknown-variable.ssp",
            Box::new(|s: String| {
                s.replacen(
                    "startElement=\"plant\" startConnector=\"body.position\"",
                    "startElement=\"plant\" startConnector=\"body.altitude\"",
                    1,
                )
            }),
            "has no Output 'body.altitude'",
        ),
        (
            "version.ssp",
            Box::new(|s: String| {
                s.replacen(
                    "version=\"1.0\" name=\"ActiveSuspension\"",
                    "version=\"2.0\" name=\"ActiveSuspension\"",
                    1,
                )
            }),
            "SSP version '2.0'",
        ),
        (
            "not-xml.ssp",
            Box::new(|s: String| s.replacen("<ssd:System ", "<ssd:System <", 1)),
            "SystemStructure.ssd",
        ),
    ];
    for (name, edit, expected) in cases {
        let path = variant(dir.path(), name, edit, &[]);
        let message = refused(&path);
        assert!(
            message.contains(expected),
            "{name}: expected a message with '{expected}', got: {message}"
        );
    }
}

// --------------------------------------------------------------------------------------------
// What OMSimulator needs of the file (OMSimulator itself is not installed here: these checks
// emulate its two requirements, read from the SSD as a namespace-aware XML tree)
// --------------------------------------------------------------------------------------------

const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const OMS_NS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// An element: (namespace, local name), attributes (as written), children.
#[derive(Debug, Default)]
struct Element {
    namespace: String,
    name: String,
    attributes: Vec<(String, String)>,
    children: Vec<Element>,
}

impl Element {
    fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
    fn is(&self, namespace: &str, name: &str) -> bool {
        self.namespace == namespace && self.name == name
    }
    fn child(&self, namespace: &str, name: &str) -> &Element {
        self.children
            .iter()
            .find(|c| c.is(namespace, name))
            .unwrap_or_else(|| panic!("<{}> has no {{{namespace}}}{name}", self.name))
    }
}

fn xml_tree(text: &str) -> Element {
    use quick_xml::events::Event;
    use quick_xml::name::ResolveResult;
    let mut reader = quick_xml::NsReader::from_str(text);
    let mut stack = vec![Element::default()];
    loop {
        let (resolved, event) = reader.read_resolved_event().expect("well-formed XML");
        let namespace = match resolved {
            ResolveResult::Bound(ns) => ns.0.to_string(),
            ResolveResult::Unbound => String::new(),
            ResolveResult::Unknown(prefix) => panic!("undeclared prefix {prefix}"),
        };
        let open = matches!(event, Event::Start(_));
        match event {
            Event::Start(e) | Event::Empty(e) => {
                let element = Element {
                    namespace,
                    name: e.local_name().as_ref().to_string(),
                    attributes: e
                        .attributes()
                        .map(|a| {
                            let a = a.expect("attribute");
                            (a.key.as_ref().to_string(), a.value.to_string())
                        })
                        .collect(),
                    children: Vec::new(),
                };
                if open {
                    stack.push(element);
                } else {
                    stack.last_mut().expect("parent").children.push(element);
                }
            }
            Event::End(_) => {
                let done = stack.pop().expect("open element");
                stack.last_mut().expect("parent").children.push(done);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let mut document = stack.pop().expect("document");
    assert_eq!(document.children.len(), 1, "one root element");
    document.children.remove(0)
}

/// `^[A-Za-z][A-Za-z0-9_]*$`, written out
fn plain_identifier(name: &str) -> bool {
    let bytes = name.as_bytes();
    !bytes.is_empty()
        && bytes[0].is_ascii_alphabetic()
        && bytes
            .iter()
            .all(|b| b.is_ascii_alphanumeric() || *b == b'_')
}

fn packaged_ssd() -> String {
    let (_, bytes) = entries(&packaged_ssp())
        .into_iter()
        .find(|(name, _)| name == "SystemStructure.ssd")
        .expect("SystemStructure.ssd in the archive");
    String::from_utf8(bytes).expect("utf-8")
}

#[test]
fn ssd_carries_omsimulators_fixed_step_master_annotation() {
    let ssd = packaged_ssd();
    assert!(
        ssd.contains(&format!("xmlns:oms=\"{OMS_NS}\"")),
        "the oms prefix is declared on the root"
    );
    let root = xml_tree(&ssd);
    assert!(root.is(SSD_NS, "SystemStructureDescription"));
    let system = root.child(SSD_NS, "System");
    // SSP 1.0 orders ssd:System's children; ssd:Annotations comes last
    let last = system.children.last().expect("children");
    assert!(last.is(SSD_NS, "Annotations"), "last child: {last:?}");
    let annotation = last
        .children
        .iter()
        .find(|a| a.is(SSC_NS, "Annotation") && a.attribute("type") == Some("org.openmodelica"))
        .expect("an ssc:Annotation of type org.openmodelica");
    let master = annotation
        .child(OMS_NS, "Annotations")
        .child(OMS_NS, "SimulationInformation")
        .child(OMS_NS, "FixedStepMaster");
    let number = |name: &str| -> f64 {
        master
            .attribute(name)
            .unwrap_or_else(|| panic!("FixedStepMaster has no {name}"))
            .parse()
            .unwrap_or_else(|e| panic!("FixedStepMaster {name}: {e}"))
    };
    assert_eq!(master.attribute("description"), Some("oms-ma"));
    // OMSimulator then steps as `run ActiveSuspension.ssp` does by default (paper-bump)
    assert_eq!(number("stepSize"), paper_bump(10.0).step);
    assert_eq!(number("stepSize"), 1e-3);
    assert_eq!(number("absoluteTolerance"), 1e-6);
    assert_eq!(number("relativeTolerance"), 1e-6);
}

#[test]
fn system_connectors_are_plain_identifiers() {
    let root = xml_tree(&packaged_ssd());
    let system = root.child(SSD_NS, "System");
    let names: Vec<&str> = system
        .child(SSD_NS, "Connectors")
        .children
        .iter()
        .map(|c| c.attribute("name").expect("name"))
        .collect();
    assert_eq!(names.len(), 15);
    for name in &names {
        assert!(plain_identifier(name), "system connector '{name}'");
    }
    // every connection end without an element names a system connector (OMSimulator would
    // otherwise split it at its first dot into element and variable)
    let connections = &system.child(SSD_NS, "Connections").children;
    assert_eq!(connections.len(), 31);
    let mut road = Vec::new();
    for c in connections {
        for (element, connector) in [
            ("startElement", "startConnector"),
            ("endElement", "endConnector"),
        ] {
            if c.attribute(element).is_none_or(str::is_empty) {
                let name = c.attribute(connector).expect("connector");
                assert!(names.contains(&name), "{name} is no system connector");
            }
        }
        if c.attribute("endElement") == Some("plant")
            && c.attribute("endConnector") == Some("road.elevation")
        {
            road.push((c.attribute("startElement"), c.attribute("startConnector")));
        }
    }
    // the FMU variable keeps its name; the system input feeding it is road_elevation
    assert_eq!(road, [(None, Some("road_elevation"))]);
}

#[test]
fn the_connector_naming_rule() {
    for (variable, expected) in [
        ("road.elevation", "road_elevation"),
        ("rms_body_acceleration", "rms_body_acceleration"),
        ("rule[3].weight", "rule_3__weight"),
        ("der(x)", "der_x_"),
        ("_hidden", "v__hidden"),
        ("2nd", "v_2nd"),
        ("'quoted name'", "v__quoted_name_"),
        ("", "v_"),
    ] {
        let name = ssp::system_connector_name(variable);
        assert_eq!(name, expected, "{variable}");
        assert!(plain_identifier(&name), "{variable} -> {name}");
        assert_eq!(ssp::is_plain_identifier(&name), plain_identifier(&name));
    }
    for not_plain in ["road.elevation", "_x", "1a", "", "a-b", "é"] {
        assert!(!ssp::is_plain_identifier(not_plain), "{not_plain}");
    }
}

/// An .fmu holding only a modelDescription.xml with the given (causality, name) Real variables.
fn description_only_fmu(dir: &Path, id: &str, variables: &[(&str, &str)]) -> PathBuf {
    let scalars: String = variables
        .iter()
        .enumerate()
        .map(|(vr, (causality, name))| {
            format!(
                "<ScalarVariable name=\"{name}\" valueReference=\"{vr}\" causality=\"{causality}\" variability=\"continuous\"><Real{}/></ScalarVariable>",
                if *causality == "input" { " start=\"0\"" } else { "" }
            )
        })
        .collect();
    let xml = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{{0}}">
  <CoSimulation modelIdentifier="{id}"/>
  <DefaultExperiment stepSize="0.002"/>
  <ModelVariables>{scalars}</ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#
    );
    let path = dir.join(format!("{id}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).expect("create"));
    zip.start_file(
        "modelDescription.xml",
        zip::write::SimpleFileOptions::default(),
    )
    .expect("start");
    zip.write_all(xml.as_bytes()).expect("write");
    zip.finish().expect("finish");
    path
}

#[test]
fn connector_names_that_would_collide_are_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    // a's unconnected input gap.width and b's output gap_width both become gap_width
    let a = description_only_fmu(dir.path(), "A", &[("input", "gap.width")]);
    let b = description_only_fmu(dir.path(), "B", &[("output", "gap_width")]);
    let members = vec![("a".to_string(), a.clone()), ("b".to_string(), b)];
    let spec = |members, exposed| ssp::SystemSpec {
        name: "S",
        description: "",
        members,
        exposed: Some(exposed),
        stop_time: 1.0,
    };
    let error = ssp::describe(&spec(&members, "b")).expect_err("a collision");
    assert!(
        matches!(&error, ssp::Error::ConnectorNameClash { first, second, name }
            if [first, second] == ["gap.width", "gap_width"] && name == "gap_width"),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("gap.width") && message.contains("gap_width"),
        "{message}"
    );
    // apart, each is fine, and the step is the members' DefaultExperiment step
    let c = description_only_fmu(dir.path(), "C", &[("output", "gap_height")]);
    let members = vec![("a".to_string(), a), ("c".to_string(), c)];
    let d = ssp::describe(&spec(&members, "c")).expect("described");
    let xml = d.to_xml().expect("xml");
    assert!(
        xml.contains("<ssd:Connector name=\"gap_width\" kind=\"input\">"),
        "{xml}"
    );
    assert!(xml.contains("stepSize=\"0.002\""), "{xml}");
}

#[test]
fn an_older_ssp_naming_its_road_input_road_elevation_still_runs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let older = variant(
        dir.path(),
        "older.ssp",
        |s| s.replace("\"road_elevation\"", "\"road.elevation\""),
        &[],
    );
    let own = run_scenario(&paper_bump(0.5), true).expect("scenario runs");
    let from_older = run_scenario(&with_system(paper_bump(0.5), &older), true).expect("runs");
    assert_same_run(&own, &from_older, "system input named road.elevation");
}
