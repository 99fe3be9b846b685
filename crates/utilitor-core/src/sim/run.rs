//! Running a scenario: every control period each robot senses (all against one snapshot of the
//! world and of the other robots), then decides (stimuli → scripts and packets → patterns →
//! synthesis → volts), then moves (RK4 under the held voltages, stopping at obstacles and other
//! robots), then its drives, goals and chargers are updated. No robot reads another's
//! half-updated state, so the order of robots changes nothing.

use super::collision::{axle_center, resolve, touches, RELEASE};
use super::error::RunError;
use super::scenario::Scenario;
use crate::behaviour::script::Change;
use crate::behaviour::stimulus::{bearing, wander, Builtin};
use crate::behaviour::{Callbacks, Dof};
use crate::math::{Pose, Vec2};
use crate::robot::{Integrator, State, Voltages};
use crate::sensing::rng::Stream;
use crate::sensing::{Body, Reading, Scene, SensorState};

/// What happened, for `summary.json` and the pictures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// A script was pushed.
    ScriptPushed,
    /// A script finished and was popped.
    ScriptPopped,
    /// A packet became active.
    PacketActivated,
    /// A packet was retired.
    PacketRetired,
    /// A goal was reached.
    GoalReached,
    /// The body touched an obstacle or a robot.
    Collision,
    /// The robot came onto a charger.
    ChargingStarted,
    /// The robot left a charger.
    ChargingFinished,
}

impl EventKind {
    /// The key in `summary.json`.
    pub fn key(self) -> &'static str {
        match self {
            EventKind::ScriptPushed => "script_pushed",
            EventKind::ScriptPopped => "script_popped",
            EventKind::PacketActivated => "packet_activated",
            EventKind::PacketRetired => "packet_retired",
            EventKind::GoalReached => "goal_reached",
            EventKind::Collision => "collision",
            EventKind::ChargingStarted => "charging_started",
            EventKind::ChargingFinished => "charging_finished",
        }
    }
}

/// One event.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// When, s.
    pub t: f64,
    /// What.
    pub kind: EventKind,
    /// Of which script, packet, goal, obstacle or charger.
    pub name: String,
}

/// One robot's run: a timeline of columns and its events.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotRecord {
    /// The robot's name.
    pub name: String,
    /// Column names: see [`RobotRecord::FIXED`], then every stimulus, then `PATTERN.response` and
    /// `PATTERN.utility` per pattern (NaN while inactive), then `translate.*`, `rotate.*`, then
    /// `script` and `packet` (indices into `scripts` and `packets`; −1: none).
    pub columns: Vec<String>,
    /// One vector per column, one value per control instant.
    pub data: Vec<Vec<f64>>,
    /// Events in time order.
    pub events: Vec<Event>,
    /// Script names.
    pub scripts: Vec<String>,
    /// Packet names.
    pub packets: Vec<String>,
    /// Pattern names.
    pub patterns: Vec<String>,
    /// Stimulus names.
    pub stimuli: Vec<String>,
    /// Path length of G, m.
    pub distance: f64,
    /// Number of collisions.
    pub collisions: usize,
    /// Final pose of G.
    pub final_pose: Pose,
    /// Final battery level, if the robot has a battery drive.
    pub battery_final: Option<f64>,
    /// Goals reached.
    pub goals_reached: usize,
    /// Energy drawn by the motors, ∫ΣE·i dt, J.
    pub energy: f64,
}

impl RobotRecord {
    /// The first columns of every timeline.
    pub const FIXED: [&'static str; 11] = [
        "t", "x", "y", "phi", "u", "omega", "e_right", "e_left", "i_right", "i_left", "contact",
    ];
}

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// One record per robot.
    pub robots: Vec<RobotRecord>,
    /// Control periods run.
    pub steps: usize,
    /// The seed used.
    pub seed: u64,
    /// The duration run, s.
    pub duration: f64,
}

struct Live {
    state: State,
    sensors: SensorState,
    values: Vec<f64>,
    goal: usize,
    contact: bool,
    charging: Option<usize>,
    voltages: Voltages,
    record: RobotRecord,
}

/// Every body of the snapshot but robot `i`'s.
fn others_of(bodies: &[(Vec2, f64)], i: usize) -> Vec<(Vec2, f64)> {
    bodies
        .iter()
        .enumerate()
        .filter(|(j, _)| *j != i)
        .map(|(_, b)| *b)
        .collect()
}

fn nearest(from: Vec2, yaw: f64, points: impl Iterator<Item = Vec2>) -> (f64, f64) {
    points
        .map(|p| ((p - from).norm(), bearing(from, yaw, p)))
        .fold((f64::INFINITY, 0.0), |best, d| if d.0 < best.0 { d } else { best })
}

/// Runs `scenario` for `duration` (default: the scenario's) with `seed` (default: the
/// scenario's). `progress(fraction)` is called now and then.
pub fn run(
    scenario: &Scenario,
    duration: Option<f64>,
    seed: Option<u64>,
    callbacks: Option<&dyn Callbacks>,
    progress: &mut dyn FnMut(f64),
) -> Result<Record, RunError> {
    let timing = scenario.timing;
    timing.validate()?;
    let duration = duration.unwrap_or(scenario.meta.duration);
    if !(duration.is_finite() && duration > 0.0) {
        return Err(RunError::BadSetting {
            name: "duration",
            message: format!("must be a time > 0 s, got {duration}"),
        });
    }
    for setup in &scenario.robots {
        timing.validate_for(duration, &setup.robot)?;
    }
    let seed = seed.unwrap_or(scenario.meta.seed);
    let world = &scenario.world;
    let mut controllers: Vec<_> = scenario.robots.iter().map(|r| r.controller.clone()).collect();
    let mut live: Vec<Live> = Vec::new();
    for (i, setup) in scenario.robots.iter().enumerate() {
        let p = setup.start;
        let state = State {
            x: p.position.x,
            y: p.position.y,
            phi: p.yaw,
            u: 0.0,
            omega: 0.0,
        };
        let b = axle_center(&setup.robot, &state);
        if touches(world, 0.0, &[], b, setup.robot.spec.body_radius) {
            return Err(RunError::BadSetting {
                name: "pose",
                message: format!(
                    "robot '{}' starts with its body in an obstacle at B = ({:.3}, {:.3}): move its pose",
                    setup.name, b.x, b.y
                ),
            });
        }
        let c = &controllers[i];
        let mut columns: Vec<String> = RobotRecord::FIXED.iter().map(|s| s.to_string()).collect();
        columns.extend(c.names.iter().cloned());
        for p in &c.patterns {
            columns.push(format!("{}.response", p.name));
            columns.push(format!("{}.utility", p.name));
        }
        for d in Dof::ALL {
            columns.push(format!("{}.response", d.key()));
            columns.push(format!("{}.utility", d.key()));
        }
        columns.push("script".into());
        columns.push("packet".into());
        let base = Pose {
            position: b,
            yaw: p.yaw,
        };
        live.push(Live {
            state,
            sensors: SensorState::new(&setup.robot.sensors, base, seed, i as u64),
            values: vec![0.0; c.names.len()],
            goal: 0,
            contact: false,
            charging: None,
            voltages: Voltages::default(),
            record: RobotRecord {
                name: setup.name.clone(),
                data: vec![Vec::new(); columns.len()],
                columns,
                events: Vec::new(),
                scripts: c.script_names.clone(),
                packets: c.packet_names.clone(),
                patterns: c.patterns.iter().map(|p| p.name.clone()).collect(),
                stimuli: c.names.clone(),
                distance: 0.0,
                collisions: 0,
                final_pose: p,
                battery_final: None,
                goals_reached: 0,
                energy: 0.0,
            },
        });
    }
    for (i, setup) in scenario.robots.iter().enumerate() {
        for j in 0..i {
            let (bi, bj) = (
                axle_center(&setup.robot, &live[i].state),
                axle_center(&scenario.robots[j].robot, &live[j].state),
            );
            if (bi - bj).norm() < setup.robot.spec.body_radius + scenario.robots[j].robot.spec.body_radius {
                return Err(RunError::BadSetting {
                    name: "pose",
                    message: format!(
                        "robots '{}' and '{}' start overlapping: move one of them",
                        scenario.robots[j].name, setup.name
                    ),
                });
            }
        }
    }
    let instants = timing.instants(duration);
    let integrator = Integrator::Rk4;
    let mut last_t = 0.0;
    for (k, &t) in instants.iter().enumerate() {
        if k % 200 == 0 {
            progress(t / duration);
        }
        // 1. One snapshot of every body.
        let bodies: Vec<(Vec2, f64)> = scenario
            .robots
            .iter()
            .zip(&live)
            .map(|(s, l)| (axle_center(&s.robot, &l.state), s.robot.spec.body_radius))
            .collect();
        // 2. Sense and decide, robot by robot, from the snapshot.
        for (i, setup) in scenario.robots.iter().enumerate() {
            let others = others_of(&bodies, i);
            let robot = &setup.robot;
            let l = &mut live[i];
            let b = bodies[i].0;
            let base = Pose {
                position: b,
                yaw: l.state.phi,
            };
            let wheels = robot.wheel_speeds(&l.state);
            let scene = Scene {
                world,
                t,
                others: &others,
            };
            let body = Body {
                base,
                radius: robot.spec.body_radius,
                wheels,
                geometry: (robot.spec.wheel_radius, robot.spec.wheel_separation),
            };
            l.sensors.update(&robot.sensors, &scene, &body, t - last_t);
            let odometry = l.sensors.readings.iter().find_map(|r| match r {
                Reading::Odometry(o) => Some(*o),
                _ => None,
            });
            let goal = setup.goals.get(l.goal).copied();
            let (cd, cb) = nearest(b, l.state.phi, world.chargers.iter().map(|c| c.centre));
            for (slot, builtin) in setup.builtins.iter().enumerate() {
                l.values[slot] = match builtin {
                    Builtin::Sonar(s, lo, hi) => match l.sensors.readings[*s] {
                        Reading::Range(r) => r.clamp(*lo, *hi),
                        _ => *hi,
                    },
                    Builtin::Bumper(s) => f64::from(u8::from(matches!(l.sensors.readings[*s], Reading::Contact(true)))),
                    Builtin::AnyBumper => f64::from(u8::from(
                        l.sensors.readings.iter().any(|r| matches!(r, Reading::Contact(true))),
                    )),
                    Builtin::Speed => odometry.map_or(l.state.u, |o| o.u),
                    Builtin::YawRate => odometry.map_or(l.state.omega, |o| o.omega),
                    Builtin::Time => t,
                    Builtin::GoalDistance => goal.map_or(f64::INFINITY, |g| (g - b).norm()),
                    Builtin::GoalBearing => goal.map_or(0.0, |g| bearing(b, l.state.phi, g)),
                    Builtin::GoalsLeft => (setup.goals.len() - l.goal) as f64,
                    Builtin::RobotDistance => nearest(b, l.state.phi, others.iter().map(|o| o.0)).0,
                    Builtin::RobotBearing => nearest(b, l.state.phi, others.iter().map(|o| o.0)).1,
                    Builtin::ChargerDistance => cd,
                    Builtin::ChargerBearing => cb,
                    Builtin::Charging => f64::from(u8::from(l.charging.is_some())),
                    Builtin::Camera(s, color, what) => match &l.sensors.readings[*s] {
                        Reading::Blobs(blobs) => match (blobs.iter().find(|x| &x.color == color), what) {
                            (Some(x), 0) => x.bearing,
                            (Some(x), 1) => x.distance,
                            (Some(_), _) => 1.0,
                            (None, 1) => f64::INFINITY,
                            (None, _) => 0.0,
                        },
                        _ => 0.0,
                    },
                    Builtin::Wander => wander(Stream::new(seed, i as u64, 1 << 20), t),
                };
            }
            let c = &mut controllers[i];
            c.complete(&mut l.values, i, t, callbacks);
            let decision = c.decide(
                &l.values,
                i,
                t,
                timing.control_period,
                wheels,
                robot.driver.max_voltage,
                callbacks,
            );
            for change in &decision.changes {
                let (kind, name) = match *change {
                    Change::Pushed(s) => (EventKind::ScriptPushed, &c.script_names[s]),
                    Change::Popped(s) => (EventKind::ScriptPopped, &c.script_names[s]),
                    Change::Activated(p) => (EventKind::PacketActivated, &c.packet_names[p]),
                    Change::Retired(p) => (EventKind::PacketRetired, &c.packet_names[p]),
                };
                l.record.events.push(Event {
                    t,
                    kind,
                    name: name.clone(),
                });
            }
            l.voltages = robot.driver.apply(decision.voltages);
            // 3. Record this instant.
            let s = &l.state;
            let sample = robot.sample(s, l.voltages);
            let mut row = vec![t, s.x, s.y, s.phi, s.u, s.omega, l.voltages.right, l.voltages.left];
            row.extend([sample.currents.0, sample.currents.1, f64::from(u8::from(l.contact))]);
            row.extend_from_slice(&l.values);
            for u in &decision.utilitors {
                row.push(u.map_or(f64::NAN, |u| u.response));
                row.push(u.map_or(f64::NAN, |u| u.utility));
            }
            for r in &decision.resultants {
                row.push(r.utilitor.response);
                row.push(r.utilitor.utility);
            }
            row.push(c.sequencer.top() as f64);
            row.push(c.sequencer.active_packet().map_or(-1.0, |p| p as f64));
            for (col, v) in l.record.data.iter_mut().zip(row) {
                col.push(v);
            }
        }
        let Some(&next) = instants.get(k + 1) else { break };
        // 4. Move every robot over the period, against the snapshot of the others.
        let (n, h) = timing.substeps(next - t);
        for (i, setup) in scenario.robots.iter().enumerate() {
            let others = others_of(&bodies, i);
            let robot = &setup.robot;
            let l = &mut live[i];
            let e = l.voltages;
            let power = |s: &State| {
                let p = robot.sample(s, e).power;
                p.0 + p.1
            };
            let mut energy = 0.0;
            for j in 1..=n {
                let now = t + j as f64 * h;
                let before = l.state;
                let moved = integrator.step(robot, &before, e, h);
                let (after, blocked) = resolve(robot, world, now, &others, &before, moved);
                if let Some(variable) = after.first_non_finite() {
                    let value = after.to_array()[crate::robot::State::NAMES
                        .iter()
                        .position(|v| *v == variable)
                        .unwrap_or(0)];
                    return Err(RunError::NonFinite {
                        robot: setup.name.clone(),
                        variable,
                        value,
                        time: now,
                        step: k * n + j,
                    });
                }
                energy += 0.5 * h * (power(&before) + power(&after));
                l.record.distance += (after.x - before.x).hypot(after.y - before.y);
                if blocked && !l.contact {
                    l.record.collisions += 1;
                    l.record.events.push(Event {
                        t: now,
                        kind: EventKind::Collision,
                        name: "obstacle".into(),
                    });
                }
                l.contact = blocked
                    || (l.contact
                        && touches(
                            world,
                            now,
                            &others,
                            axle_center(robot, &after),
                            robot.spec.body_radius + RELEASE,
                        ));
                l.state = after;
            }
            l.record.energy += energy;
            // 5. Chargers, drives, goals.
            let b = axle_center(robot, &l.state);
            let on = world.chargers.iter().position(|c| (b - c.centre).norm() <= c.radius);
            match (l.charging, on) {
                (None, Some(c)) => l.record.events.push(Event {
                    t: next,
                    kind: EventKind::ChargingStarted,
                    name: format!("charger_{c}"),
                }),
                (Some(c), None) => l.record.events.push(Event {
                    t: next,
                    kind: EventKind::ChargingFinished,
                    name: format!("charger_{c}"),
                }),
                _ => {}
            }
            l.charging = on;
            let charge_w = on.map_or(0.0, |c| world.chargers[c].power);
            controllers[i].update_drives(&l.values, next - t, energy, charge_w);
            if let Some(g) = setup.goals.get(l.goal) {
                if (*g - b).norm() <= setup.goal_tolerance {
                    l.record.events.push(Event {
                        t: next,
                        kind: EventKind::GoalReached,
                        name: format!("goal_{}", l.goal),
                    });
                    l.goal += 1;
                    l.record.goals_reached += 1;
                }
            }
        }
        last_t = t;
    }
    progress(1.0);
    let robots = live
        .into_iter()
        .zip(&controllers)
        .map(|(l, c)| {
            let mut r = l.record;
            r.final_pose = Pose::new(l.state.x, l.state.y, l.state.phi);
            r.battery_final = c
                .drives
                .iter()
                .position(|(d, _)| d.kind == crate::behaviour::drive::DriveKind::Battery)
                .map(|k| c.levels[k]);
            r
        })
        .collect();
    Ok(Record {
        robots,
        steps: instants.len(),
        seed,
        duration,
    })
}
