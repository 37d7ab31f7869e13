//! An error-controlled, L-stable implicit integrator for the quarter car: the three-stage,
//! stiffly accurate SDIRK of order 3 of Alexander (1977), with an embedded second-order
//! solution whose difference is filtered through the iteration matrix, and step-size control.
//!
//! Why implicit and why by hand: the square-root damper C_n sqrt(|dv|) sgn(dv) makes the
//! system locally stiff without bound as dv -> 0 (its slope is C_n / (2 sqrt|dv|)), and the
//! passive car spends most of its time there, so explicit methods are held to microsecond
//! steps (docs/integrator.md has the measurements). A plain Newton iteration on the implicit
//! stages fails at the same place: on sqrt-shaped residuals it overshoots to the other sign
//! of dv and oscillates. The stages are therefore solved in the variables
//! w = (x1, x2, x3, z, x5) with z = sqrt(|dv|) sgn(dv), i.e. x4 = x3 + z |z|, in which the
//! damper force C_n z is linear and the Newton matrix stays bounded.

use crate::plant::{Jacobian, State, BODY_VELOCITY, WHEEL_VELOCITY};

/// The root of x^3 - 3x^2 + 3x/2 - 1/6 in (1/6, 1/2): the method is L-stable and order 3.
const GAMMA: f64 = 0.435_866_521_508_459;
const C2: f64 = (1.0 + GAMMA) / 2.0;
const A21: f64 = C2 - GAMMA;
const B1: f64 = -(6.0 * GAMMA * GAMMA - 16.0 * GAMMA + 1.0) / 4.0;
const B2: f64 = (6.0 * GAMMA * GAMMA - 20.0 * GAMMA + 5.0) / 4.0;
/// Embedded weights (B1_HAT, B2_HAT, 0): order 2 from the first two stages.
const B2_HAT: f64 = (1.0 - 2.0 * GAMMA) / (1.0 - GAMMA);
const B1_HAT: f64 = 1.0 - B2_HAT;
/// Local error of the embedded pair is O(h^3): the step size scales with error^(-1/3).
const ERROR_EXPONENT: f64 = -1.0 / 3.0;
const MAX_NEWTON_ITERATIONS: usize = 10;
/// Iterations of the simplified Newton iteration (one matrix per step) before a stage falls
/// back to the full Newton iteration.
const MAX_SIMPLIFIED_ITERATIONS: usize = 7;
const NEWTON_CONVERGED: f64 = 1e-3;
const SAFETY: f64 = 0.9;
const MAX_GROWTH: f64 = 4.0;
/// A step reuses the previous step's Newton matrix when its h is the same (within this
/// relative difference: a communication interval's last step is t1 - t, which rounds) and
/// every stage of the previous step contracted at least this fast.
const REUSE_SAME_STEP: f64 = 1e-9;
const REUSE_RATE: f64 = 0.05;
/// ... and when z = sqrt(|dv|) sgn(dv) has moved by at most this fraction of itself (the
/// damper's stiffness is C_n / (2 |z|): near dv = 0 it changes fast).
const REUSE_Z: f64 = 0.02;
const MAX_SHRINK: f64 = 0.2;

/// x^(-1/3) for the step-size control, to about 3e-10 relative for positive finite x (powf
/// for anything else). libm's `pow` sat on the integrator's critical path (the next step
/// waits for its size) with a latency of 35 to 45 ns; this is three Newton iterations for
/// y^-3 = x from a guess read off the exponent bits (3.4 % off), with no division. The step
/// taken divides the communication interval into a whole number of parts, so the size
/// proposed matters only through that number: 3e-10 never moved a step on the benchmarks.
#[inline]
fn inverse_cube_root(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return x.powf(ERROR_EXPONENT);
    }
    // the exponent (and mantissa) divided by -3 in the bits, about a tuned offset
    let mut y = f64::from_bits(0x553E_F0FF_289D_D796 - x.to_bits() / 3);
    for _ in 0..3 {
        // y (4 - x y^3) / 3, grouped so that the products run side by side
        let y_third = y * (1.0 / 3.0);
        y = y_third * (4.0 - (y * y) * (y * x));
    }
    y
}

/// The right-hand side split as the integrator needs it.
pub trait SqrtDampedSystem {
    /// What the right-hand side needs of the time (the inputs at t): computed once per stage
    /// and shared by the stage's Newton iterations, which all evaluate at the stage's time.
    type AtTime: Copy;
    fn at(&self, t: f64) -> Self::AtTime;
    /// dx/dt.
    fn rhs(&self, at: &Self::AtTime, x: &State) -> State;
    /// d(dx/dt)/dx without the square-root damper.
    fn jacobian_smooth(&self, at: &Self::AtTime, x: &State) -> Jacobian;
    /// d(dx/dt)/dz, where the damper term is linear in z = sqrt(|dv|) sgn(dv).
    fn sqrt_direction(&self) -> State;
}

/// Internal steps one communication step may take (about 5 s of work).
pub const MAX_INTERNAL_STEPS: u64 = 1_000_000;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerances {
    pub relative: f64,
    pub absolute: State,
}

/// Counters of the work done, for benchmarks and diagnostics.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Statistics {
    pub accepted: u64,
    pub rejected: u64,
    pub newton_failures: u64,
    pub rhs_evaluations: u64,
}

/// A step's Newton matrix, inverted, with what it was made for: kept for the next step
/// while it serves (same h, fast contraction).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NewtonMatrix {
    /// h gamma
    hg: f64,
    /// z at the state the matrix was evaluated at (dY/dw depends on it)
    z: f64,
    inverse: Jacobian,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sdirk3 {
    /// The step size to try next; carried across communication steps.
    pub next_step: f64,
    pub statistics: Statistics,
    /// The last accepted step's Newton matrix, if the next step may reuse it; carried across
    /// communication steps (and in the FMU's state, so that a restored instance continues
    /// bit for bit).
    newton: Option<NewtonMatrix>,
    /// The last accepted step's (h, h gamma k3): its last stage is its solution, so k3 is the
    /// slope at the state the next step starts from (under that step's inputs: at a
    /// communication point the road and the current change), and h gamma k3 scaled to the next
    /// h is that step's first stage increment to first order: the first stage's start.
    last_increment: Option<(f64, State)>,
}

fn to_newton(x: &State) -> State {
    let dv = x[WHEEL_VELOCITY] - x[BODY_VELOCITY];
    let mut w = *x;
    w[WHEEL_VELOCITY] = dv.abs().sqrt().copysign(dv);
    w
}

fn from_newton(w: &State) -> State {
    let z = w[WHEEL_VELOCITY];
    let mut x = *w;
    x[WHEEL_VELOCITY] = w[BODY_VELOCITY] + z * z.abs();
    x
}

fn weighted_rms(v: &State, scale: &State) -> f64 {
    (v.component_div(scale).norm_squared() / 5.0).sqrt()
}

/// 5 weighted_rms(v, scale)^2, with `weight` = 1 / scale: the Newton iterations' norm, free of
/// divisions and square roots.
fn weighted_sum_sq(v: &State, weight: &State) -> f64 {
    v.component_mul(weight).norm_squared()
}

/// [`NEWTON_CONVERGED`] as a bound on [`weighted_sum_sq`].
const NEWTON_CONVERGED_SUM_SQ: f64 = 5.0 * NEWTON_CONVERGED * NEWTON_CONVERGED;
/// The bound on what a simplified Newton iteration has left by its contraction rate, with no
/// residual to confirm it: 0.01 NEWTON_CONVERGED. At NEWTON_CONVERGED itself the passive
/// car's energy rose by 1.28e-9 relative in a step (tests/python/test_tyre_lift_off.py allows
/// 1e-9); at 0.01 of it by 5.7e-10. (At 0.03 that test passed, but fmpy's run of the SSP
/// differed from the master's by 5.2e-9 in body.acceleration, tests/python/test_ssp.py allows
/// 1e-9: a linearly converging iteration that stops one iteration apart in the two runs leaves
/// them apart by about that iteration's change.)
const NEWTON_RATE_CONVERGED_SUM_SQ: f64 = 0.01 * 0.01 * NEWTON_CONVERGED_SUM_SQ;

/// The LU factorisation with partial pivoting of a 5x5 matrix, on the stack and unrolled by
/// the compiler: nalgebra's generic `LU` spent a third of the integrator's time in `solve`.
#[derive(Debug, Clone, Copy)]
struct Lu5 {
    /// L below the diagonal (unit diagonal implied), U on and above it, rows permuted.
    a: [[f64; 5]; 5],
    /// 1 / U's diagonal.
    inverse_diagonal: [f64; 5],
    /// At elimination step k, row k was swapped with row pivot[k].
    pivot: [usize; 5],
}

impl Lu5 {
    /// `None` when the matrix is singular or not finite.
    // inline: the FMU's build kept `factor` and `inverse` out of line and passed the
    // factorisation through memory (callgrind: 140 instructions a closed-loop step, the plant
    // FMU only; the in-process build inlined them already)
    #[inline]
    fn factor(m: &Jacobian) -> Option<Lu5> {
        let mut a = [[0.0; 5]; 5];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = m[(i, j)];
            }
        }
        let mut pivot = [0; 5];
        let mut inverse_diagonal = [0.0; 5];
        for k in 0..5 {
            let mut p = k;
            for i in k + 1..5 {
                if a[i][k].abs() > a[p][k].abs() {
                    p = i;
                }
            }
            let diagonal = a[p][k];
            if diagonal == 0.0 || !diagonal.is_finite() {
                return None;
            }
            a.swap(k, p);
            pivot[k] = p;
            inverse_diagonal[k] = 1.0 / diagonal;
            let row_k = a[k];
            for row in a.iter_mut().skip(k + 1) {
                let l = row[k] * inverse_diagonal[k];
                row[k] = l;
                for j in k + 1..5 {
                    row[j] -= l * row_k[j];
                }
            }
        }
        Some(Lu5 {
            a,
            inverse_diagonal,
            pivot,
        })
    }

    /// M^-1: the solves for the five columns of the identity done together, row by row, so
    /// that each line of the substitutions is one operation on a whole row (the same
    /// operations, in the same order, as five calls of [`Lu5::solve`]). A product with the
    /// inverse is then five independent dot products, where a solve's substitutions each wait
    /// on the line before.
    #[inline]
    fn inverse(&self) -> Jacobian {
        // rows of P I, P the row swaps of the factorisation
        let mut b = [[0.0; 5]; 5];
        for (i, row) in b.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        for (k, &p) in self.pivot.iter().enumerate() {
            b.swap(k, p);
        }
        for i in 1..5 {
            let (solved, rest) = b.split_at_mut(i);
            for (l, row) in self.a[i][..i].iter().zip(solved.iter()) {
                for (v, s) in rest[0].iter_mut().zip(row) {
                    *v -= l * s;
                }
            }
        }
        for i in (0..5).rev() {
            let (head, solved) = b.split_at_mut(i + 1);
            for (u, row) in self.a[i][i + 1..].iter().zip(solved.iter()) {
                for (v, s) in head[i].iter_mut().zip(row) {
                    *v -= u * s;
                }
            }
            for v in head[i].iter_mut() {
                *v *= self.inverse_diagonal[i];
            }
        }
        Jacobian::from_fn(|i, j| b[i][j])
    }

    /// The solution of M x = b.
    fn solve(&self, b: &State) -> State {
        let mut x = [b[0], b[1], b[2], b[3], b[4]];
        for (k, &p) in self.pivot.iter().enumerate() {
            x.swap(k, p);
        }
        for i in 1..5 {
            let (solved, rest) = x.split_at_mut(i);
            rest[0] = self.a[i][..i]
                .iter()
                .zip(solved.iter())
                .fold(rest[0], |sum, (l, v)| sum - l * v);
        }
        for i in (0..5).rev() {
            let (head, solved) = x.split_at_mut(i + 1);
            let sum = self.a[i][i + 1..]
                .iter()
                .zip(solved.iter())
                .fold(head[i], |sum, (u, v)| sum - u * v);
            head[i] = sum * self.inverse_diagonal[i];
        }
        State::from(x)
    }
}

/// dY/dw at z: the identity except x4 = x3 + z |z|.
fn newton_to_state(z: f64) -> Jacobian {
    let mut dy_dw = Jacobian::identity();
    dy_dw[(WHEEL_VELOCITY, BODY_VELOCITY)] = 1.0;
    dy_dw[(WHEEL_VELOCITY, WHEEL_VELOCITY)] = 2.0 * z.abs();
    dy_dw
}

/// The Newton matrix of a stage in the variables w: dY/dw - h gamma df/dw at (t, y), where
/// df/dw is the smooth Jacobian times dY/dw plus the damper's direction in the z column.
fn newton_matrix_in_z<S: SqrtDampedSystem>(
    system: &S,
    at: &S::AtTime,
    y: &State,
    z: f64,
    hg: f64,
) -> Jacobian {
    let dy_dw = newton_to_state(z);
    let direction = system.sqrt_direction();
    // df/dY dY/dw by the structure of dY/dw: column x3 gains column x4, column x4 is scaled
    // by 2|z| (the same numbers as the full product, whose other terms are exact zeros).
    let mut df_dw = system.jacobian_smooth(at, y);
    let wheel = df_dw.column(WHEEL_VELOCITY).into_owned();
    let body = df_dw.column(BODY_VELOCITY) + wheel;
    df_dw.set_column(BODY_VELOCITY, &body);
    df_dw.set_column(WHEEL_VELOCITY, &(wheel * (2.0 * z.abs()) + direction));
    dy_dw - df_dw * hg
}

/// dY/dw v by its structure: v except x4's entry, v3 + 2|z| v4.
fn newton_to_state_times(z: f64, v: &State) -> State {
    let mut out = *v;
    out[WHEEL_VELOCITY] = v[BODY_VELOCITY] + 2.0 * z.abs() * v[WHEEL_VELOCITY];
    out
}

impl Sdirk3 {
    pub fn new(first_step: f64) -> Self {
        Sdirk3 {
            next_step: first_step,
            statistics: Statistics::default(),
            newton: None,
            last_increment: None,
        }
    }

    /// Integrates from (t0, x0) to t1. `Err` describes why the step could not be completed.
    pub fn integrate<S: SqrtDampedSystem>(
        &mut self,
        system: &S,
        t0: f64,
        x0: &State,
        t1: f64,
        tol: &Tolerances,
    ) -> Result<State, String> {
        let mut t = t0;
        let mut x = *x0;
        // the step size the error control asks for; the step taken divides what is left of
        // the interval into equal parts no longer than it
        let mut proposed = self.next_step.max(f64::MIN_POSITIVE);
        let span = t1 - t0;
        let mut steps_taken: u64 = 0;
        while t < t1 {
            let remaining = t1 - t;
            // Equal steps to t1: a run of communication steps of one size is then taken in
            // steps of one size, whose Newton matrix the next step can keep (a step cut to
            // the interval's end left a different size every time). A step stretched by up
            // to 1 % saves a sliver too short to take.
            let parts = (remaining / proposed * 0.99).ceil().max(1.0);
            let last = parts == 1.0;
            let h = if last { remaining } else { remaining / parts };
            let min_step = 1e-14 * t.abs().max(1.0);
            if h < min_step {
                return Err(format!(
                    "the integrator's step fell below {min_step:e} s at t = {t} (the state {x:?} cannot be advanced at tolerance {:e})",
                    tol.relative
                ));
            }
            steps_taken += 1;
            // A communication step far longer than the dynamics allow (a random call sequence
            // asked for 1e300 s) would otherwise keep the caller waiting for minutes: give up
            // as soon as the pace so far says the budget cannot be met.
            if steps_taken.is_multiple_of(256) {
                let pace = (t - t0) / steps_taken as f64;
                let needed = steps_taken as f64 + (t1 - t) / pace.max(f64::MIN_POSITIVE);
                if needed > MAX_INTERNAL_STEPS as f64 {
                    return Err(format!(
                        "a communication step of {span:e} s would take about {needed:.1e} internal steps at the pace so far (at most {MAX_INTERNAL_STEPS:e} are allowed): use shorter communication steps"
                    ));
                }
            }
            if steps_taken > MAX_INTERNAL_STEPS {
                return Err(format!(
                    "more than {MAX_INTERNAL_STEPS:e} internal steps for a communication step of {span} s"
                ));
            }
            match self.attempt(system, t, &x, h, tol) {
                Some((x_new, error, d3)) if error <= 1.0 => {
                    self.statistics.accepted += 1;
                    self.last_increment = Some((h, d3));
                    t = if last { t1 } else { t + h };
                    x = x_new;
                    let factor = (SAFETY * inverse_cube_root(error.max(1e-10)))
                        .clamp(MAX_SHRINK, MAX_GROWTH);
                    // A step shorter than proposed (to divide the interval evenly) proposes
                    // no less than was proposed before it, unless its error says so.
                    proposed = if h < proposed && factor >= 1.0 {
                        proposed.max(h * factor)
                    } else {
                        h * factor
                    };
                    self.next_step = proposed;
                }
                Some((_, error, _)) => {
                    self.statistics.rejected += 1;
                    proposed = h
                        * (SAFETY * inverse_cube_root(error))
                            .clamp(MAX_SHRINK, 1.0 / MAX_GROWTH.sqrt());
                }
                None => {
                    self.statistics.newton_failures += 1;
                    proposed = h * 0.25;
                }
            }
            if !x.iter().all(|v| v.is_finite()) {
                return Err(format!("the state became non-finite at t = {t}"));
            }
        }
        Ok(x)
    }

    /// One SDIRK step of size h: (solution, weighted error, the last stage's increment), `None`
    /// when a stage's Newton iteration did not converge. With the previous step's Newton matrix
    /// when it may serve, else with a fresh one.
    fn attempt<S: SqrtDampedSystem>(
        &mut self,
        system: &S,
        t: f64,
        x: &State,
        h: f64,
        tol: &Tolerances,
    ) -> Option<(State, f64, State)> {
        let hg = h * GAMMA;
        let z = to_newton(x)[WHEEL_VELOCITY];
        // the first stage's increment h gamma f(x), to first order
        let d0 = self.last_increment.map(|(h_last, d3)| d3 * (h / h_last));
        let statistics = &mut self.statistics;
        // (the kept matrix is borrowed where it lies: it is 27 numbers, and moving it out and
        // back cost a copy each way on every step)
        let kept = self.newton.as_ref().filter(|m| {
            (m.hg - hg).abs() <= REUSE_SAME_STEP * hg && (m.z - z).abs() <= REUSE_Z * m.z.abs()
        });
        // without the full iteration: a stage the kept matrix does not solve is solved again
        // with a fresh one
        let mut rate = 0.0;
        let mut result = kept.and_then(|kept| {
            attempt_with(
                statistics,
                system,
                t,
                x,
                h,
                tol,
                d0,
                Some(kept),
                false,
                &mut rate,
            )
        });
        if result.is_none() {
            // The three stages share h gamma: one Newton matrix, at the step's start, serves
            // them all (simplified Newton); a stage it does not solve falls back to the full
            // iteration.
            self.newton =
                Lu5::factor(&newton_matrix_in_z(system, &system.at(t), x, z, hg)).map(|lu| {
                    NewtonMatrix {
                        hg,
                        z,
                        inverse: lu.inverse(),
                    }
                });
            rate = 0.0;
            let fresh = self.newton.as_ref();
            result = attempt_with(statistics, system, t, x, h, tol, d0, fresh, true, &mut rate);
        }
        // the next step keeps the matrix only if every stage contracted fast with it
        let keep = rate <= REUSE_RATE;
        if !keep {
            self.newton = None;
        }
        result
    }
}

/// One SDIRK step of size h with the Newton matrix `matrix`, the first stage started from
/// x + `d0` when given: (solution, weighted error, the last stage's increment). `rate` is
/// raised to the slowest contraction of the simplified Newton iterations.
#[allow(clippy::too_many_arguments)]
fn attempt_with<S: SqrtDampedSystem>(
    statistics: &mut Statistics,
    system: &S,
    t: f64,
    x: &State,
    h: f64,
    tol: &Tolerances,
    d0: Option<State>,
    matrix: Option<&NewtonMatrix>,
    full_newton: bool,
    rate: &mut f64,
) -> Option<(State, f64, State)> {
    let hg = h * GAMMA;
    let weight = (tol.absolute + x.abs() * tol.relative).map(|s| 1.0 / s);
    let lu = matrix.map(|m| &m.inverse);
    // The inputs at the three stages' times, taken before any stage is solved: they depend on
    // no stage, and taken together their exponentials (the spool's lag) overlap instead of
    // each waiting at the head of its stage.
    let at = [t + GAMMA * h, t + C2 * h, t + h].map(|t| system.at(t));
    let mut stage = |at: &S::AtTime, base: &State, guess: &State| {
        solve_stage(
            statistics,
            system,
            lu,
            at,
            base,
            guess,
            hg,
            &weight,
            full_newton,
            rate,
        )
    };
    let guess1 = match d0 {
        Some(d0) => x + d0,
        None => *x,
    };
    let stage1 = stage(&at[0], x, &guess1)?;
    // The stages' increments d_i = Y_i - base_i = h gamma k_i: with them the tableau's
    // weights are constants over gamma and no division by h gamma is needed.
    let d1 = stage1 - x;
    let base2 = x + d1 * (A21 / GAMMA);
    // Each later stage starts from its base plus h gamma times the previous stage's slope.
    let guess2 = base2 + d1;
    let stage2 = stage(&at[1], &base2, &guess2)?;
    let d2 = stage2 - base2;
    let base3 = x + d1 * (B1 / GAMMA) + d2 * (B2 / GAMMA);
    let guess3 = base3 + d2;
    let stage3 = stage(&at[2], &base3, &guess3)?;
    let d3 = stage3 - base3;

    // Difference to the embedded second-order solution, filtered by (I - h gamma J)^-1
    // so that stiff, decayed components do not dominate it. With J the full Jacobian where
    // the Newton matrix was evaluated, (I - h gamma J) dY/dw is that matrix (dz/dx dY/dw
    // picks the z column), so the filter is dY/dw times its inverse: no second LU.
    let raw_error = d1 * ((B1 - B1_HAT) / GAMMA) + d2 * ((B2 - B2_HAT) / GAMMA) + d3;
    let filtered = matrix
        .map(|m| newton_to_state_times(m.z, &(m.inverse * raw_error)))
        .filter(|e| e.iter().all(|v| v.is_finite()))
        .unwrap_or(raw_error);
    let scale = tol.absolute + x.abs().sup(&stage3.abs()) * tol.relative;
    Some((stage3, weighted_rms(&filtered, &scale), d3))
}

/// The Jacobian with the damper's slope, bounded for the error filter only.
fn full_jacobian<S: SqrtDampedSystem>(system: &S, at: &S::AtTime, x: &State) -> Jacobian {
    let dv = (x[WHEEL_VELOCITY] - x[BODY_VELOCITY]).abs().max(1e-12);
    let slope = 0.5 / dv.sqrt();
    let mut j = system.jacobian_smooth(at, x);
    let direction = system.sqrt_direction();
    for row in 0..5 {
        j[(row, WHEEL_VELOCITY)] += direction[row] * slope;
        j[(row, BODY_VELOCITY)] -= direction[row] * slope;
    }
    j
}

/// Solves Y = base + h gamma f(t, Y): first by the simplified Newton iteration in the
/// variables w with the inverse `lu` of the step's matrix (`None` if singular), then, if that does not converge, by the full
/// Newton iteration in w. Where that is singular (a vanishing damper coefficient at
/// dv = 0 leaves z without influence), it is solved in the plain state variables instead.
#[allow(clippy::too_many_arguments)]
fn solve_stage<S: SqrtDampedSystem>(
    statistics: &mut Statistics,
    system: &S,
    lu: Option<&Jacobian>,
    at: &S::AtTime,
    base: &State,
    guess: &State,
    hg: f64,
    weight: &State,
    full_newton: bool,
    rate: &mut f64,
) -> Option<State> {
    lu.and_then(|inverse| {
        simplified_newton(
            statistics, system, inverse, at, base, guess, hg, weight, rate,
        )
    })
    .or_else(|| {
        // the step's matrix is no longer fit to keep
        *rate = f64::INFINITY;
        if !full_newton {
            return None;
        }
        [true, false]
            .into_iter()
            .find_map(|in_z| newton(statistics, system, at, base, guess, hg, weight, in_z))
    })
}

/// Newton's method in w with a fixed matrix; `None` when it does not converge within
/// [`MAX_SIMPLIFIED_ITERATIONS`] or stops contracting.
#[allow(clippy::too_many_arguments)]
fn simplified_newton<S: SqrtDampedSystem>(
    statistics: &mut Statistics,
    system: &S,
    inverse: &Jacobian,
    at: &S::AtTime,
    base: &State,
    guess: &State,
    hg: f64,
    weight: &State,
    worst_rate: &mut f64,
) -> Option<State> {
    let mut w = to_newton(guess);
    let mut y = *guess;
    statistics.rhs_evaluations += 1;
    let mut r = y - base - system.rhs(at, &y) * hg;
    let mut previous_change = f64::INFINITY;
    for _ in 0..MAX_SIMPLIFIED_ITERATIONS {
        let delta = -(inverse * r);
        w += delta;
        let y_next = from_newton(&w);
        if !y_next.iter().all(|v| v.is_finite()) {
            return None;
        }
        let change = weighted_sum_sq(&(y_next - y), weight);
        y = y_next;
        // The iteration contracts by the rate theta: what is left after this change is
        // about theta / (1 - theta) times it. (No rate after the first iteration.)
        let rate = (change / previous_change).sqrt();
        if previous_change.is_finite() {
            *worst_rate = worst_rate.max(rate);
        }
        if previous_change.is_finite()
            && rate < 0.9
            && (rate / (1.0 - rate)).powi(2) * change <= NEWTON_RATE_CONVERGED_SUM_SQ
        {
            return Some(y);
        }
        // a contraction rate near one will not converge in time: refactor instead
        if rate >= 0.9 {
            return None;
        }
        statistics.rhs_evaluations += 1;
        r = y - base - system.rhs(at, &y) * hg;
        if change <= NEWTON_CONVERGED_SUM_SQ
            && weighted_sum_sq(&r, weight) <= NEWTON_CONVERGED_SUM_SQ
        {
            return Some(y);
        }
        previous_change = change;
    }
    None
}

#[allow(clippy::too_many_arguments)]
fn newton<S: SqrtDampedSystem>(
    statistics: &mut Statistics,
    system: &S,
    at: &S::AtTime,
    base: &State,
    guess: &State,
    hg: f64,
    weight: &State,
    in_z: bool,
) -> Option<State> {
    let forward = |w: &State| if in_z { from_newton(w) } else { *w };
    let mut w = if in_z { to_newton(guess) } else { *guess };
    let mut y = forward(&w);
    let mut residual = |y: &State| {
        statistics.rhs_evaluations += 1;
        y - base - system.rhs(at, y) * hg
    };
    let mut r = residual(&y);
    for _ in 0..MAX_NEWTON_ITERATIONS {
        let newton_matrix = if in_z {
            newton_matrix_in_z(system, at, &y, w[WHEEL_VELOCITY], hg)
        } else {
            Jacobian::identity() - full_jacobian(system, at, &y) * hg
        };
        let delta = Lu5::factor(&newton_matrix)?.solve(&(-r));
        if !delta.iter().all(|v| v.is_finite()) {
            return None;
        }
        // Damped update: halve until the residual does not grow.
        let norm_before = weighted_sum_sq(&r, weight);
        let mut step = 1.0;
        let (mut w_next, mut y_next, mut r_next);
        loop {
            w_next = w + delta * step;
            y_next = forward(&w_next);
            r_next = residual(&y_next);
            if weighted_sum_sq(&r_next, weight) <= norm_before || step < 1.0 / 16.0 {
                break;
            }
            step *= 0.5;
        }
        let change = weighted_sum_sq(&(y_next - y), weight);
        w = w_next;
        y = y_next;
        r = r_next;
        if change <= NEWTON_CONVERGED_SUM_SQ
            && weighted_sum_sq(&r, weight) <= NEWTON_CONVERGED_SUM_SQ
        {
            return Some(y);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against libm's powf over the errors the step-size control sees (1e-10, its floor, up
    /// to far beyond a rejection), on a logarithmic grid of 100 001 points.
    #[test]
    fn inverse_cube_root_agrees_with_powf() {
        let worst = (0..=100_000)
            .map(|i| 10f64.powf(-10.0 + 22.0 * i as f64 / 100_000.0))
            .map(|x| (inverse_cube_root(x) / x.powf(ERROR_EXPONENT) - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(worst < 3e-10, "worst relative difference {worst:e}");
    }

    #[test]
    fn inverse_cube_root_leaves_the_odd_cases_to_powf() {
        assert_eq!(inverse_cube_root(f64::INFINITY), 0.0);
        assert_eq!(inverse_cube_root(0.0), f64::INFINITY);
        assert!(inverse_cube_root(f64::NAN).is_nan());
        assert!(inverse_cube_root(-1.0).is_nan());
    }
}
