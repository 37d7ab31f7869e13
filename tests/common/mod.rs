//! Shared by the integration tests: the packaged FMUs and small drivers.
#![allow(dead_code)]
#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

use active_suspension::package::fmu_path;
use fmi2_import::{Fmu, Slave};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The plant FMU this build carries, written on first use (active_suspension::package).
pub fn plant() -> Fmu {
    let path = fmu_path("QuarterCarPlant").expect("our FMUs are written");
    Fmu::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

pub fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.variable(name).unwrap_or_else(|e| panic!("{e}")).0
}

/// An instance in StepComplete, with boolean/real parameters set before initialisation.
pub fn initialized(fmu: &Fmu, name: &str, reals: &[(&str, f64)], bools: &[(&str, bool)]) -> Slave {
    let mut s = fmu
        .instantiate(name, false)
        .unwrap_or_else(|e| panic!("{e}"));
    s.setup_experiment(None, 0.0, None).unwrap();
    for (n, v) in reals {
        s.set_real(&[vr(fmu, n)], &[*v])
            .unwrap_or_else(|e| panic!("{e}"));
    }
    for (n, v) in bools {
        s.set_boolean(&[vr(fmu, n)], &[*v])
            .unwrap_or_else(|e| panic!("{e}"));
    }
    s.enter_initialization_mode().unwrap();
    s.exit_initialization_mode()
        .unwrap_or_else(|e| panic!("{e}"));
    s
}

/// The paper-bump road (docs/model.md, roads).
pub fn paper_bump(t: f64) -> f64 {
    if (t > 0.2 && t < 0.75) || (t > 1.5 && t < 2.1) {
        0.02 * (1.0 - (0.3 * std::f64::consts::PI * t).sin())
    } else {
        0.0
    }
}

/// Runs `steps` communication steps of size `h`, setting the road from `road(t)`, and returns
/// the named outputs after every step.
pub fn run(
    fmu: &Fmu,
    s: &mut Slave,
    t0: f64,
    h: f64,
    steps: usize,
    road: impl Fn(f64) -> f64,
    outputs: &[&str],
) -> Vec<Vec<f64>> {
    let road_vr = vr(fmu, "road.elevation");
    let out_vrs: Vec<u32> = outputs.iter().map(|n| vr(fmu, n)).collect();
    let mut rows = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = t0 + k as f64 * h;
        s.set_real(&[road_vr], &[road(t)]).unwrap();
        s.do_step(t, h).unwrap_or_else(|e| panic!("{e}"));
        let mut values = vec![0.0; out_vrs.len()];
        s.get_real(&out_vrs, &mut values).unwrap();
        rows.push(values);
    }
    rows
}

/// The serialized FMU state: equal bytes mean equal observable state.
pub fn snapshot(s: &mut Slave) -> Vec<u8> {
    let state = s.get_state().unwrap();
    let bytes = s.serialize_state(&state).unwrap();
    s.free_state(state).unwrap();
    bytes
}

/// The packaged FMU of `model`, written on first use.
pub fn packaged(model: &str) -> PathBuf {
    let path = fmu_path(model).expect("our FMUs are written");
    assert!(
        path.is_file(),
        "{} is missing: run `cargo run --release -- package` first (scripts/test does)",
        path.display()
    );
    path
}

/// The entries of a zip archive (an FMU, an SSP), names and contents, in order.
pub fn entries(archive: &Path) -> Vec<(String, Vec<u8>)> {
    let file = std::fs::File::open(archive).expect("open the archive");
    let mut zip = zip::ZipArchive::new(file).expect("the archive is a zip");
    (0..zip.len())
        .map(|i| {
            let mut entry = zip.by_index(i).expect("entry");
            let name = entry.name().expect("entry name").to_string();
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes).expect("read entry");
            (name, bytes)
        })
        .collect()
}

pub fn write_zip(path: &Path, entries: &[(String, Vec<u8>)]) {
    let file = std::fs::File::create(path).expect("create zip");
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options).expect("start entry");
        zip.write_all(bytes).expect("write entry");
    }
    zip.finish().expect("finish zip");
}

/// A copy of the packaged plant with its entries changed by `edit`, written to `dir/name`.
pub fn plant_variant(
    dir: &Path,
    name: &str,
    edit: impl FnOnce(&mut Vec<(String, Vec<u8>)>),
) -> PathBuf {
    let mut e = entries(&packaged("QuarterCarPlant"));
    edit(&mut e);
    let path = dir.join(name);
    write_zip(&path, &e);
    path
}

/// A copy of the packaged plant whose modelDescription.xml is `edit` of the original.
pub fn plant_with_description(
    dir: &Path,
    name: &str,
    edit: impl FnOnce(&str) -> String,
) -> PathBuf {
    plant_variant(dir, name, |e| {
        let md = e
            .iter_mut()
            .find(|(n, _)| n == "modelDescription.xml")
            .expect("modelDescription.xml in the packaged FMU");
        let xml = String::from_utf8(md.1.clone()).expect("UTF-8 description");
        md.1 = edit(&xml).into_bytes();
    })
}
