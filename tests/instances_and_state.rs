//! Instances are independent, and FMU states (in memory and serialized) restore a run to the
//! bit.
#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

mod common;

use common::*;
use fmi2_import::Fmu;

const OUTPUTS: &[&str] = &[
    "body.position",
    "body.velocity",
    "body.acceleration",
    "wheel.position",
    "wheel.velocity",
    "actuator.pressure",
    "valve.position",
    "tyre.deflection",
];

fn bits(rows: &[Vec<f64>]) -> Vec<Vec<u64>> {
    rows.iter()
        .map(|r| r.iter().map(|v| v.to_bits()).collect())
        .collect()
}

fn active_road(t: f64) -> f64 {
    paper_bump(t) + 0.002 * (2.0 * std::f64::consts::PI * 3.0 * t).sin()
}

#[test]
fn two_instances_in_one_process_are_independent_and_identical() {
    let fmu = plant();
    let mut a = initialized(&fmu, "a", &[], &[]);
    let mut b = initialized(&fmu, "b", &[], &[]);
    let current = vr(&fmu, "valve.current");
    a.set_real(&[current], &[2.0]).unwrap();
    b.set_real(&[current], &[2.0]).unwrap();
    // Interleave the two runs step by step; a third instance with other inputs runs between
    // them and must not disturb either.
    let mut other = initialized(&fmu, "other", &[("hydraulic_scale", 2.0)], &[]);
    let mut rows_a = Vec::new();
    let mut rows_b = Vec::new();
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        rows_a.extend(run(&fmu, &mut a, t, 1e-3, 1, active_road, OUTPUTS));
        rows_b.extend(run(&fmu, &mut b, t, 1e-3, 1, active_road, OUTPUTS));
        run(&fmu, &mut other, t, 1e-3, 1, |t| -active_road(t), OUTPUTS);
    }
    assert_eq!(bits(&rows_a), bits(&rows_b));
    assert!(
        rows_a.iter().any(|r| r[0].abs() > 1e-3),
        "the run must actually move"
    );
}

#[test]
fn fmu_state_restores_the_rest_of_a_run_bit_for_bit() {
    let fmu = plant();
    let mut s = initialized(&fmu, "state", &[], &[]);
    s.set_real(&[vr(&fmu, "valve.current")], &[3.0]).unwrap();
    run(&fmu, &mut s, 0.0, 1e-3, 500, active_road, OUTPUTS);
    let saved = s.get_state().unwrap();
    let serialized = s.serialize_state(&saved).unwrap();
    let reference = run(&fmu, &mut s, 0.5, 1e-3, 1500, active_road, OUTPUTS);

    // Back in the same instance, from memory.
    s.set_state(&saved).unwrap();
    let again = run(&fmu, &mut s, 0.5, 1e-3, 1500, active_road, OUTPUTS);
    assert_eq!(bits(&reference), bits(&again), "fmi2SetFMUstate");

    // In a fresh instance, from the serialized bytes.
    let mut fresh = fmu.instantiate("fresh", false).unwrap();
    let restored = fresh.deserialize_state(&serialized).unwrap();
    fresh.set_state(&restored).unwrap();
    let from_bytes = run(&fmu, &mut fresh, 0.5, 1e-3, 1500, active_road, OUTPUTS);
    assert_eq!(
        bits(&reference),
        bits(&from_bytes),
        "fmi2DeSerializeFMUstate"
    );

    // The round trip itself is exact.
    let state = fresh.deserialize_state(&serialized).unwrap();
    assert_eq!(fresh.serialize_state(&state).unwrap(), serialized);
    s.free_state(saved).unwrap();
}

#[test]
fn damaged_or_foreign_serialized_states_are_refused() {
    let fmu = plant();
    let mut s = initialized(&fmu, "deser", &[], &[]);
    run(&fmu, &mut s, 0.0, 1e-3, 10, paper_bump, OUTPUTS);
    let state = s.get_state().unwrap();
    let good = s.serialize_state(&state).unwrap();
    let before = snapshot(&mut s);
    let mut cases: Vec<(String, Vec<u8>)> = vec![
        ("empty".into(), vec![]),
        ("header only, cut".into(), good[..10].to_vec()),
        ("payload truncated".into(), good[..good.len() - 1].to_vec()),
        ("one byte appended".into(), [good.clone(), vec![0]].concat()),
        (
            "random bytes".into(),
            (0..good.len()).map(|i| (i * 7919 % 251) as u8).collect(),
        ),
    ];
    for i in (0..good.len()).step_by(3) {
        let mut flipped = good.clone();
        flipped[i] ^= 0x5a;
        cases.push((format!("byte {i} flipped"), flipped));
    }
    let mut other_guid = good.clone();
    other_guid[10] ^= 1;
    cases.push(("GUID hash of another FMU".into(), other_guid));
    for (what, bytes) in &cases {
        let err = s.deserialize_state(bytes).err();
        assert!(err.is_some(), "{what} was accepted");
    }
    assert_eq!(
        before,
        snapshot(&mut s),
        "a refused state changed the instance"
    );
    assert!(cases.len() > 50);
}

#[test]
fn threads_stepping_their_own_instances_match_a_serial_run() {
    let fmu = std::sync::Arc::new(plant());
    let run_one = |fmu: &fmi2_import::Fmu, seed: usize| {
        let mut s = initialized(
            fmu,
            &format!("t{seed}"),
            &[("hydraulic_scale", 0.5 + seed as f64 * 0.25)],
            &[],
        );
        s.set_real(&[vr(fmu, "valve.current")], &[seed as f64])
            .unwrap();
        bits(&run(
            fmu,
            &mut s,
            0.0,
            1e-3,
            1000,
            |t| active_road(t) * (1.0 + seed as f64),
            OUTPUTS,
        ))
    };
    let serial: Vec<_> = (0..4).map(|k| run_one(&fmu, k)).collect();
    let threads: Vec<_> = (0..4)
        .map(|k| {
            let fmu = fmu.clone();
            std::thread::spawn(move || run_one(&fmu, k))
        })
        .collect();
    let parallel: Vec<_> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    assert_eq!(serial, parallel);
}

/// 1000 instances of each FMU alive in one process at once, each with its own parameters and
/// inputs, stepped in an interleaved order; every one ends exactly where the same instance run
/// alone ends. Then the controller's instances on 4 threads give the same bits as serially.
#[test]
fn a_thousand_instances_of_each_fmu_live_side_by_side() {
    const N: usize = 1000;
    const STEPS: usize = 20;
    let plant = plant();
    let controller = Fmu::load(
        &active_suspension::package::fmu_path("FuzzySmcController").expect("our FMUs are written"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let road = vr(&plant, "road.elevation");
    let body = vr(&plant, "body.position");
    let x1 = vr(&controller, "body.position");
    let u = vr(&controller, "valve.current");
    let plant_alone = |k: usize| {
        let mut s = initialized(
            &plant,
            "alone",
            &[("hydraulic_scale", 0.5 + k as f64 * 1e-3)],
            &[],
        );
        for step in 0..STEPS {
            s.set_real(&[road], &[1e-3 * (k % 7) as f64]).unwrap();
            s.do_step(step as f64 * 1e-3, 1e-3).unwrap();
        }
        let mut v = [0.0];
        s.get_real(&[body], &mut v).unwrap();
        v[0].to_bits()
    };
    let controller_alone = |fmu: &Fmu, k: usize| {
        let mut s = initialized(fmu, "alone", &[], &[]);
        for step in 0..STEPS {
            s.set_real(&[x1], &[1e-4 * k as f64 * (step as f64).cos()])
                .unwrap();
            s.do_step(step as f64 * 1e-3, 1e-3).unwrap();
        }
        let mut v = [0.0];
        s.get_real(&[u], &mut v).unwrap();
        v[0].to_bits()
    };
    let mut plants: Vec<_> = (0..N)
        .map(|k| {
            initialized(
                &plant,
                &format!("p{k}"),
                &[("hydraulic_scale", 0.5 + k as f64 * 1e-3)],
                &[],
            )
        })
        .collect();
    let mut controllers: Vec<_> = (0..N)
        .map(|k| initialized(&controller, &format!("c{k}"), &[], &[]))
        .collect();
    for step in 0..STEPS {
        // a different interleaving at every step
        for j in 0..N {
            let k = (j * 7919 + step * 31) % N;
            plants[k]
                .set_real(&[road], &[1e-3 * (k % 7) as f64])
                .unwrap();
            plants[k].do_step(step as f64 * 1e-3, 1e-3).unwrap();
            controllers[k]
                .set_real(&[x1], &[1e-4 * k as f64 * (step as f64).cos()])
                .unwrap();
            controllers[k].do_step(step as f64 * 1e-3, 1e-3).unwrap();
        }
    }
    for k in [0, 1, 499, 998, 999] {
        let mut v = [0.0];
        plants[k].get_real(&[body], &mut v).unwrap();
        assert_eq!(v[0].to_bits(), plant_alone(k), "plant instance {k}");
        controllers[k].get_real(&[u], &mut v).unwrap();
        assert_eq!(
            v[0].to_bits(),
            controller_alone(&controller, k),
            "controller instance {k}"
        );
    }
    drop(plants);
    drop(controllers);

    let controller = std::sync::Arc::new(controller);
    let serial: Vec<u64> = (0..4)
        .map(|k| controller_alone(&controller, k * 100))
        .collect();
    let threads: Vec<_> = (0..4)
        .map(|k| {
            let fmu = controller.clone();
            std::thread::spawn(move || {
                let mut s = initialized(&fmu, "thread", &[], &[]);
                let x1 = vr(&fmu, "body.position");
                let u = vr(&fmu, "valve.current");
                for step in 0..STEPS {
                    s.set_real(&[x1], &[1e-4 * (k * 100) as f64 * (step as f64).cos()])
                        .unwrap();
                    s.do_step(step as f64 * 1e-3, 1e-3).unwrap();
                }
                let mut v = [0.0];
                s.get_real(&[u], &mut v).unwrap();
                v[0].to_bits()
            })
        })
        .collect();
    let parallel: Vec<u64> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    assert_eq!(serial, parallel);
}

/// An instance keeps its FMU's unpacked files (the folder of its fmuResourceLocation) after the
/// `Fmu` is dropped, until the last instance is freed: an FMU may read its resources at any
/// call, and a run drops the loaded FMU once its instances are made.
#[test]
fn instances_keep_the_unpacked_files_until_the_last_is_freed() {
    let fmu = plant();
    let location = fmu.resource_location().to_string();
    let root = std::path::Path::new(location.strip_prefix("file://").expect("a file URI"))
        .parent()
        .expect("resources/ inside the unpacked FMU")
        .to_path_buf();
    let description = root.join("modelDescription.xml");
    assert!(description.is_file(), "{} unpacked", description.display());
    let a = fmu.instantiate("a", false).unwrap();
    let b = fmu.instantiate("b", false).unwrap();
    drop(fmu);
    assert!(description.is_file(), "the files outlive the Fmu");
    drop(a);
    assert!(description.is_file(), "and the first instance");
    drop(b);
    assert!(!root.exists(), "removed with the last instance");
}
