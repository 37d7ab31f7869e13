//! The design check of docs/model.md: the reduced-order dynamics on the sliding
//! surface and the reaching margin.
//!
//! On s = 0 the wheel velocity is x4 = -c1 x1 - c2 x2 - c3 x3, and the equivalent control
//! (ds/dt = 0 with r = 0) leaves M_s dx3/dt = -(M_s M_u / D) (c1 x3 + c2 x4 - K_t x2 / M_u)
//! with D = c3 M_u - M_s. In the states (x1, x2, x3):
//!
//!   dx1/dt = x3
//!   dx2/dt = -c1 x1 - c2 x2 - c3 x3
//!   dx3/dt = (c1 c2 M_u x1 + (c2^2 M_u + K_t) x2 + (c2 c3 - c1) M_u x3) / D
//!
//! whose characteristic polynomial is D L^3 + (c1 M_u - c2 M_s) L^2 + c3 K_t L + c1 K_t.

use nalgebra::{Complex, Matrix3, Schur};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceCheck {
    /// Ordered by decreasing real part (then decreasing imaginary part): pole 1 decides
    /// stability.
    pub poles: [Complex<f64>; 3],
    /// Coefficients of L^3, L^2, L, 1.
    pub characteristic_polynomial: [f64; 4],
    pub stable: bool,
    /// K_t h / M_u: the switching gain W needed to reach the surface for |r| <= h.
    pub required_reaching_gain: f64,
    /// W - K_t h / M_u
    pub reaching_margin: f64,
}

pub struct SurfaceDesign {
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    pub reaching_gain: f64,
    pub m_s: f64,
    pub m_u: f64,
    pub k_t: f64,
    pub road_bound: f64,
}

impl SurfaceDesign {
    pub fn reduced_dynamics(&self) -> Matrix3<f64> {
        let SurfaceDesign {
            c1,
            c2,
            c3,
            m_u,
            k_t,
            ..
        } = *self;
        let d = c3 * m_u - self.m_s;
        #[rustfmt::skip]
        let a = Matrix3::new(
            0.0, 0.0, 1.0,
            -c1, -c2, -c3,
            c1 * c2 * m_u / d, (c2 * c2 * m_u + k_t) / d, (c2 * c3 - c1) * m_u / d,
        );
        a
    }

    pub fn check(&self) -> Result<SurfaceCheck, String> {
        let denominator = self.c3 * self.m_u - self.m_s;
        if denominator == 0.0 {
            return Err(format!(
                "c3 M_u - M_s = 0 (c3 = {}, M_u = {}, M_s = {}): the equivalent control does not exist",
                self.c3, self.m_u, self.m_s
            ));
        }
        let a = self.reduced_dynamics();
        if a.iter().any(|v| !v.is_finite()) {
            return Err("the reduced-order sliding dynamics overflow for these parameters".into());
        }
        let schur = Schur::try_new(a, f64::EPSILON, 10_000)
            .ok_or("the eigenvalues of the reduced-order sliding dynamics did not converge")?;
        let eig = schur.complex_eigenvalues();
        let polynomial = [
            denominator,
            self.c1 * self.m_u - self.c2 * self.m_s,
            self.c3 * self.k_t,
            self.c1 * self.k_t,
        ];
        let mut poles = [eig[0], eig[1], eig[2]].map(|p| polish(&polynomial, p));
        poles.sort_by(|p, q| q.re.total_cmp(&p.re).then(q.im.total_cmp(&p.im)));
        let required_reaching_gain = self.k_t * self.road_bound / self.m_u;
        Ok(SurfaceCheck {
            poles,
            characteristic_polynomial: polynomial,
            stable: poles.iter().all(|p| p.re < 0.0),
            required_reaching_gain,
            reaching_margin: self.reaching_gain - required_reaching_gain,
        })
    }
}

/// Newton steps on the characteristic polynomial from an eigenvalue of the reduced dynamics.
/// The matrix's entries span six orders of magnitude for stiff surfaces (comfort's poles are
/// -2286 and -0.67 +- 14.9j), which costs the eigenvalue solver digits in the small real parts;
/// a few steps on the polynomial restore them. A step is kept only while it shrinks |p|.
fn polish(coefficients: &[f64; 4], start: Complex<f64>) -> Complex<f64> {
    let value = |z: Complex<f64>| {
        coefficients
            .iter()
            .fold(Complex::new(0.0, 0.0), |acc, c| acc * z + c)
    };
    let slope = |z: Complex<f64>| {
        let [a, b, c, _] = *coefficients;
        (z * (3.0 * a) + 2.0 * b) * z + c
    };
    let mut z = start;
    for _ in 0..8 {
        let d = slope(z);
        if d.norm() == 0.0 {
            break;
        }
        let mut next = z - value(z) / d;
        if start.im == 0.0 {
            next.im = 0.0;
        }
        if !(next.re.is_finite() && next.im.is_finite()) || value(next).norm() >= value(z).norm() {
            break;
        }
        z = next;
    }
    z
}

impl SurfaceCheck {
    pub fn poles_text(&self) -> String {
        self.poles
            .iter()
            .map(|p| {
                if p.im == 0.0 {
                    format!("{:.4}", p.re)
                } else {
                    format!("{:.4}{:+.4}j", p.re, p.im)
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn design(c1: f64, c2: f64, c3: f64) -> SurfaceDesign {
        SurfaceDesign {
            c1,
            c2,
            c3,
            reaching_gain: 60.0,
            m_s: 443.0,
            m_u: 40.0,
            k_t: 124660.0,
            road_bound: 0.0163,
        }
    }

    /// The eigenvalues must be the roots of the characteristic polynomial written in the
    /// spec, evaluated here by Horner's rule: an independent route to the same poles.
    #[test]
    fn poles_are_roots_of_the_spec_polynomial() {
        for (c1, c2, c3) in [
            (1.0, 6.0, 8.0),
            (291.13, -213.78, 51.19),
            (50.0, 10.0, 20.0),
        ] {
            let check = design(c1, c2, c3).check().expect("check");
            let [p3, p2, p1, p0] = [
                c3 * 40.0 - 443.0,
                c1 * 40.0 - c2 * 443.0,
                c3 * 124660.0,
                c1 * 124660.0,
            ];
            for pole in check.poles {
                let value = ((pole * p3 + p2) * pole + p1) * pole + p0;
                let scale = p3.abs() * pole.norm().powi(3) + p0.abs();
                assert!(value.norm() < 1e-10 * scale, "{pole} gives {value}");
            }
        }
    }
}
