//! `Robot`: a newtype over the core's assembled robot.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use utilitor_core::math::Pose;
use utilitor_core::robot::{Model, Robot, RobotSpec, PRESETS};
use utilitor_core::sensing::{Reading, Scene, Sensor};

use crate::errors::load_error;
use crate::world::PyWorld;

/// The pose of `base_link` (the axle centre B) for the pose (x, y, φ) of G.
pub fn base_of(robot: &Robot, (x, y, phi): (f64, f64, f64)) -> Pose {
    let b = robot.spec.com_offset;
    Pose::new(x - b * phi.cos(), y - b * phi.sin(), phi)
}

fn reading<'py>(py: Python<'py>, r: &Reading) -> PyResult<Bound<'py, PyAny>> {
    Ok(match r {
        Reading::Range(v) => v.into_pyobject(py)?.into_any(),
        Reading::Contact(c) => c.into_pyobject(py)?.to_owned().into_any(),
        Reading::Odometry(o) => {
            let d = PyDict::new(py);
            d.set_item("x", o.pose.position.x)?;
            d.set_item("y", o.pose.position.y)?;
            d.set_item("yaw", o.pose.yaw)?;
            d.set_item("u", o.u)?;
            d.set_item("omega", o.omega)?;
            d.into_any()
        }
        Reading::Blobs(blobs) => {
            let l = PyList::empty(py);
            for b in blobs {
                let d = PyDict::new(py);
                d.set_item("color", &b.color)?;
                d.set_item("bearing", b.bearing)?;
                d.set_item("distance", b.distance)?;
                l.append(d)?;
            }
            l.into_any()
        }
    })
}

/// A differential-drive robot (see `utilitor.Robot`).
#[pyclass(name = "Robot", module = "utilitor._core", frozen)]
pub struct PyRobot(pub Robot);

#[pymethods]
impl PyRobot {
    /// Loads a robot file.
    #[staticmethod]
    fn from_yaml(path: std::path::PathBuf) -> PyResult<Self> {
        Ok(PyRobot(Robot::new(RobotSpec::load(&path).map_err(load_error)?)))
    }

    /// A built-in preset.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        Ok(PyRobot(Robot::new(RobotSpec::preset(name).map_err(load_error)?)))
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        &self.0.spec.name
    }

    /// `"voltage"` or `"identified"`.
    #[getter]
    fn model(&self) -> &'static str {
        match self.0.model {
            Model::Voltage(_) => "voltage",
            Model::Identified(_) => "identified",
        }
    }

    /// Derived constants: a1…a4 of eq. (6), the time constants near rest, the top speed,
    /// the wheel-referred motor constants; θ1…θ6 for the identified model.
    fn constants<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.0;
        let vm = &r.voltage_model;
        let c = vm.constants;
        let d = PyDict::new(py);
        for (k, v) in [
            ("a1", c.a1),
            ("a2", c.a2),
            ("a3", c.a3),
            ("a4", c.a4),
            ("tau_u", vm.tau_u()),
            ("tau_omega", vm.tau_omega()),
            ("top_speed", r.top_speed()),
            ("torque_constant_wheel", r.motor.torque_constant),
            ("back_emf_constant_wheel", r.motor.back_emf_constant),
            ("wheel_inertia_total", r.motor.inertia),
        ] {
            d.set_item(k, v)?;
        }
        if let Some(theta) = r.spec.theta {
            d.set_item("theta", theta.to_vec())?;
        }
        Ok(d)
    }

    /// Every reading of every sensor with G at `pose` = (x, y, φ) in `world` at time `t`.
    #[pyo3(signature = (world, pose, t = 0.0, seed = 0))]
    fn sense<'py>(
        &self,
        py: Python<'py>,
        world: &PyWorld,
        pose: (f64, f64, f64),
        t: f64,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let scene = Scene {
            world: &world.0,
            t,
            bodies: None,
        };
        let readings = self
            .0
            .sensors
            .probe(&scene, base_of(&self.0, pose), self.0.spec.body_radius, seed, 0);
        let d = PyDict::new(py);
        for (name, r) in &readings {
            d.set_item(name, reading(py, r)?)?;
        }
        Ok(d)
    }

    /// Each sonar's rays from G at `pose`: `{name: [(x0, y0, yaw, distance or inf, echoes), ...]}`.
    #[pyo3(signature = (world, pose, t = 0.0))]
    fn sonar_rays<'py>(
        &self,
        py: Python<'py>,
        world: &PyWorld,
        pose: (f64, f64, f64),
        t: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let scene = Scene {
            world: &world.0,
            t,
            bodies: None,
        };
        let base = base_of(&self.0, pose);
        let d = PyDict::new(py);
        for s in &self.0.sensors.list {
            if let Sensor::Sonar(sonar) = s {
                let rays: Vec<(f64, f64, f64, f64, bool)> = sonar
                    .trace(&scene, base.into())
                    .map(|r| {
                        (
                            r.ray.origin.x,
                            r.ray.origin.y,
                            r.ray.dir.y.atan2(r.ray.dir.x),
                            r.distance.unwrap_or(f64::INFINITY),
                            r.echoes,
                        )
                    })
                    .collect();
                d.set_item(&sonar.spec.name, rays)?;
            }
        }
        Ok(d)
    }

    /// Every parameter of the robot file, defaults filled in, as nested dicts.
    pub fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.0.spec;
        let motor = PyDict::new(py);
        let m = &s.motor;
        for (k, v) in [
            ("resistance", m.resistance),
            ("torque_constant", m.torque_constant),
            ("back_emf_constant", m.back_emf_constant),
            ("wheel_inertia", m.wheel_inertia),
            ("viscous_friction", m.viscous_friction),
            ("gear_ratio", m.gear_ratio),
            ("rotor_inertia", m.rotor_inertia),
        ] {
            motor.set_item(k, v)?;
        }
        let driver = PyDict::new(py);
        driver.set_item("gain", s.driver.gain)?;
        driver.set_item("max_voltage", s.driver.max_voltage)?;
        let d = PyDict::new(py);
        d.set_item("name", &s.name)?;
        d.set_item("preset", &s.preset)?;
        d.set_item("model", self.model())?;
        d.set_item("theta", s.theta.map(|t| t.to_vec()))?;
        for (k, v) in [
            ("mass", s.mass),
            ("inertia", s.inertia),
            ("wheel_radius", s.wheel_radius),
            ("tire_radius", s.tire_radius()),
            ("wheel_separation", s.wheel_separation),
            ("com_offset", s.com_offset),
            ("body_radius", s.body_radius),
        ] {
            d.set_item(k, v)?;
        }
        d.set_item("motor", motor)?;
        d.set_item("driver", driver)?;
        let sensors = PyList::empty(py);
        for sensor in &self.0.sensors.list {
            let sd = PyDict::new(py);
            match sensor {
                Sensor::Sonar(s) => {
                    let p = &s.spec;
                    sd.set_item("name", &p.name)?;
                    sd.set_item("type", "sonar")?;
                    sd.set_item("model", &p.model)?;
                    for (k, v) in [
                        ("x", p.x),
                        ("y", p.y),
                        ("yaw", p.yaw),
                        ("field_of_view", p.field_of_view),
                        ("min_range", p.min_range),
                        ("max_range", p.max_range),
                        ("critical_angle", p.critical_angle),
                        ("dropout", p.dropout),
                        ("update_rate", p.update_rate),
                    ] {
                        sd.set_item(k, v)?;
                    }
                    sd.set_item("rays", p.rays)?;
                    sd.set_item("group", p.group)?;
                }
                Sensor::Camera(c) => {
                    sd.set_item("name", &c.name)?;
                    sd.set_item("type", "camera")?;
                    for (k, v) in [
                        ("x", c.x),
                        ("y", c.y),
                        ("yaw", c.yaw),
                        ("field_of_view", c.field_of_view),
                        ("max_range", c.max_range),
                    ] {
                        sd.set_item(k, v)?;
                    }
                }
                Sensor::Odometry(o) => {
                    sd.set_item("name", &o.name)?;
                    sd.set_item("type", "odometry")?;
                    sd.set_item("slip", o.slip)?;
                }
                Sensor::Bumper(b) => {
                    sd.set_item("name", &b.name)?;
                    sd.set_item("type", "bumper")?;
                    sd.set_item("margin", b.margin)?;
                }
            }
            sensors.append(sd)?;
        }
        d.set_item("sensors", sensors)?;
        Ok(d)
    }
}

/// The built-in presets as `(key, summary, source)`.
#[pyfunction]
pub fn presets() -> Vec<(&'static str, &'static str, &'static str)> {
    PRESETS.iter().map(|p| (p.key, p.summary, p.source)).collect()
}
