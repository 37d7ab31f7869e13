//! `FuzzySmcController`: the FMU. The control law is in [`control_law`], the design check in
//! [`design`]; this file maps the FMU's variables (generated from
//! `modelDescription/FuzzySmcController.xml`) onto them.

pub mod control_law;
pub mod design;

mod generated {
    // Generated code is regular rather than idiomatic (empty structs, one-arm matches).
    #![allow(clippy::derivable_impls, clippy::match_single_binding)]
    include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
}
pub use generated::*;

use control_law::{
    Command, Controller, Design, Internal, Measurement, Nominal, RuleBase, Switching, Tracking,
    MAX_RULES,
};
use design::{SurfaceCheck, SurfaceDesign};
use fmi2_export::{Experiment, Model, ModelLog, Step, StepFailure};
use serde::{Deserialize, Serialize};

/// Inputs beyond these magnitudes are physically meaningless for a quarter car; they are
/// clamped (with a warning) so that no finite input can overflow the control law.
const PLAUSIBLE_POSITION: f64 = 1e3; // m
const PLAUSIBLE_VELOCITY: f64 = 1e3; // m/s
const PLAUSIBLE_PRESSURE: f64 = 1e12; // Pa

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FuzzySmc {
    /// None before initialisation.
    controller: Option<Controller>,
    internal: Internal,
    inputs_clamped: bool,
    /// The command of the last output refresh and what it was computed from: the step that
    /// follows at the same point starts from it instead of evaluating the law again.
    #[serde(skip)]
    evaluated: Option<Evaluated>,
}

#[derive(Debug, Clone, Copy)]
struct Evaluated {
    x: Measurement,
    internal: Internal,
    command: Command,
}

/// Bit for bit (0.0 and -0.0 differ, NaN never matches): a reused command is exactly the one
/// an evaluation would give.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

impl Evaluated {
    fn matches(&self, x: &Measurement, internal: &Internal) -> bool {
        let i = |i: &Internal| [i.filtered_command, i.estimate];
        same_bits(&self.x.values(), &x.values()) && same_bits(&i(&self.internal), &i(internal))
    }
}

impl FuzzySmc {
    /// The law at (x, internal), reusing the last refresh's when it was computed there.
    fn command(&self, controller: &Controller, x: &Measurement) -> Command {
        match &self.evaluated {
            Some(e) if e.matches(x, &self.internal) => e.command,
            _ => controller.evaluate(x, &self.internal),
        }
    }

    pub fn controller(&self) -> Option<&Controller> {
        self.controller.as_ref()
    }

    pub fn internal(&self) -> Internal {
        self.internal
    }
}

fn nominal(p: &Parameters) -> Nominal {
    Nominal {
        m_s: p.nominal_sprung_mass,
        m_u: p.nominal_unsprung_mass,
        k_l: p.nominal_spring_linear_stiffness,
        k_n: p.nominal_spring_cubic_stiffness,
        c_l: p.nominal_damper_linear_coefficient,
        c_s: p.nominal_damper_asymmetric_coefficient,
        c_n: p.nominal_damper_sqrt_coefficient,
        k_t: p.nominal_tyre_stiffness,
        area: p.nominal_piston_area,
        alpha: p.nominal_hydraulic_stiffness,
        beta: p.nominal_leakage_coefficient,
        gamma: p.nominal_flow_gain,
        p_s: p.nominal_supply_pressure,
        tau: p.nominal_spool_time_constant,
        valve_gain: p.nominal_valve_gain,
        x6_max: p.nominal_spool_limit,
    }
}

fn custom_design(p: &Parameters) -> Result<Design, String> {
    let switching = match SwitchingLaw::from_value(p.custom_switching_law) {
        Some(SwitchingLaw::Sign) => Switching::Sign,
        Some(SwitchingLaw::BoundaryLayer) => Switching::BoundaryLayer,
        None => {
            return Err(format!(
                "custom.switching_law = {} is not a SwitchingLaw",
                p.custom_switching_law
            ))
        }
    };
    Ok(Design {
        c1: p.custom_surface_c1,
        c2: p.custom_surface_c2,
        c3: p.custom_surface_c3,
        reaching_gain: p.custom_reaching_gain,
        switching,
        boundary_layer: p.custom_boundary_layer,
        equivalent_control_weight: p.custom_equivalent_control_weight,
        cancel_sqrt_damper: p.custom_cancel_sqrt_damper,
        compensate_spool_lag: p.custom_compensate_spool_lag,
        spool_lag_gain: p.custom_spool_lag_gain,
        limit_current: p.custom_limit_current,
        current_limit: p.custom_current_limit,
        freeze_on_saturation: p.custom_freeze_on_saturation,
        theta_min: p.custom_estimate_min,
        theta_max: p.custom_estimate_max,
    })
}

fn design_in_effect(p: &Parameters) -> Result<Design, String> {
    match Preset::from_value(p.preset) {
        Some(Preset::Comfort) => Ok(Design::COMFORT),
        Some(Preset::Tuned) => Ok(Design::TUNED),
        Some(Preset::Paper) => Ok(Design::PAPER),
        Some(Preset::Custom) => custom_design(p),
        None => Err(format!("preset = {} is not a Preset", p.preset)),
    }
}

fn rule_base(p: &Parameters, nominal: &Nominal) -> Result<RuleBase, String> {
    let centres = [
        p.rule_1_centre,
        p.rule_2_centre,
        p.rule_3_centre,
        p.rule_4_centre,
        p.rule_5_centre,
        p.rule_6_centre,
        p.rule_7_centre,
    ];
    let points = [
        p.rule_1_linearisation_deflection,
        p.rule_2_linearisation_deflection,
        p.rule_3_linearisation_deflection,
        p.rule_4_linearisation_deflection,
        p.rule_5_linearisation_deflection,
        p.rule_6_linearisation_deflection,
        p.rule_7_linearisation_deflection,
    ];
    let count = usize::try_from(p.rules_count)
        .ok()
        .filter(|n| (1..=MAX_RULES).contains(n))
        .ok_or_else(|| format!("rules.count = {} is outside 1..{MAX_RULES}", p.rules_count))?;
    RuleBase::new(&centres[..count], &points[..count], nominal)
}

fn positive(name: &str, value: f64) -> Result<(), String> {
    if value > 0.0 {
        Ok(())
    } else {
        Err(format!("{name} = {value} must be positive"))
    }
}

fn controller_from(p: &Parameters) -> Result<Controller, String> {
    let nominal = nominal(p);
    let design = design_in_effect(p)?;
    for (name, value) in [
        ("nominal.sprung_mass", nominal.m_s),
        ("nominal.unsprung_mass", nominal.m_u),
        ("nominal.piston_area", nominal.area),
        ("nominal.flow_gain", nominal.gamma),
        ("nominal.supply_pressure", nominal.p_s),
        ("nominal.valve_gain", nominal.valve_gain),
        ("nominal.spool_limit", nominal.x6_max),
        ("adaptation.rho", p.adaptation_rho),
        ("command_filter.bandwidth", p.command_filter_bandwidth),
        ("design.estimate_min", design.theta_min),
    ] {
        positive(name, value)?;
    }
    if design.switching == Switching::BoundaryLayer {
        positive("design.boundary_layer", design.boundary_layer)?;
    }
    let eta = design.equivalent_control_weight;
    if !(0.0..=1.0).contains(&eta) {
        return Err(format!(
            "custom.equivalent_control_weight = {eta} is outside [0, 1]"
        ));
    }
    if design.theta_min > design.theta_max {
        return Err(format!(
            "design.estimate_min = {} is above design.estimate_max = {}",
            design.theta_min, design.theta_max
        ));
    }
    let theta0 = p.adaptation_initial_estimate;
    if !(design.theta_min..=design.theta_max).contains(&theta0) {
        return Err(format!(
            "adaptation.initial_estimate = {theta0} is outside the projection bounds [{}, {}]",
            design.theta_min, design.theta_max
        ));
    }
    Ok(Controller {
        rules: rule_base(p, &nominal)?,
        nominal,
        design,
        tracking: Tracking {
            error_decay_rate: p.adaptation_error_decay_rate,
            rho: p.adaptation_rho,
            filter_bandwidth: p.command_filter_bandwidth,
            pressure_command_ratio: p.pressure_command_ratio,
            pressure_override: p
                .command_override_enabled
                .then_some(p.command_override_pressure),
        },
    })
}

fn surface_check(controller: &Controller, road_bound: f64) -> Result<SurfaceCheck, String> {
    let c = &controller.design;
    let n = &controller.nominal;
    SurfaceDesign {
        c1: c.c1,
        c2: c.c2,
        c3: c.c3,
        reaching_gain: c.reaching_gain,
        m_s: n.m_s,
        m_u: n.m_u,
        k_t: n.k_t,
        road_bound,
    }
    .check()
}

fn publish_design(calculated: &mut CalculatedParameters, design: &Design, check: &SurfaceCheck) {
    let c = calculated;
    c.design_surface_c1 = design.c1;
    c.design_surface_c2 = design.c2;
    c.design_surface_c3 = design.c3;
    c.design_reaching_gain = design.reaching_gain;
    c.design_switching_law = match design.switching {
        Switching::Sign => SwitchingLaw::Sign,
        Switching::BoundaryLayer => SwitchingLaw::BoundaryLayer,
    } as i32;
    c.design_boundary_layer = design.boundary_layer;
    c.design_equivalent_control_weight = design.equivalent_control_weight;
    c.design_cancel_sqrt_damper = design.cancel_sqrt_damper;
    c.design_compensate_spool_lag = design.compensate_spool_lag;
    c.design_spool_lag_gain = design.spool_lag_gain;
    c.design_limit_current = design.limit_current;
    c.design_current_limit = design.current_limit;
    c.design_freeze_on_saturation = design.freeze_on_saturation;
    c.design_estimate_min = design.theta_min;
    c.design_estimate_max = design.theta_max;
    let [p1, p2, p3] = check.poles;
    c.design_pole_1_real = p1.re;
    c.design_pole_1_imaginary = p1.im;
    c.design_pole_2_real = p2.re;
    c.design_pole_2_imaginary = p2.im;
    c.design_pole_3_real = p3.re;
    c.design_pole_3_imaginary = p3.im;
    c.design_required_reaching_gain = check.required_reaching_gain;
    c.design_reaching_margin = check.reaching_margin;
    c.design_surface_stable = check.stable;
}

/// The inputs as the control law sees them, and whether any was clamped.
fn measurement(inputs: &Inputs) -> (Measurement, bool) {
    let clamp = |v: f64, limit: f64| v.clamp(-limit, limit);
    let x = Measurement {
        body_position: clamp(inputs.body_position, PLAUSIBLE_POSITION),
        wheel_position: clamp(inputs.wheel_position, PLAUSIBLE_POSITION),
        body_velocity: clamp(inputs.body_velocity, PLAUSIBLE_VELOCITY),
        wheel_velocity: clamp(inputs.wheel_velocity, PLAUSIBLE_VELOCITY),
        pressure: clamp(inputs.actuator_pressure, PLAUSIBLE_PRESSURE),
        spool_position: clamp(inputs.valve_position, PLAUSIBLE_POSITION),
    };
    let raw = [
        inputs.body_position,
        inputs.wheel_position,
        inputs.body_velocity,
        inputs.wheel_velocity,
        inputs.actuator_pressure,
        inputs.valve_position,
    ];
    (x, raw != x.values())
}

fn publish(outputs: &mut Outputs, command: &Command, internal: &Internal, area: f64) {
    let o = outputs;
    o.valve_current = command.current;
    o.sliding_surface = command.surface;
    o.sliding_switching = command.switching;
    o.force_command = area * command.pressure_command;
    o.pressure_command = command.pressure_command;
    o.pressure_command_filtered = internal.filtered_command;
    o.pressure_command_rate = command.command_rate;
    o.pressure_tracking_error = command.tracking_error;
    o.adaptation_estimate = internal.estimate;
    o.spool_command = command.spool_command;
    o.saturation_pressure_command = command.pressure_command_saturated;
    o.saturation_spool_command = command.spool_command_saturated;
    o.saturation_current = command.current_saturated;
    let w = &command.weights;
    [
        o.rule_1_weight,
        o.rule_2_weight,
        o.rule_3_weight,
        o.rule_4_weight,
        o.rule_5_weight,
        o.rule_6_weight,
        o.rule_7_weight,
    ] = *w;
}

impl Model for FuzzySmc {
    generated::model_description_items!();

    fn new() -> Self {
        FuzzySmc {
            controller: None,
            internal: Internal {
                filtered_command: 0.0,
                estimate: 1.0,
            },
            inputs_clamped: false,
            evaluated: None,
        }
    }

    fn initialize(
        &mut self,
        vars: &mut Variables,
        _experiment: &Experiment,
        log: &mut ModelLog,
    ) -> Result<(), String> {
        let p = &vars.parameters;
        let controller = controller_from(p)?;
        let check = surface_check(&controller, p.reaching_road_bound)?;
        let c = &controller.design;
        log.event(format!(
            "design in effect: preset {}, c = ({}, {}, {}), W = {} m/s2, {:?}, eta = {}; sliding-surface poles {} 1/s (characteristic polynomial {:?}); reaching margin {:.4} m/s2 for |r| <= {} m",
            p.preset,
            c.c1,
            c.c2,
            c.c3,
            c.reaching_gain,
            c.switching,
            c.equivalent_control_weight,
            check.poles_text(),
            check.characteristic_polynomial,
            check.reaching_margin,
            p.reaching_road_bound
        ));
        // The design check judges the design the user chose, not the computation: the law is
        // computed exactly either way, so these are events (status OK) and the verdict is
        // also published as design.surface_stable and design.reaching_margin.
        if !check.stable {
            log.event(format!(
                "design check: the sliding surface c = ({}, {}, {}) is unstable: the reduced-order sliding dynamics have poles {} 1/s",
                c.c1,
                c.c2,
                c.c3,
                check.poles_text()
            ));
        }
        if check.reaching_margin < 0.0 {
            log.event(format!(
                "design check: reaching margin W - K_t h / M_u = {} - {:.4} = {:.4} m/s2 is negative for the road bound h = {} m: sliding is not guaranteed",
                c.reaching_gain, check.required_reaching_gain, check.reaching_margin, p.reaching_road_bound
            ));
        }
        publish_design(&mut vars.calculated, c, &check);
        self.internal = Internal {
            filtered_command: 0.0,
            estimate: p.adaptation_initial_estimate,
        };
        self.controller = Some(controller);
        self.evaluated = None;
        self.inputs_clamped = false;
        self.update_outputs(vars);
        Ok(())
    }

    fn update_outputs(&mut self, vars: &mut Variables) {
        let Some(controller) = &self.controller else {
            return;
        };
        let (x, _) = measurement(&vars.inputs);
        let command = self.command(controller, &x);
        publish(
            &mut vars.outputs,
            &command,
            &self.internal,
            controller.nominal.area,
        );
        self.evaluated = Some(Evaluated {
            x,
            internal: self.internal,
            command,
        });
    }

    fn do_step(
        &mut self,
        vars: &mut Variables,
        step: &Step,
        log: &mut ModelLog,
    ) -> Result<(), StepFailure> {
        let Some(controller) = &self.controller else {
            return Err(StepFailure {
                message: "the controller was not initialised".into(),
            });
        };
        let (x, clamped) = measurement(&vars.inputs);
        if clamped != self.inputs_clamped {
            if clamped {
                log.warning(format!(
                    "t = {:.6} s: inputs beyond the plausible range (|position| <= {PLAUSIBLE_POSITION} m, |velocity| <= {PLAUSIBLE_VELOCITY} m/s, |pressure| <= {PLAUSIBLE_PRESSURE} Pa) are clamped to it",
                    step.time
                ));
            } else {
                log.event(format!(
                    "t = {:.6} s: inputs back in the plausible range",
                    step.time
                ));
            }
            self.inputs_clamped = clamped;
        }
        let command = self.command(controller, &x);
        self.internal = controller.advance(&x, &self.internal, &command, step.size);
        Ok(())
    }
}

#[cfg(feature = "fmi-exports")]
fmi2_export::export_fmi2_cosimulation!(FuzzySmc);
