//! Fixed-step integrators for a [`Dynamics`] right-hand side under a held input.

use super::dynamics::{Dynamics, State, Voltages};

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
    ///     fn derivative(&self, s: &State, _: Voltages) -> State { State { x: s.u, ..State::default() } }
    /// }
    /// let s = State { u: 2.0, ..State::default() };
    /// assert_eq!(Integrator::Rk4.step(&Coast, &s, Voltages::default(), 0.5).x, 1.0);
    /// ```
    pub fn step(self, f: &impl Dynamics, s: &State, e: Voltages, h: f64) -> State {
        match self {
            Integrator::Euler => *s + f.derivative(s, e) * h,
            Integrator::Rk4 => {
                let k1 = f.derivative(s, e);
                let k2 = f.derivative(&(*s + k1 * (0.5 * h)), e);
                let k3 = f.derivative(&(*s + k2 * (0.5 * h)), e);
                let k4 = f.derivative(&(*s + k3 * h), e);
                *s + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
            }
        }
    }
}
