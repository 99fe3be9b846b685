//! `Robot`: a newtype over the core's assembled robot.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use utilitor_core::robot::{Model, Robot, RobotSpec, PRESETS};

use crate::errors::load_error;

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

    /// Every parameter of the robot file, defaults filled in, as nested dicts.
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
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
        Ok(d)
    }
}

/// The built-in presets as `(key, summary, source)`.
#[pyfunction]
pub fn presets() -> Vec<(&'static str, &'static str, &'static str)> {
    PRESETS.iter().map(|p| (p.key, p.summary, p.source)).collect()
}
