//! `Simulation`: a scenario stepped from Python, the GIL released while it steps; poses,
//! velocities and readings come out as numpy arrays of shape (N, …), voltages go in.

use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyList;
use utilitor_core::sim::{Engine, Threads};

use crate::errors::run_error;
use crate::run::{record_to_py, PyScenario};

/// A running scenario (see `utilitor.Simulation`).
#[pyclass(name = "Simulation", module = "utilitor._core")]
pub struct PySimulation {
    engine: Engine,
    threads: Threads,
}

fn rows<'py>(py: Python<'py>, rows: Vec<Vec<f64>>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let width = rows.iter().map(Vec::len).max().unwrap_or(0);
    let padded: Vec<Vec<f64>> = rows
        .into_iter()
        .map(|mut r| {
            r.resize(width, f64::NAN);
            r
        })
        .collect();
    if padded.is_empty() {
        return Ok(PyArray2::zeros(py, [0, width], false));
    }
    Ok(PyArray2::from_vec2(py, &padded)?)
}

#[pymethods]
impl PySimulation {
    /// Sets `scenario` up; `record` keeps every robot's timeline.
    #[new]
    #[pyo3(signature = (scenario, seed = None, duration = None, threads = None, record = false))]
    fn new(
        scenario: &PyScenario,
        seed: Option<u64>,
        duration: Option<f64>,
        threads: Option<usize>,
        record: bool,
    ) -> PyResult<Self> {
        let engine = Engine::new(std::sync::Arc::new(scenario.0.clone()), duration, seed, record).map_err(run_error)?;
        Ok(PySimulation {
            engine,
            threads: Threads::new(threads).map_err(run_error)?,
        })
    }

    /// Runs `n` control periods (fewer at the end of the run); returns how many ran.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: usize) -> PyResult<usize> {
        let (engine, threads) = (&mut self.engine, &self.threads);
        py.detach(|| {
            let mut done = 0;
            while done < n && !engine.done() {
                threads.run(|| engine.step(None))?;
                done += 1;
            }
            Ok(done)
        })
        .map_err(run_error)
    }

    /// Simulated time of the current state, s.
    #[getter]
    fn time(&self) -> f64 {
        self.engine.time()
    }

    /// Whether the run is over.
    #[getter]
    fn done(&self) -> bool {
        self.engine.done()
    }

    /// Threads stepping the robots.
    #[getter]
    fn threads(&self) -> usize {
        self.threads.count()
    }

    /// Poses of G, shape (N, 3): x, y, φ.
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, self.engine.states().map(|s| vec![s.x, s.y, s.phi]).collect())
    }

    /// Speeds, shape (N, 2): u, ω.
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, self.engine.states().map(|s| vec![s.u, s.omega]).collect())
    }

    /// Latest sonar readings, shape (N, S) (REP 117; NaN pads robots with fewer sonars).
    fn readings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, self.engine.sonar_readings().map(Iterator::collect).collect())
    }

    /// Commands the motors from now on: shape (N, 2), e_right and e_left in volts.
    fn set_voltages(&mut self, volts: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let a = volts.as_array();
        if a.ncols() != 2 {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "error: set_voltages: expected shape (N, 2) of (e_right, e_left), got {:?}",
                a.shape()
            )));
        }
        let pairs: Vec<(f64, f64)> = a.rows().into_iter().map(|r| (r[0], r[1])).collect();
        self.engine.set_voltages(&pairs).map_err(run_error)
    }

    /// Hands the motors back to the behaviours.
    fn release(&mut self) {
        self.engine.release();
    }

    /// The record so far, as `utilitor.run` returns it.
    fn record<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyList>, usize, u64, f64)> {
        let r = self.engine.record();
        Ok((record_to_py(py, &r)?, r.steps, r.seed, r.duration))
    }
}
