//! `drive`: the open-loop run, columns returned as numpy arrays (moved, not copied).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use utilitor_core::robot::Integrator;
use utilitor_core::scenario::schedule::Step;
use utilitor_core::scenario::Schedule;
use utilitor_core::sim::{self, Timing, COLUMNS, CSV_COLUMNS};

use crate::errors::{load_error, run_error};
use crate::robot::PyRobot;

/// A schedule from a CSV file.
#[pyfunction]
pub fn read_schedule(path: std::path::PathBuf) -> PyResult<Vec<(f64, f64, f64)>> {
    let s = Schedule::from_csv_file(&path).map_err(load_error)?;
    Ok(s.steps().iter().map(|s| (s.t, s.e_right, s.e_left)).collect())
}

/// Runs `robot` under the schedule rows `(t, e_right, e_left)`; returns `{column: array}`.
#[pyfunction]
#[pyo3(signature = (robot, steps, duration, dt, control_period, name = "schedule"))]
pub fn drive<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    steps: Vec<(f64, f64, f64)>,
    duration: f64,
    dt: f64,
    control_period: f64,
    name: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let steps = steps
        .into_iter()
        .map(|(t, e_right, e_left)| Step { t, e_right, e_left })
        .collect();
    let schedule = Schedule::from_steps(name, steps, 1).map_err(load_error)?;
    let timing = Timing { dt, control_period };
    let run = py
        .detach(|| sim::drive(&robot.0, &schedule, duration, timing, Integrator::Rk4))
        .map_err(run_error)?;
    let out = PyDict::new(py);
    for (name, column) in run.into_columns() {
        let array: Bound<'py, PyArray1<f64>> = column.into_pyarray(py);
        out.set_item(name, array)?;
    }
    Ok(out)
}

/// The names of the recorded columns, and how many of them form `trajectory.csv`.
#[pyfunction]
pub fn trajectory_columns() -> (Vec<&'static str>, usize) {
    (COLUMNS.to_vec(), CSV_COLUMNS)
}
