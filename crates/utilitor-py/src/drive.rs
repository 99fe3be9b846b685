//! `drive`: the open-loop run, columns returned as numpy arrays (moved, not copied).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use utilitor_core::robot::Integrator;
use utilitor_core::scenario::schedule::Step;
use utilitor_core::scenario::Schedule;
use utilitor_core::sim::{self, Setting, Timing, COLUMNS, CSV_COLUMNS};

use crate::errors::{load_error, run_error};
use crate::robot::PyRobot;
use crate::world::PyWorld;

/// A schedule from a CSV file.
#[pyfunction]
pub fn read_schedule(path: std::path::PathBuf) -> PyResult<Vec<(f64, f64, f64)>> {
    let s = Schedule::from_csv_file(&path).map_err(load_error)?;
    Ok(s.steps().iter().map(|s| (s.t, s.e_right, s.e_left)).collect())
}

/// Runs `robot` under the schedule rows `(t, e_right, e_left)` from G at `pose`, in `world` if
/// given; returns `({column: array}, [collision times])`.
#[pyfunction]
#[pyo3(signature = (robot, steps, duration, dt, control_period, name = "schedule", world = None, pose = (0.0, 0.0, 0.0)))]
#[allow(
    clippy::too_many_arguments,
    reason = "mirrors the keyword arguments of utilitor.drive"
)]
pub fn drive<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    steps: Vec<(f64, f64, f64)>,
    duration: f64,
    dt: f64,
    control_period: f64,
    name: &str,
    world: Option<&PyWorld>,
    pose: (f64, f64, f64),
) -> PyResult<(Bound<'py, PyDict>, Vec<f64>)> {
    let steps = steps
        .into_iter()
        .map(|(t, e_right, e_left)| Step { t, e_right, e_left })
        .collect();
    let schedule = Schedule::from_steps(name, steps, 1).map_err(load_error)?;
    let timing = Timing { dt, control_period };
    let start = utilitor_core::math::Pose::new(pose.0, pose.1, pose.2);
    let setting = Setting {
        start,
        world: world.map(|w| &w.0),
    };
    let run = py
        .detach(|| sim::drive(&robot.0, &schedule, duration, timing, Integrator::Rk4, setting))
        .map_err(run_error)?;
    let out = PyDict::new(py);
    let (columns, collisions) = run.into_columns();
    for (name, column) in columns {
        let array: Bound<'py, PyArray1<f64>> = column.into_pyarray(py);
        out.set_item(name, array)?;
    }
    Ok((out, collisions))
}

/// The names of the recorded columns, and how many of them form `trajectory.csv`.
#[pyfunction]
pub fn trajectory_columns() -> (Vec<&'static str>, usize) {
    (COLUMNS.to_vec(), CSV_COLUMNS)
}
