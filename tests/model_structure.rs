//! The ModelStructure of the packaged FMU against its behaviour: perturbing an input at a
//! communication point (no step taken) must change exactly the outputs whose declared
//! dependencies name that input.
#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

mod common;

use common::*;
use fmi2_description::Causality;

#[test]
fn direct_feedthrough_is_exactly_what_the_description_declares() {
    let fmu = plant();
    let md = &fmu.description;
    let vars = md.variables();
    let outputs = md
        .model_structure
        .outputs
        .as_ref()
        .expect("Outputs declared");
    let mut s = initialized(&fmu, "structure", &[], &[]);
    s.set_real(&[vr(&fmu, "valve.current")], &[4.0]).unwrap();
    run(&fmu, &mut s, 0.0, 1e-3, 300, paper_bump, &[]);
    let output_vrs: Vec<u32> = outputs
        .unknowns
        .iter()
        .map(|u| vars[u.index - 1].value_reference)
        .collect();
    let read = |s: &mut fmi2_import::Slave| {
        let mut v = vec![0.0; output_vrs.len()];
        s.get_real(&output_vrs, &mut v).unwrap();
        v
    };
    for (input_index, input) in vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Input)
    {
        let before = read(&mut s);
        let mut original = [0.0];
        s.get_real(&[input.value_reference], &mut original).unwrap();
        s.set_real(&[input.value_reference], &[original[0] + 0.01])
            .unwrap();
        let after = read(&mut s);
        s.set_real(&[input.value_reference], &original).unwrap();
        for (k, unknown) in outputs.unknowns.iter().enumerate() {
            let declared = unknown
                .dependency_indices()
                .map(|d| d.unwrap().contains(&(input_index + 1)))
                .unwrap_or(true);
            let changed = before[k] != after[k];
            assert_eq!(
                changed,
                declared,
                "{} after changing {}: changed {changed}, declared dependent {declared}",
                vars[unknown.index - 1].name,
                input.name
            );
        }
    }
}
