//! Bad arguments through the C ABI: each answers fmi2Error with a message in
//! logStatusError and leaves the instance's state unchanged (equal serialized FMU state).
#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

mod common;

use common::*;
use fmi2_import::Slave;
use fmi2_sys::*;
use std::ffi::CString;

/// Asserts that `f` is refused with fmi2Error and a message, and changes nothing.
fn refused(
    s: &mut Slave,
    what: &str,
    f: impl FnOnce(Fmi2Component, &fmi2_import::Functions) -> Fmi2Status,
) {
    let before = snapshot(s);
    s.take_log();
    let status = {
        let (c, funcs) = s.raw();
        f(c, funcs)
    };
    let log = s.take_log();
    assert_eq!(status, FMI2_ERROR, "{what}: status {status}, log {log:?}");
    assert!(
        log.iter()
            .any(|r| r.category == "logStatusError" && !r.message.is_empty()),
        "{what}: no error message in {log:?}"
    );
    assert_eq!(before, snapshot(s), "{what}: the instance's state changed");
}

/// The variables of one FMU the shared cases aim at.
struct Targets {
    /// a Real input
    input: u32,
    /// a second Real input (the NaN is put in the second of two values)
    other_input: u32,
    /// a Real output
    output: u32,
    /// a fixed Real parameter, where it has one
    fixed: Option<u32>,
    /// a variable that is not Real
    not_real: u32,
    /// whether it declares canInterpolateInputs
    takes_derivatives: bool,
}

/// The bad arguments every FMU of the layer must refuse alike, on an instance that has taken
/// one step from 0 (so its time is 1e-3); returns how many were checked.
fn shared_cases(s: &mut Slave, t: &Targets) -> usize {
    let one = [1.0f64];
    let (input, output) = (t.input, t.output);
    let mut cases = 0;
    // SAFETY (all closures below): the pointers are either valid or deliberately NULL, which
    // the FMU must detect before reading.
    let mut check =
        |what: &str, f: &dyn Fn(Fmi2Component, &fmi2_import::Functions) -> Fmi2Status| {
            refused(s, what, f);
            cases += 1;
        };
    check("NULL value-reference array", &|c, f| unsafe {
        (f.set_real)(c, std::ptr::null(), 1, one.as_ptr())
    });
    check("NULL value array", &|c, f| unsafe {
        (f.set_real)(c, &input, 1, std::ptr::null())
    });
    check("NULL output array", &|c, f| unsafe {
        (f.get_real)(c, &output, 1, std::ptr::null_mut())
    });
    check("unknown value reference (set)", &|c, f| unsafe {
        (f.set_real)(c, &9999, 1, one.as_ptr())
    });
    check("unknown value reference (get)", &|c, f| unsafe {
        let mut buffer = [0.0f64; 2];
        (f.get_real)(c, [output, 9999].as_ptr(), 2, buffer.as_mut_ptr())
    });
    check(
        "a variable of another type through fmi2SetReal",
        &|c, f| unsafe { (f.set_real)(c, &t.not_real, 1, one.as_ptr()) },
    );
    check("NaN input", &|c, f| unsafe {
        (f.set_real)(c, &input, 1, &f64::NAN)
    });
    check("infinite input", &|c, f| unsafe {
        (f.set_real)(c, &input, 1, &f64::NEG_INFINITY)
    });
    check("NaN in the second of two values", &|c, f| unsafe {
        (f.set_real)(
            c,
            [input, t.other_input].as_ptr(),
            2,
            [0.01, f64::NAN].as_ptr(),
        )
    });
    if let Some(fixed) = t.fixed {
        check("fixed parameter after initialisation", &|c, f| unsafe {
            (f.set_real)(c, &fixed, 1, [500.0].as_ptr())
        });
    }
    check("an output set", &|c, f| unsafe {
        (f.set_real)(c, &output, 1, one.as_ptr())
    });
    check("zero communication step", &|c, f| unsafe {
        (f.do_step)(c, 1e-3, 0.0, FMI2_TRUE)
    });
    check("negative communication step", &|c, f| unsafe {
        (f.do_step)(c, 1e-3, -1e-3, FMI2_TRUE)
    });
    check("NaN communication step", &|c, f| unsafe {
        (f.do_step)(c, 1e-3, f64::NAN, FMI2_TRUE)
    });
    check("infinite communication step", &|c, f| unsafe {
        (f.do_step)(c, 1e-3, f64::INFINITY, FMI2_TRUE)
    });
    check("communication point in the past", &|c, f| unsafe {
        (f.do_step)(c, 0.0, 1e-3, FMI2_TRUE)
    });
    check("communication point in the future", &|c, f| unsafe {
        (f.do_step)(c, 0.5, 1e-3, FMI2_TRUE)
    });
    check("NaN communication point", &|c, f| unsafe {
        (f.do_step)(c, f64::NAN, 1e-3, FMI2_TRUE)
    });
    check("unknown log category", &|c, f| unsafe {
        let name = CString::new("logNoSuchThing").unwrap();
        (f.set_debug_logging)(c, FMI2_TRUE, 1, [name.as_ptr()].as_ptr())
    });
    check("NULL category list", &|c, f| unsafe {
        (f.set_debug_logging)(c, FMI2_TRUE, 1, std::ptr::null())
    });
    check("NULL FMU-state out-pointer", &|c, f| unsafe {
        (f.get_fmu_state)(c, std::ptr::null_mut())
    });
    check("foreign FMU-state pointer (set)", &|c, f| unsafe {
        (f.set_fmu_state)(c, 0x1234 as Fmi2FmuState)
    });
    check("foreign FMU-state pointer (free)", &|c, f| unsafe {
        let mut p = 0x1234 as Fmi2FmuState;
        (f.free_fmu_state)(c, &mut p)
    });
    check(
        "foreign FMU-state pointer (serialize size)",
        &|c, f| unsafe {
            let mut n = 0usize;
            (f.serialized_fmu_state_size)(c, 0x1234 as Fmi2FmuState, &mut n)
        },
    );
    if t.takes_derivatives {
        check("derivative of an output", &|c, f| unsafe {
            (f.set_real_input_derivatives)(c, &output, 1, [1].as_ptr(), one.as_ptr())
        });
        check("derivative of order 0", &|c, f| unsafe {
            (f.set_real_input_derivatives)(c, &input, 1, [0].as_ptr(), one.as_ptr())
        });
        check("NaN input derivative", &|c, f| unsafe {
            (f.set_real_input_derivatives)(c, &input, 1, [1].as_ptr(), &f64::NAN)
        });
    } else {
        check(
            "input derivatives, which it declares it cannot take",
            &|c, f| unsafe {
                (f.set_real_input_derivatives)(c, &input, 1, [1].as_ptr(), one.as_ptr())
            },
        );
    }
    check("NULL status out-pointer", &|c, f| unsafe {
        (f.get_real_status)(c, FMI2_LAST_SUCCESSFUL_TIME, std::ptr::null_mut())
    });
    cases
}

fn stepped_once(model_identifier: &str) -> (fmi2_import::Fmu, Slave) {
    let fmu = fmi2_import::Fmu::load(
        &active_suspension::package::fmu_path(model_identifier).expect("our FMUs are written"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut s = fmu.instantiate("bad", true).unwrap();
    s.setup_experiment(None, 0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    s.exit_initialization_mode().unwrap();
    s.do_step(0.0, 1e-3).unwrap();
    (fmu, s)
}

#[test]
fn bad_arguments_are_refused_with_a_message_and_change_nothing() {
    let (fmu, mut s) = stepped_once("QuarterCarPlant");
    let theta = vr(&fmu, "hydraulic_scale");
    let mut cases = shared_cases(
        &mut s,
        &Targets {
            input: vr(&fmu, "road.elevation"),
            other_input: vr(&fmu, "valve.current"),
            output: vr(&fmu, "body.position"),
            fixed: Some(vr(&fmu, "sprung_mass")),
            not_real: vr(&fmu, "actuator_enabled"),
            takes_derivatives: true,
        },
    );
    // SAFETY: valid pointers to one element each.
    refused(
        &mut s,
        "tunable parameter below its minimum",
        |c, f| unsafe { (f.set_real)(c, &theta, 1, [0.0].as_ptr()) },
    );
    refused(&mut s, "tunable parameter NaN", |c, f| unsafe {
        (f.set_real)(c, &theta, 1, &f64::NAN)
    });
    cases += 2;
    assert_eq!(cases, 30);
    // The instance is still usable after all of that.
    s.do_step(1e-3, 1e-3).unwrap();
}

#[test]
fn a_null_component_is_refused_without_a_crash() {
    let fmu = plant();
    let f = fmu.functions();
    // SAFETY: NULL is the documented invalid component; the FMU must check it.
    unsafe {
        assert_eq!(
            (f.do_step)(std::ptr::null_mut(), 0.0, 1e-3, FMI2_TRUE),
            FMI2_ERROR
        );
        assert_eq!(
            (f.get_real)(
                std::ptr::null_mut(),
                std::ptr::null(),
                0,
                std::ptr::null_mut()
            ),
            FMI2_ERROR
        );
        assert_eq!((f.reset)(std::ptr::null_mut()), FMI2_ERROR);
        (f.free_instance)(std::ptr::null_mut());
    }
}

#[test]
fn instantiate_refuses_a_wrong_guid_and_a_wrong_interface_with_a_message() {
    let fmu = plant();
    assert!(fmu.instantiate("x", false).is_ok(), "the right GUID works");
    let f = fmu.functions();
    let name = CString::new("x").unwrap();
    let guid = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    let right_guid = CString::new(fmu.description.guid.clone()).unwrap();
    let callbacks = Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    // SAFETY: valid strings and callbacks; a NULL result is the expected refusal.
    unsafe {
        let c = (f.instantiate)(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            FMI2_FALSE,
            FMI2_FALSE,
        );
        assert!(c.is_null(), "wrong GUID must be refused");
        let c = (f.instantiate)(
            name.as_ptr(),
            FMI2_MODEL_EXCHANGE,
            right_guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            FMI2_FALSE,
            FMI2_FALSE,
        );
        assert!(c.is_null(), "Model Exchange must be refused");
        let c = (f.instantiate)(
            std::ptr::null(),
            FMI2_CO_SIMULATION,
            right_guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            FMI2_FALSE,
            FMI2_FALSE,
        );
        assert!(c.is_null(), "a NULL instance name must be refused");
        let c = (f.instantiate)(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            right_guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            FMI2_FALSE,
            FMI2_FALSE,
        );
        assert!(c.is_null(), "NULL callbacks must be refused");
    }
}

#[test]
fn wrong_guid_through_the_importer_carries_the_fmu_message() {
    // The importer passes the GUID of the description it read; tampering with it shows the
    // message the FMU logs.
    let mut tampered = plant();
    tampered.description.guid = "{not-the-guid}".into();
    let err = tampered
        .instantiate("x", false)
        .err()
        .expect("must be refused");
    let text = err.to_string();
    assert!(
        text.contains("GUID") && text.contains("{not-the-guid}"),
        "{text}"
    );
}

#[test]
fn exit_initialization_refuses_an_inconsistent_parameter_set_and_stays_usable() {
    let fmu = plant();
    let mut s = fmu.instantiate("init", false).unwrap();
    s.setup_experiment(None, 0.0, None).unwrap();
    s.set_real(&[vr(&fmu, "initial_spool_position")], &[0.5])
        .unwrap();
    s.enter_initialization_mode().unwrap();
    let err = s
        .exit_initialization_mode()
        .expect_err("spool beyond its stop");
    assert!(err.to_string().contains("initial_spool_position"), "{err}");
    // Fix the parameter (allowed in initialisation mode) and go on.
    s.set_real(&[vr(&fmu, "initial_spool_position")], &[0.005])
        .unwrap();
    s.exit_initialization_mode().unwrap();
    s.do_step(0.0, 1e-3).unwrap();
}

/// The same bad arguments on the controller FMU, which shares the layer but has its own
/// variables, plus its enumeration after initialisation.
#[test]
fn controller_bad_arguments_are_refused_with_a_message_and_change_nothing() {
    let (fmu, mut s) = stepped_once("FuzzySmcController");
    let preset = vr(&fmu, "preset");
    let mut cases = shared_cases(
        &mut s,
        &Targets {
            input: vr(&fmu, "body.position"),
            other_input: vr(&fmu, "actuator.pressure"),
            output: vr(&fmu, "valve.current"),
            fixed: Some(vr(&fmu, "adaptation.rho")),
            not_real: vr(&fmu, "command_override.enabled"),
            takes_derivatives: false,
        },
    );
    // SAFETY: a valid pointer to one element.
    refused(&mut s, "preset after initialisation", |c, f| unsafe {
        (f.set_integer)(c, &preset, 1, [2].as_ptr())
    });
    cases += 1;
    assert_eq!(cases, 27);
    s.do_step(1e-3, 1e-3).unwrap();
}

/// The same bad arguments on the measures FMU (it has no parameter to set after initialisation).
#[test]
fn measures_bad_arguments_are_refused_with_a_message_and_change_nothing() {
    let (fmu, mut s) = stepped_once("SuspensionMeasures");
    let cases = shared_cases(
        &mut s,
        &Targets {
            input: vr(&fmu, "body.acceleration"),
            other_input: vr(&fmu, "tyre.deflection"),
            output: vr(&fmu, "rms_body_acceleration"),
            // it has no parameters: the vehicle's come through the plant's outputs
            fixed: None,
            not_real: vr(&fmu, "samples"),
            takes_derivatives: false,
        },
    );
    assert_eq!(cases, 25);
    s.do_step(1e-3, 1e-3).unwrap();
}

/// Parameters out of range before initialisation are refused too; an enumeration outside its
/// items is one of them.
#[test]
fn controller_parameters_out_of_range_are_refused_before_initialisation() {
    let fmu = fmi2_import::Fmu::load(
        &active_suspension::package::fmu_path("FuzzySmcController").expect("our FMUs are written"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut s = fmu.instantiate("range", true).unwrap();
    let preset = vr(&fmu, "preset");
    let count = vr(&fmu, "rules.count");
    let ratio = vr(&fmu, "pressure_command_ratio");
    // SAFETY (all closures below): valid pointers to one element each.
    refused(&mut s, "preset 7", |c, f| unsafe {
        (f.set_integer)(c, &preset, 1, [7].as_ptr())
    });
    refused(&mut s, "rules.count 8", |c, f| unsafe {
        (f.set_integer)(c, &count, 1, [8].as_ptr())
    });
    refused(&mut s, "pressure_command_ratio 1.5", |c, f| unsafe {
        (f.set_real)(c, &ratio, 1, [1.5].as_ptr())
    });
}
