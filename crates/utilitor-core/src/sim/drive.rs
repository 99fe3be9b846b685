//! Open-loop driving: a robot under a voltage schedule, the run behind `utilitor drive`.

use super::error::RunError;
use super::timing::Timing;
use super::trajectory::Trajectory;
use crate::robot::{Integrator, Robot, State, Voltages};
use crate::scenario::Schedule;

/// Runs `robot` from rest at the origin (x = y = φ = 0) for `duration` seconds under `schedule`.
///
/// At each control instant t_k the schedule is sampled, passed through the driver (gain, then
/// saturation) and held until t_k+1 while the dynamics are integrated with `integrator` in steps
/// of at most `timing.dt`. One row is recorded per instant, from t = 0 to `duration` inclusive:
/// the state at t_k, the voltages applied from t_k on, and what follows from them.
///
/// ```
/// use utilitor_core::robot::{Integrator, Robot, RobotSpec};
/// use utilitor_core::scenario::Schedule;
/// use utilitor_core::sim::{drive, Timing};
/// let robot = Robot::new(RobotSpec::preset("ivwan").unwrap());
/// let schedule = Schedule::from_csv("s", "t,e_right,e_left\n0,12,12\n").unwrap();
/// let run = drive(&robot, &schedule, 1.0, Timing::default(), Integrator::Rk4).unwrap();
/// assert_eq!(run.len(), 21);
/// assert!(run.column("x").unwrap()[20] > 0.0);
/// ```
pub fn drive(
    robot: &Robot,
    schedule: &Schedule,
    duration: f64,
    timing: Timing,
    integrator: Integrator,
) -> Result<Trajectory, RunError> {
    timing.validate()?;
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(RunError::BadSetting {
            name: "duration",
            message: format!("must be a time ≥ 0 s, got {duration}"),
        });
    }
    let instants = timing.instants(duration);
    let mut run = Trajectory::with_capacity(instants.len());
    let mut state = State::default();
    let mut steps = 0;
    for (k, &t) in instants.iter().enumerate() {
        let (e_right, e_left) = schedule.at(t);
        let e = robot.driver.apply(Voltages {
            right: e_right,
            left: e_left,
        });
        record(&mut run, robot, t, &state, e);
        let Some(&next) = instants.get(k + 1) else { break };
        let (n, h) = timing.substeps(next - t);
        for j in 1..=n {
            state = integrator.step(robot, &state, e, h);
            steps += 1;
            if let Some(variable) = state.first_non_finite() {
                let value = state.to_array()[State::NAMES.iter().position(|v| *v == variable).unwrap_or(0)];
                return Err(RunError::NonFinite {
                    robot: robot.spec.name.clone(),
                    variable,
                    value,
                    time: t + j as f64 * h,
                    step: steps,
                });
            }
        }
    }
    Ok(run)
}

fn record(run: &mut Trajectory, robot: &Robot, t: f64, s: &State, e: Voltages) {
    let p = robot.sample(s, e);
    run.push([
        t,
        s.x,
        s.y,
        s.phi,
        s.u,
        s.omega,
        e.right,
        e.left,
        p.omega_wheels.0,
        p.omega_wheels.1,
        p.currents.0,
        p.currents.1,
        p.power.0,
        p.power.1,
        p.axle_center.0,
        p.axle_center.1,
    ]);
}
