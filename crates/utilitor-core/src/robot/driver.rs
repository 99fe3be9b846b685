//! The driver electronics of Fig. 2(a): the gain block, then saturation at the supply.
//!
//! E = clamp(gain·E_cmd, −E_max, E_max) for each motor.

use super::dynamics::Voltages;

/// Gain and saturation between a commanded and an applied voltage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driver {
    /// Gain of the electronics, V/V.
    pub gain: f64,
    /// E_max, the largest voltage the driver can apply, V.
    pub max_voltage: f64,
}

impl Driver {
    /// The voltages applied for commanded ones.
    ///
    /// ```
    /// use utilitor_core::robot::{Driver, Voltages};
    /// let d = Driver { gain: 2.0, max_voltage: 12.0 };
    /// assert_eq!(d.apply(Voltages { right: 4.0, left: -9.0 }), Voltages { right: 8.0, left: -12.0 });
    /// ```
    pub fn apply(&self, commanded: Voltages) -> Voltages {
        let e = |v: f64| (self.gain * v).clamp(-self.max_voltage, self.max_voltage);
        Voltages {
            right: e(commanded.right),
            left: e(commanded.left),
        }
    }
}
