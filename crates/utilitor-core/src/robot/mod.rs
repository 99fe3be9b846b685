//! The robot: a type (2,0) differential-drive vehicle whose motion comes from the voltages on its
//! two DC motors — the chain of the paper's Fig. 2(a), one block per file.
//!
//! - [`spec`]: the robot file ([`RobotSpec`]), validated; [`preset`]: the built-in robots.
//! - [`driver`]: the electronics, gain then saturation ([`Driver`]).
//! - [`motor`]: eq. (4)-(5), currents, torque, gear referral ([`Motor`]).
//! - [`dynamics`]: the model interface ([`Dynamics`], [`State`], [`Voltages`]) and registry
//!   ([`Model`], [`MODELS`]); implementations are `dynamics_<assumption>`:
//!   [`dynamics_voltage`] (eq. 6) and [`dynamics_identified`] (θ1…θ6).
//! - [`integrator`]: RK4 and Euler steps ([`Integrator`]).
//! - [`vehicle`]: the assembled [`Robot`] and what it reports per instant ([`Sample`]).

pub mod driver;
pub mod dynamics;
pub mod dynamics_identified;
pub mod dynamics_voltage;
pub mod integrator;
pub mod motor;
pub mod preset;
pub mod spec;
pub mod vehicle;

pub use driver::Driver;
pub use dynamics::{kinematics, Dynamics, Model, ModelInfo, State, StateOf, Voltages, MODELS};
pub use dynamics_identified::IdentifiedDynamics;
pub use dynamics_voltage::{Constants, VoltageDynamics, VoltageLanes};
pub use integrator::{Field, Held, Integrator, Stepped};
pub use motor::Motor;
pub use preset::{Preset, PRESETS};
pub use spec::{DriverSpec, ModelKey, MotorSpec, RobotSpec};
pub use vehicle::{Robot, Sample};
