//! Fixed-step integrators for a [`Dynamics`] right-hand side under a held input.

use super::dynamics::{Dynamics, State, Voltages};

/// Turns below this, rad, take sin δ and cos δ from their series (terms to δ⁷ and δ⁶: the
/// first left out is below 10⁻¹⁸, under the rounding of the result); larger ones call `sin_cos`.
const SMALL_TURN: f64 = 0.02;

/// (sin, cos) of `to`, given `heading` = (sin, cos) of `from`: the angle-sum formulas with
/// δ = to − from, for the stages of a step, where δ is a small fraction of a radian.
fn turned((s, c): (f64, f64), from: f64, to: f64) -> (f64, f64) {
    let d = to - from;
    if d.abs() >= SMALL_TURN {
        return to.sin_cos();
    }
    let d2 = d * d;
    let sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))));
    let cd = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)));
    (s * cd + c * sd, c * cd - s * sd)
}

/// How a step of length h is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classical 4th-order Runge–Kutta: local error O(h⁵), global O(h⁴).
    #[default]
    Rk4,
    /// Forward Euler: global error O(h). For comparisons only.
    Euler,
}

impl Integrator {
    /// One step of length `h` from `s` with the voltages `e` held over it.
    ///
    /// ```
    /// use utilitor_core::robot::{Dynamics, Integrator, State, Voltages};
    /// // ẋ = u with u constant: both methods are exact.
    /// struct Coast;
    /// impl Dynamics for Coast {
    ///     fn derivative_at(&self, s: &State, _: Voltages, _: (f64, f64)) -> State {
    ///         State { x: s.u, ..State::default() }
    ///     }
    /// }
    /// let s = State { u: 2.0, ..State::default() };
    /// assert_eq!(Integrator::Rk4.step(&Coast, &s, Voltages::default(), 0.5).x, 1.0);
    /// ```
    pub fn step(self, f: &impl Dynamics, s: &State, e: Voltages, h: f64) -> State {
        match self {
            Integrator::Euler => *s + f.derivative(s, e) * h,
            Integrator::Rk4 => {
                // sin φ and cos φ once; each later stage's heading is φ turned by a small δ.
                let heading = s.phi.sin_cos();
                let k1 = f.derivative_at(s, e, heading);
                let s2 = *s + k1 * (0.5 * h);
                let k2 = f.derivative_at(&s2, e, turned(heading, s.phi, s2.phi));
                let s3 = *s + k2 * (0.5 * h);
                let k3 = f.derivative_at(&s3, e, turned(heading, s.phi, s3.phi));
                let s4 = *s + k3 * h;
                let k4 = f.derivative_at(&s4, e, turned(heading, s.phi, s4.phi));
                *s + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turned_heading_is_sin_cos_to_the_last_bits() {
        for k in -300..=300 {
            let from = f64::from(k) * 0.0731;
            for j in -50..=50 {
                let to = from + f64::from(j) * 0.000_45;
                let (s, c) = turned(from.sin_cos(), from, to);
                let (s0, c0) = to.sin_cos();
                assert!((s - s0).abs() <= 4e-16 && (c - c0).abs() <= 4e-16, "{from} → {to}");
            }
        }
    }
}
