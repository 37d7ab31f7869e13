//! Instantiate-step-free loops over both packaged FMUs, for a memory checker:
//! `valgrind --leak-check=full --error-exitcode=1 target/release/examples/lifecycle`
//! (scripts/test runs it). Every path that allocates in the FMUs is taken: instances, steps,
//! refused calls with their messages, FMU states in memory and serialized, reset, free.

use active_suspension::package::fmu_path;
use fmi2_import::Fmu;

fn main() -> Result<(), String> {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(10);
    let mut steps = 0u64;
    for id in [
        "QuarterCarPlant",
        "FuzzySmcController",
        "SuspensionMeasures",
    ] {
        let fmu =
            Fmu::load(&fmu_path(id).expect("our FMUs are written")).map_err(|e| e.to_string())?;
        let outputs: Vec<u32> = fmu
            .description
            .variables()
            .iter()
            .filter(|v| {
                v.causality == fmi2_description::Causality::Output
                    && v.kind() == Some(fmi2_description::ValueKind::Real)
            })
            .map(|v| v.value_reference)
            .collect();
        for round in 0..rounds {
            let mut s = fmu
                .instantiate(&format!("{id}-{round}"), true)
                .map_err(|e| e.to_string())?;
            s.setup_experiment(None, 0.0, Some(1.0))
                .map_err(|e| e.to_string())?;
            s.enter_initialization_mode().map_err(|e| e.to_string())?;
            s.exit_initialization_mode().map_err(|e| e.to_string())?;
            let first_input = fmu
                .names_with_causality(fmi2_description::Causality::Input)
                .first()
                .and_then(|n| fmu.variable(n).ok())
                .map(|v| v.0);
            let mut values = vec![0.0; outputs.len()];
            for k in 0..50 {
                let t = k as f64 * 1e-3;
                if let Some(vr) = first_input {
                    s.set_real(&[vr], &[0.01 * (k as f64).sin()])
                        .map_err(|e| e.to_string())?;
                    // a refused call: its message is allocated and delivered
                    let _ = s.set_real(&[vr], &[f64::NAN]);
                }
                s.do_step(t, 1e-3).map_err(|e| e.to_string())?;
                s.get_real(&outputs, &mut values)
                    .map_err(|e| e.to_string())?;
                steps += 1;
            }
            let state = s.get_state().map_err(|e| e.to_string())?;
            let bytes = s.serialize_state(&state).map_err(|e| e.to_string())?;
            let copy = s.deserialize_state(&bytes).map_err(|e| e.to_string())?;
            s.set_state(&copy).map_err(|e| e.to_string())?;
            s.free_state(copy).map_err(|e| e.to_string())?;
            // a damaged state is refused
            let _ = s.deserialize_state(&bytes[..bytes.len() / 2]);
            s.free_state(state).map_err(|e| e.to_string())?;
            s.terminate().map_err(|e| e.to_string())?;
            s.reset().map_err(|e| e.to_string())?;
            let _ = s.take_log();
        }
    }
    println!("lifecycle: {rounds} rounds per FMU, {steps} steps");
    Ok(())
}
