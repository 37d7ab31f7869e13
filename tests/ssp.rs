//! The master running SSP archives: ours (`target/fmu/ActiveSuspension.ssp`, written by
//! `cargo run --release -- package`) against the same system from a scenario file, parameter
//! bindings against the same parameters set by a scenario, and variants of our SSD that this
//! master cannot run faithfully, each refused with a message naming what it does not support.

use active_suspension::master::Results;
use active_suspension::scenario::{ParameterValue, Scenario};
use active_suspension::ssp::{self, ssd::SystemStructureDescription, LoadedSystem};
use active_suspension::system::run_scenario;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

fn packaged_ssp() -> PathBuf {
    let path = ssp::ssp_path();
    assert!(
        path.is_file(),
        "{} is missing: run `cargo run --release -- package` first (scripts/test does)",
        path.display()
    );
    path
}

fn paper_bump(seconds: f64) -> Scenario {
    let mut s = Scenario::load(&active_suspension::scenario::find("paper-bump").expect("found"))
        .expect("paper-bump loads");
    s.duration = seconds;
    s
}

fn with_system(mut s: Scenario, ssp: &Path) -> Scenario {
    s.fmus.system = Some(ssp.to_path_buf());
    s
}

fn entries(archive: &Path) -> Vec<(String, Vec<u8>)> {
    let mut zip =
        zip::ZipArchive::new(std::fs::File::open(archive).expect("open")).expect("a zip archive");
    (0..zip.len())
        .map(|i| {
            let mut e = zip.by_index(i).expect("entry");
            let name = e.name().expect("name").to_string();
            let mut bytes = Vec::new();
            e.read_to_end(&mut bytes).expect("read");
            (name, bytes)
        })
        .collect()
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
    assert_eq!(inputs, ["road.elevation"]);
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
        Err(e) => e,
        Ok(system) => match system.run(&paper_bump(0.01)) {
            Err(f) => f.message,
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
            Box::new(|s: String| {
                s.replacen(
                    "<ssd:Connector name=\"road.elevation\" kind=\"input\">",
                    "<ssd:Connector name=\"wind\" kind=\"input\"><ssc:Real/></ssd:Connector>\n      <ssd:Connector name=\"road.elevation\" kind=\"input\">",
                    1,
                )
                .replacen(
                    "startConnector=\"road.elevation\" endElement=\"plant\"",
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
