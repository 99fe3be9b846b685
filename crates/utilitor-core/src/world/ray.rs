//! Rays and what they hit: a ray's points are origin + t·dir for t ≥ 0, with |dir| = 1, so t is
//! a distance in metres.

use crate::math::Vec2;

/// A half-line from `origin` along the unit vector `dir`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Start, m.
    pub origin: Vec2,
    /// Direction, unit length.
    pub dir: Vec2,
}

impl Ray {
    /// A ray from (x, y) at heading `yaw` (rad).
    pub fn new(x: f64, y: f64, yaw: f64) -> Self {
        Ray {
            origin: Vec2::new(x, y),
            dir: Vec2::from_angle(yaw),
        }
    }

    /// The point at distance `t`.
    pub fn at(&self, t: f64) -> Vec2 {
        self.origin + self.dir * t
    }
}

/// Where a ray meets a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance from the ray's origin, m.
    pub distance: f64,
    /// Unit normal of the surface at the hit, facing the ray (dir·normal ≤ 0).
    pub normal: Vec2,
}

impl Hit {
    /// The angle of incidence: between the ray and the surface normal, in [0, π/2] rad.
    /// 0 is head-on; π/2 is grazing.
    pub fn incidence(&self, ray: &Ray) -> f64 {
        (-ray.dir.dot(self.normal))
            .clamp(-1.0, 1.0)
            .acos()
            .min(std::f64::consts::FRAC_PI_2)
    }

    /// The nearer of two optional hits.
    pub fn nearest(a: Option<Hit>, b: Option<Hit>) -> Option<Hit> {
        match (a, b) {
            (Some(x), Some(y)) => Some(if y.distance < x.distance { y } else { x }),
            (x, None) => x,
            (None, y) => y,
        }
    }
}

/// The first point where `ray` crosses the segment a–b within `max` m.
///
/// ```
/// use utilitor_core::math::Vec2;
/// use utilitor_core::world::ray::{ray_segment, Ray};
/// let hit = ray_segment(&Ray::new(0.0, 0.0, 0.0), Vec2::new(2.0, -1.0), Vec2::new(2.0, 1.0), 10.0).unwrap();
/// assert!((hit.distance - 2.0).abs() < 1e-12);
/// assert_eq!((hit.normal.x, hit.normal.y), (-1.0, 0.0));
/// ```
pub fn ray_segment(ray: &Ray, a: Vec2, b: Vec2, max: f64) -> Option<Hit> {
    let e = b - a;
    let denom = ray.dir.cross(e);
    if denom == 0.0 {
        return None; // parallel (a collinear ray grazes along the segment: no echo surface)
    }
    let w = a - ray.origin;
    let t = w.cross(e) / denom;
    let s = w.cross(ray.dir) / denom;
    if !(0.0..=max).contains(&t) || !(0.0..=1.0).contains(&s) {
        return None;
    }
    let mut normal = e.perp().normalized();
    if normal.dot(ray.dir) > 0.0 {
        normal = -normal;
    }
    Some(Hit { distance: t, normal })
}

/// The first point where `ray` enters the circle (`centre`, `radius`) within `max` m; a ray
/// starting inside hits at distance 0 with the normal pointing back along the ray.
///
/// ```
/// use utilitor_core::math::Vec2;
/// use utilitor_core::world::ray::{ray_circle, Ray};
/// let hit = ray_circle(&Ray::new(0.0, 0.0, 0.0), Vec2::new(3.0, 0.0), 0.5, 10.0).unwrap();
/// assert!((hit.distance - 2.5).abs() < 1e-12);
/// ```
pub fn ray_circle(ray: &Ray, centre: Vec2, radius: f64, max: f64) -> Option<Hit> {
    let oc = ray.origin - centre;
    let c = oc.dot(oc) - radius * radius;
    if c <= 0.0 {
        return Some(Hit {
            distance: 0.0,
            normal: -ray.dir,
        });
    }
    let b = oc.dot(ray.dir);
    let disc = b * b - c;
    if b > 0.0 || disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t <= max).then(|| Hit {
        distance: t,
        normal: (ray.at(t) - centre).normalized(),
    })
}

/// Distance from point `p` to the segment a–b, m.
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let e = b - a;
    let len2 = e.dot(e);
    let s = if len2 > 0.0 {
        ((p - a).dot(e) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + e * s)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_4, PI};

    #[test]
    fn a_tilted_segment_is_hit_at_its_geometric_distance_and_angle() {
        // The line x + y = 2 seen from the origin along +x: hit at (2, 0), incidence 45°.
        let ray = Ray::new(0.0, 0.0, 0.0);
        let hit = ray_segment(&ray, Vec2::new(0.0, 2.0), Vec2::new(3.0, -1.0), 10.0).unwrap();
        assert!((hit.distance - 2.0).abs() < 1e-12);
        assert!((hit.incidence(&ray) - FRAC_PI_4).abs() < 1e-12);
    }

    #[test]
    fn misses_behind_beyond_and_past_the_ends() {
        let ray = Ray::new(0.0, 0.0, 0.0);
        let (a, b) = (Vec2::new(2.0, 0.5), Vec2::new(2.0, 1.5));
        assert!(ray_segment(&ray, a, b, 10.0).is_none()); // passes below the segment
        assert!(ray_segment(&Ray::new(0.0, 0.0, PI), Vec2::new(2.0, -1.0), Vec2::new(2.0, 1.0), 10.0).is_none());
        assert!(ray_segment(&ray, Vec2::new(2.0, -1.0), Vec2::new(2.0, 1.0), 1.9).is_none());
    }

    #[test]
    fn grazing_a_circle_touches_it_once() {
        // The ray y = 1 touches the unit circle at (0, 1), 5 m from (−5, 1): incidence π/2.
        let ray = Ray::new(-5.0, 1.0, 0.0);
        let hit = ray_circle(&ray, Vec2::new(0.0, 0.0), 1.0, 10.0).unwrap();
        assert!((hit.distance - 5.0).abs() < 1e-9);
        assert!((hit.incidence(&ray) - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
        assert!(ray_circle(&Ray::new(-5.0, 1.0 + 1e-9, 0.0), Vec2::new(0.0, 0.0), 1.0, 10.0).is_none());
    }

    #[test]
    fn distance_to_a_segment_uses_the_nearest_end() {
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0));
        assert_eq!(point_segment_distance(Vec2::new(0.5, 2.0), a, b), 2.0);
        assert_eq!(point_segment_distance(Vec2::new(4.0, 4.0), a, b), 5.0);
    }
}
