//! What a robot senses: sonars (alone or in arrays), odometry, a bumper, a colour-blob camera.
//!
//! Units are SI, angles radians; sensor poses are in `base_link`, which sits at the axle centre B
//! (REP 105). Ranges follow REP 117. Every random draw is seeded per robot and device
//! ([`rng`]), so the same seed gives the same readings.
//!
//! - [`sensor`]: the `sensors:` list of a robot file ([`SensorSpec`]) and the built
//!   [`Sensors`] with their [`Reading`]s.
//! - [`sonar`]: the ultrasonic range sensor; [`sonar_model`]: transducers supplying defaults;
//!   [`sonar_array`]: ready-made arrays.
//! - [`odometry`], [`bumper`], [`camera`]: the other devices.
//! - [`state`]: readings held between firings during a run ([`SensorState`]).

pub mod bumper;
pub mod camera;
pub mod odometry;
pub mod rng;
pub mod sensor;
pub mod sonar;
pub mod sonar_array;
pub mod sonar_model;
pub mod state;

pub use sensor::{read_sensors, Reading, Sensor, SensorSpec, Sensors};
pub use state::{Body, SensorState};

use crate::world::{Bodies, World};

/// What the sensors see at one instant: the world at time `t` and the other robots' bodies.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    /// The world.
    pub world: &'a World,
    /// Simulated time, s: moving obstacles are where they are then.
    pub t: f64,
    /// The other robots.
    pub bodies: Bodies<'a>,
}
