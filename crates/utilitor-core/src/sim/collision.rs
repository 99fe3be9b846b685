//! Contact between a robot's body and the world: the body is a disc of `body_radius` centred on
//! the axle centre B, and it **stops** at an obstacle (it does not slide): an integration step
//! that would bring the disc into contact moves B only as far as the contact (found by
//! bisection to 1 µm), keeps the new heading (turning about B does not move the disc)
//! and sets the forward speed u to 0, so the wheels stall and the motor currents rise toward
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

/// The state after a step from `before` to `after`, and whether the body was stopped.
pub fn resolve(
    robot: &Robot,
    world: &World,
    t: f64,
    bodies: Bodies<'_>,
    before: &State,
    after: State,
) -> (State, bool) {
    let radius = robot.spec.body_radius;
    let (b0, b1) = (robot.axle_center(before), robot.axle_center(&after));
    let n = ((b1 - b0).norm() / (0.25 * radius)).ceil().max(1.0) as usize;
    let at = |s: f64| b0 + (b1 - b0) * s;
    let Some(k) = (1..=n).find(|&k| touches(world, t, bodies, at(k as f64 / n as f64), radius)) else {
        return (after, false);
    };
    // The contact lies between samples k − 1 (free) and k (touching). A body pressed on an
    // obstacle meets it again within a micrometre: gallop from the free end (1 µm, 2, 4 …) before
    // bisecting, so a robot in contact costs one or two tests a step, not twenty.
    let (mut free, mut hit) = ((k - 1) as f64 / n as f64, k as f64 / n as f64);
    let length = (b1 - b0).norm();
    let mut stride = 1e-6 / length;
    while free + stride < hit {
        if touches(world, t, bodies, at(free + stride), radius) {
            hit = free + stride;
            break;
        }
        free += stride;
        stride *= 2.0;
    }
    while (hit - free) * length > 1e-6 {
        let mid = 0.5 * (free + hit);
        if touches(world, t, bodies, at(mid), radius) {
            hit = mid;
        } else {
            free = mid;
        }
    }
    let (stop, b) = (at(free), robot.spec.com_offset);
    (
        State {
            x: stop.x + b * after.phi.cos(),
            y: stop.y + b * after.phi.sin(),
            u: 0.0,
            ..after
        },
        true,
    )
}
