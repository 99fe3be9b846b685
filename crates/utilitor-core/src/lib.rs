//! # utilitor-core
//!
//! The pure-Rust core of utilitor: the system of Delgado-Mata, Velázquez and Gutiérrez,
//! *Behavioural Architecture for a Differential-Drive Mobile Robot* (the IVWAN robot).
//!
//! A type (2,0) robot — two fixed traction wheels on one axle, each on its own DC motor, and a
//! passive caster — moves under the voltages on its motors exactly as the paper's eq. (6) says:
//! the driver electronics turn commands into voltages, the motors (eq. 4-5) turn voltages into
//! torques and currents, and the vehicle dynamics turn torques into motion of the centre of mass
//! G. Units are SI, angles radians, frames REP 103 (x forward, y left, yaw counter-clockwise).
//!
//! - [`behaviour`]: the BSA — curves, synthesis (eqs. 10–12), conditions, patterns, packets, scripts, drives.
//! - [`robot`]: the robot file, presets, driver, motors, dynamics models, integrators.
//! - [`sim`]: simulated time and runs ([`sim::drive()`]: open loop under a voltage schedule).
//! - [`sensing`]: sonar cones and arrays, odometry, bumper, camera; seeded noise.
//! - [`world`]: walls, shapes, ROS occupancy maps, moving obstacles; raycasts and free space.
//! - [`scenario`]: input files with every value's place, and the errors that name it.
//! - [`math`]: [`math::Vec2`] and [`math::Pose`].
//!
//! Nothing here draws, prints, reads the clock or knows about Python.

#![warn(missing_docs)]

pub mod behaviour;
pub mod math;
pub mod robot;
pub mod scenario;
pub mod sensing;
pub mod sim;
pub mod world;
