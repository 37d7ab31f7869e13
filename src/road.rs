//! Road elevation profiles r(t) of docs/model.md.

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A road as a scenario file describes it (`[road]`, with `kind` choosing the variant).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RoadSpec {
    /// Paper eq. 6: a0 (1 - sin(b0 pi t)) for 0.2 < t < 0.75 or 1.5 < t < 2.1.
    PaperBump {
        #[serde(default = "default_a0")]
        a0: f64,
        #[serde(default = "default_b0")]
        b0: f64,
    },
    /// ISO 8608 random road of class A..H at a constant speed, from a seeded generator.
    Iso8608 {
        class: char,
        /// vehicle speed [m/s]
        speed: f64,
        #[serde(default)]
        seed: u64,
        /// number of harmonics between 0.011 and 2.83 cycles/m
        #[serde(default = "default_harmonics")]
        harmonics: usize,
        /// the profile rises from 0 over this many seconds (raised cosine), so that the car
        /// does not start with its tyre compressed by r(0)
        #[serde(default = "default_fade_in")]
        fade_in: f64,
    },
    /// One (1 - cos) bump of `height` over `length` metres, met at `start` seconds.
    SmoothBump {
        height: f64,
        length: f64,
        speed: f64,
        #[serde(default = "default_start")]
        start: f64,
    },
    /// A rectangular pothole `depth` deep and `length` long, met at `start`.
    Pothole {
        depth: f64,
        length: f64,
        speed: f64,
        #[serde(default = "default_start")]
        start: f64,
    },
    /// A step of `height` at `start` (climbing a curb).
    Curb {
        height: f64,
        #[serde(default = "default_start")]
        start: f64,
    },
    /// A sine of `amplitude` whose frequency rises linearly from `f_start` to `f_end` [Hz]
    /// over `duration` seconds from t = 0.
    SineSweep {
        amplitude: f64,
        f_start: f64,
        f_end: f64,
        duration: f64,
    },
}

fn default_a0() -> f64 {
    0.02
}
fn default_b0() -> f64 {
    0.3
}
fn default_harmonics() -> usize {
    1000
}
fn default_fade_in() -> f64 {
    1.0
}
fn default_start() -> f64 {
    0.5
}

/// ISO 8608 G_d(n0) at n0 = 0.1 cycle/m, class A..H geometric means [m^3].
pub fn iso8608_reference_psd(class: char) -> Option<f64> {
    let index = "ABCDEFGH".find(class.to_ascii_uppercase())?;
    Some(16e-6 * 4f64.powi(index as i32))
}

/// Spatial frequency band of ISO 8608 used for the synthesis [cycles/m].
pub const ISO8608_BAND: (f64, f64) = (0.011, 2.83);

/// A complex number, (re, im), for the ISO 8608 sum.
#[derive(Debug, Clone, Copy)]
struct Complex(f64, f64);

impl Complex {
    #[inline]
    fn mul(self, o: Complex) -> Complex {
        Complex(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    #[inline]
    fn add(self, o: Complex) -> Complex {
        Complex(self.0 + o.0, self.1 + o.1)
    }
}

/// A road ready to evaluate.
#[derive(Debug, Clone)]
pub enum Road {
    Spec(RoadSpec),
    /// sum of a_i cos(2 pi n_i v t + phi_i) over equally spaced n_i = n_0 + i dn
    Harmonics {
        speed: f64,
        amplitudes: Vec<f64>,
        frequencies: Vec<f64>,
        phases: Vec<f64>,
        fade_in: f64,
        /// a_i e^(i phi_i), for [`Road::elevation`]'s polynomial form
        coefficients: Vec<(f64, f64)>,
    },
}

impl RoadSpec {
    /// Checks the values; the error (a [`crate::Error::Scenario`]) names the key.
    pub fn validate(&self) -> Result<(), crate::Error> {
        self.check().map_err(crate::Error::Scenario)
    }

    fn check(&self) -> Result<(), String> {
        let positive = |key: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("road.{key} = {v}: expected a positive number"))
            }
        };
        let finite = |key: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("road.{key} = {v}: expected a finite number"))
            }
        };
        match *self {
            RoadSpec::PaperBump { a0, b0 } => {
                finite("a0", a0)?;
                finite("b0", b0)
            }
            RoadSpec::Iso8608 {
                class,
                speed,
                harmonics,
                fade_in,
                ..
            } => {
                if !(fade_in >= 0.0 && fade_in.is_finite()) {
                    return Err(format!(
                        "road.fade_in = {fade_in}: expected a non-negative number of seconds"
                    ));
                }
                if iso8608_reference_psd(class).is_none() {
                    return Err(format!(
                        "road.class = '{class}': expected one of A, B, C, D, E, F, G, H"
                    ));
                }
                if !(1..=100_000).contains(&harmonics) {
                    return Err(format!("road.harmonics = {harmonics}: expected 1..100000"));
                }
                positive("speed", speed)
            }
            // an obstacle met at `start`: its size, its length along the road, the speed
            RoadSpec::SmoothBump {
                height: size,
                length,
                speed,
                start,
            }
            | RoadSpec::Pothole {
                depth: size,
                length,
                speed,
                start,
            } => {
                let size_key = if matches!(self, RoadSpec::Pothole { .. }) {
                    "depth"
                } else {
                    "height"
                };
                finite(size_key, size)?;
                positive("length", length)?;
                positive("speed", speed)?;
                finite("start", start)
            }
            RoadSpec::Curb { height, start } => {
                finite("height", height)?;
                finite("start", start)
            }
            RoadSpec::SineSweep {
                amplitude,
                f_start,
                f_end,
                duration,
            } => {
                finite("amplitude", amplitude)?;
                positive("f_start", f_start)?;
                positive("f_end", f_end)?;
                positive("duration", duration)
            }
        }
    }

    pub fn build(&self) -> Road {
        match *self {
            RoadSpec::Iso8608 {
                class,
                speed,
                seed,
                harmonics,
                fade_in,
            } => {
                let g0 = iso8608_reference_psd(class).unwrap_or(0.0);
                let (lo, hi) = ISO8608_BAND;
                let dn = (hi - lo) / harmonics as f64;
                let frequencies: Vec<f64> =
                    (0..harmonics).map(|i| lo + (i as f64 + 0.5) * dn).collect();
                // Each harmonic carries the PSD's power in its band: a_i^2 / 2 = G_d(n_i) dn.
                let amplitudes: Vec<f64> = frequencies
                    .iter()
                    .map(|n| (2.0 * g0 * (n / 0.1).powi(-2) * dn).sqrt())
                    .collect();
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
                let phases: Vec<f64> = (0..harmonics)
                    .map(|_| rng.random_range(0.0..2.0 * PI))
                    .collect();
                let coefficients = amplitudes
                    .iter()
                    .zip(&phases)
                    .map(|(a, phi): (&f64, &f64)| (a * phi.cos(), a * phi.sin()))
                    .collect();
                Road::Harmonics {
                    speed,
                    amplitudes,
                    frequencies,
                    phases,
                    fade_in,
                    coefficients,
                }
            }
            ref other => Road::Spec(other.clone()),
        }
    }
}

impl Road {
    /// r(t) [m]
    pub fn elevation(&self, t: f64) -> f64 {
        match self {
            Road::Harmonics {
                speed,
                frequencies,
                fade_in,
                coefficients,
                ..
            } => {
                // The frequencies are equally spaced, n_i = n_0 + i dn, so the sum is
                // Re[e^(i 2 pi n_0 x) P(w)] with P(w) = sum (a_i e^(i phi_i)) w^i and
                // w = e^(i 2 pi dn x): one complex multiply-add per harmonic (Horner) instead
                // of a cosine; |w| = 1 keeps Horner's rounding at a few ulps of sum |a_i|.
                let x = speed * t;
                let (n0, dn) = match frequencies.as_slice() {
                    [] => return 0.0,
                    [only] => (*only, 0.0),
                    [first, second, ..] => (*first, second - first),
                };
                let w = (2.0 * PI * dn * x).sin_cos();
                let w = Complex(w.1, w.0);
                // four interleaved Horner chains in w^4 (independent, so they overlap in the
                // pipeline): P(w) = P_0(w^4) + w P_1(w^4) + w^2 P_2(w^4) + w^3 P_3(w^4)
                let w2 = w.mul(w);
                let w4 = w2.mul(w2);
                let mut chains = [Complex(0.0, 0.0); 4];
                let blocks = coefficients.chunks_exact(4);
                let tail = blocks.remainder();
                for (j, c) in tail.iter().enumerate() {
                    chains[j] = Complex(c.0, c.1);
                }
                for block in blocks.rev() {
                    for (chain, c) in chains.iter_mut().zip(block) {
                        *chain = chain.mul(w4).add(Complex(c.0, c.1));
                    }
                }
                // (the remainder, the highest powers, started the chains)
                let p = chains[0]
                    .add(w.mul(chains[1]))
                    .add(w2.mul(chains[2]))
                    .add(w2.mul(w).mul(chains[3]));
                let (p_re, p_im) = (p.0, p.1);
                let angle = 2.0 * PI * n0 * x;
                let profile = p_re * angle.cos() - p_im * angle.sin();
                let ramp = if t >= *fade_in {
                    1.0
                } else if t <= 0.0 {
                    0.0
                } else {
                    0.5 * (1.0 - (PI * t / fade_in).cos())
                };
                ramp * profile
            }
            Road::Spec(spec) => match *spec {
                RoadSpec::PaperBump { a0, b0 } => {
                    if (t > 0.2 && t < 0.75) || (t > 1.5 && t < 2.1) {
                        a0 * (1.0 - (b0 * PI * t).sin())
                    } else {
                        0.0
                    }
                }
                RoadSpec::SmoothBump {
                    height,
                    length,
                    speed,
                    start,
                } => {
                    let x = speed * (t - start);
                    if (0.0..=length).contains(&x) {
                        0.5 * height * (1.0 - (2.0 * PI * x / length).cos())
                    } else {
                        0.0
                    }
                }
                RoadSpec::Pothole {
                    depth,
                    length,
                    speed,
                    start,
                } => {
                    let x = speed * (t - start);
                    if (0.0..length).contains(&x) {
                        -depth
                    } else {
                        0.0
                    }
                }
                RoadSpec::Curb { height, start } => {
                    if t >= start {
                        height
                    } else {
                        0.0
                    }
                }
                RoadSpec::SineSweep {
                    amplitude,
                    f_start,
                    f_end,
                    duration,
                } => {
                    if (0.0..=duration).contains(&t) {
                        let phase =
                            2.0 * PI * (f_start * t + 0.5 * (f_end - f_start) * t * t / duration);
                        amplitude * phase.sin()
                    } else {
                        0.0
                    }
                }
                // built into Road::Harmonics
                RoadSpec::Iso8608 { .. } => 0.0,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The profile of a harmonics road at `x` metres as its sum of cosines, written out, and
    /// the sum of its amplitudes (the scale of its rounding).
    fn cosines(road: &Road, x: f64) -> (f64, f64) {
        let Road::Harmonics {
            amplitudes,
            frequencies,
            phases,
            ..
        } = road
        else {
            panic!("harmonics expected");
        };
        let direct = amplitudes
            .iter()
            .zip(frequencies)
            .zip(phases)
            .map(|((a, n), phi)| a * (2.0 * PI * n * x + phi).cos())
            .sum();
        (direct, amplitudes.iter().sum())
    }

    #[test]
    fn paper_bump_steps_as_the_spec_says() {
        let road = RoadSpec::PaperBump { a0: 0.02, b0: 0.3 }.build();
        let jump = |t: f64| (road.elevation(t + 1e-9) - road.elevation(t - 1e-9)).abs();
        // r jumps by 16.3, 7.0, 0.25 and 1.6 mm at 0.2, 0.75, 1.5 and 2.1 s
        for (t, mm) in [(0.2, 16.3), (0.75, 7.0), (1.5, 0.25), (2.1, 1.6)] {
            assert!((jump(t) * 1e3 - mm).abs() < 0.06, "{t}: {}", jump(t) * 1e3);
        }
    }

    /// The variance of the synthesised profile equals the integral of the ISO PSD over the
    /// band, G0 n0^2 (1/n_lo - 1/n_hi), and the same seed gives the same road.
    #[test]
    fn iso8608_variance_matches_the_psd() {
        let spec = RoadSpec::Iso8608 {
            class: 'C',
            speed: 20.0,
            seed: 3,
            harmonics: 2000,
            fade_in: 1.0,
        };
        let road = spec.build();
        let Road::Harmonics { amplitudes, .. } = &road else {
            panic!("harmonics expected");
        };
        let variance: f64 = amplitudes.iter().map(|a| a * a / 2.0).sum();
        let g0 = 256e-6;
        let (lo, hi) = ISO8608_BAND;
        let expected = g0 * 0.01 * (1.0 / lo - 1.0 / hi);
        assert!(
            (variance / expected - 1.0).abs() < 0.01,
            "{variance} vs {expected}"
        );
        let again = spec.build();
        assert_eq!(road.elevation(1.234), again.elevation(1.234));
        // the polynomial form against the sum of cosines written out, over 1e4 s at 20 m/s
        for t in [1.0, 1.5, 7.25, 99.999, 1234.5678, 9999.999] {
            let (direct, scale) = cosines(&road, 20.0 * t);
            let error = (road.elevation(t) - direct).abs() / scale;
            // Far down the road both forms lose phase to f64 (at x = 2e5 m an angle of 3.5e6
            // rad has an ulp of 5e-10 rad), and they round differently
            let bound = if t < 100.0 { 1e-12 } else { 1e-10 };
            assert!(error < bound, "t = {t}: {error:e}");
        }
        // faded in: the car starts on a flat road
        assert_eq!(road.elevation(0.0), 0.0);
    }

    /// The polynomial form for every remainder of the four chains, and for one harmonic.
    #[test]
    fn iso8608_sum_of_any_length_equals_its_cosines() {
        for harmonics in [1, 2, 3, 5, 1003] {
            let road = RoadSpec::Iso8608 {
                class: 'D',
                speed: 15.0,
                seed: 7,
                harmonics,
                fade_in: 0.5,
            }
            .build();
            for t in [0.75, 3.0, 42.42] {
                let (direct, scale) = cosines(&road, 15.0 * t);
                let error = (road.elevation(t) - direct).abs() / scale;
                assert!(error < 1e-12, "{harmonics} harmonics, t = {t}: {error:e}");
            }
        }
    }
}
