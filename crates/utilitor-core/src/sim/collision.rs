//! Contact between a robot's body and the world: the body is a disc of `body_radius` centred on
//! the axle centre B, and it **stops** at an obstacle (it does not slide): an integration step
//! that would bring the disc into contact moves B only as far as the contact (found by galloping
//! from the free end, then bisection, to 1 µm), keeps the new heading (turning about B does not
//! move the disc) and sets the forward speed u to 0, so the wheels stall and the motor currents rise toward
//! E/Ra. The move is checked at points no more than a quarter of the radius apart along the
//! step, so no wall is tunnelled through whatever the speed and step.

use crate::math::Vec2;
use crate::robot::{Robot, State};
use crate::world::{Bodies, World};

/// Clearance that ends a contact, m: a robot counts as touching until it is this far off again,
/// so a robot pressing on a wall is one collision, not one per step.
pub const RELEASE: f64 = 0.01;

/// Whether a disc of `radius` at `p` touches the world at `t` or another robot.
pub fn touches(world: &World, t: f64, bodies: Bodies<'_>, p: Vec2, radius: f64) -> bool {
    !world.is_free(p, radius, t) || bodies.is_some_and(|(g, me)| g.touches(p, radius, me))
}

/// The static shapes and the other robots within `within` of `centre`: gathered once for a
/// control period, so that the many contact tests of a robot pressed on something look at two or
/// three candidates instead of walking the grids. A disc (p, r) that lies inside the gathered disc
/// (|p − centre| + r ≤ `within`) can overlap only what lies within `within` of `centre`, so for it
/// the candidates are a superset and every answer equals [`touches`]; any other disc is asked of
/// the grids. Maps and moving obstacles are always asked directly.
#[derive(Debug, Clone, Default)]
pub struct Surroundings {
    centre: Vec2,
    within: f64,
    shapes: Vec<u32>,
    discs: Vec<u32>,
}

/// Added to a gathering radius so that rounding cannot leave out a candidate, m.
const GATHER_SLACK: f64 = 1e-9;

impl Surroundings {
    /// Gathers the shapes and bodies within `within` of `centre`.
    pub fn gather(&mut self, world: &World, bodies: Bodies<'_>, centre: Vec2, within: f64) {
        (self.centre, self.within) = (centre, within);
        self.shapes.clear();
        self.discs.clear();
        world.statics.within(centre, within + GATHER_SLACK, &mut self.shapes);
        if let Some((grid, me)) = bodies {
            grid.within(centre, within + GATHER_SLACK, me, &mut self.discs);
        }
    }

    /// [`touches`], from the candidates when the disc lies inside the gathered one.
    #[inline]
    pub fn touches(&self, world: &World, t: f64, bodies: Bodies<'_>, p: Vec2, radius: f64) -> bool {
        let (d, room) = (p - self.centre, self.within - radius);
        if !(room >= 0.0 && d.dot(d) <= room * room) {
            return touches(world, t, bodies, p, radius);
        }
        !self.shapes.iter().all(|&k| world.statics.shape_is_clear(k, p, radius))
            || !world.is_free_beyond_statics(p, radius, t)
            || bodies.is_some_and(|(g, _)| self.discs.iter().any(|&k| g.overlaps(k, p, radius)))
    }
}

/// The state after a step from `before` to `after`, and whether the body was stopped;
/// `touches(p)` says whether the body at B = `p` touches anything.
pub fn resolve(robot: &Robot, before: &State, after: State, touches: impl Fn(Vec2) -> bool) -> (State, bool) {
    let radius = robot.spec.body_radius;
    let (b0, b1) = (robot.axle_center(before), robot.axle_center(&after));
    let length = (b1 - b0).norm();
    if !length.is_finite() {
        return (after, false); // a state gone non-finite is the run's error, not a contact
    }
    let n = (length / (0.25 * radius)).ceil().max(1.0) as usize;
    let at = |s: f64| b0 + (b1 - b0) * s;
    let Some(k) = (1..=n).find(|&k| touches(at(k as f64 / n as f64))) else {
        return (after, false);
    };
    // The contact lies between samples k − 1 (free) and k (touching). A body pressed on an
    // obstacle meets it again within a micrometre: gallop from the free end (1 µm, 2, 4 …) before
    // bisecting, so a robot in contact costs one or two tests a step, not twenty.
    let (mut free, mut hit) = ((k - 1) as f64 / n as f64, k as f64 / n as f64);
    let mut stride = 1e-6 / length;
    while free + stride < hit {
        if touches(at(free + stride)) {
            hit = free + stride;
            break;
        }
        free += stride;
        stride *= 2.0;
    }
    while (hit - free) * length > 1e-6 {
        let mid = 0.5 * (free + hit);
        if touches(at(mid)) {
            hit = mid;
        } else {
            free = mid;
        }
    }
    let (stop, b) = (at(free), robot.spec.com_offset);
    // G = B + b·(cos φ, sin φ); with b = 0 no trigonometry is needed.
    let g = if b == 0.0 {
        stop
    } else {
        stop + Vec2::new(after.phi.cos(), after.phi.sin()) * b
    };
    (
        State {
            x: g.x,
            y: g.y,
            u: 0.0,
            ..after
        },
        true,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{DiscGrid, Shape, ShapeGrid, WorldSpec};

    #[test]
    fn a_step_gone_non_finite_is_left_to_the_run_to_report() {
        // Everything touches: a finite step is stopped, but a step gone non-finite must come
        // back as it is for the run to report it (searching its contact gave a finite stop
        // that hid the error, or, when only some of the way touches, never ended).
        let robot = Robot::new(crate::robot::RobotSpec::preset("ivwan").unwrap());
        let before = State::default();
        for x in [f64::INFINITY, f64::NAN] {
            let after = State { x, ..before };
            let (state, blocked) = resolve(&robot, &before, after, |_| true);
            assert!(!blocked && state.first_non_finite().is_some());
        }
        assert!(resolve(&robot, &before, State { x: 0.1, ..before }, |_| true).1);
    }

    #[test]
    fn surroundings_answer_as_the_grids_do() {
        let mut world = World::build(WorldSpec::default(), vec![]);
        let shapes = (0..60)
            .map(|k| {
                let c = Vec2::new((k * 37 % 23) as f64 * 0.4 - 4.6, (k * 53 % 19) as f64 * 0.45 - 4.3);
                match k % 3 {
                    0 => Shape::Circle { centre: c, radius: 0.3 },
                    1 => Shape::rectangle(c, (0.6, 0.6), k as f64),
                    _ => Shape::wall(c, c + Vec2::new(0.8, 0.3), 0.05),
                }
            })
            .collect();
        world.statics = ShapeGrid::new(shapes, 1.0);
        let discs: Vec<_> = (0..200)
            .map(|k| {
                (
                    Vec2::new((k * 29 % 97) as f64 * 0.1 - 4.8, (k * 61 % 89) as f64 * 0.11 - 4.9),
                    0.2,
                )
            })
            .collect();
        let grid = DiscGrid::of(&discs);
        let mut around = Surroundings::default();
        let (mut near, mut agree) = (0, 0);
        for k in 0..400 {
            let me = k % 200;
            let centre = discs[me].0;
            let reach = 0.05 + (k % 7) as f64 * 0.05;
            around.gather(&world, Some((&grid, me)), centre, reach + 0.21);
            for j in 0..40 {
                // Discs inside the gathered one and beyond it.
                let a = j as f64 * 0.7;
                let p = centre + Vec2::new(a.cos(), a.sin()) * (reach * (j % 9) as f64 / 6.0);
                for radius in [0.2, 0.21, 0.25] {
                    let expected = touches(&world, 0.0, Some((&grid, me)), p, radius);
                    assert_eq!(
                        around.touches(&world, 0.0, Some((&grid, me)), p, radius),
                        expected,
                        "{k} {j}"
                    );
                    near += usize::from(expected);
                    agree += 1;
                }
            }
        }
        assert!(
            near > agree / 10,
            "the points must often touch something: {near} of {agree}"
        );
    }
}
