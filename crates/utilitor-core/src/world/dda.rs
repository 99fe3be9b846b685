//! Grid traversal by digital differential analysis (Amanatides & Woo, 1987): every cell a ray
//! crosses, in order, none skipped — so a wall one cell thin is never stepped over.
//!
//! The grid has `nx × ny` unit cells covering [0, nx] × [0, ny]. The ray is origin + t·dir in
//! cell units; pass dir = (unit direction)/cell size and t comes out in metres.

use crate::math::{cell, Vec2};

/// Which face of a cell the ray came in through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Entry {
    /// The ray starts in this cell.
    Start,
    /// Through a face normal to x, moving by `step` (±1) in x.
    X(i32),
    /// Through a face normal to y, moving by `step` (±1) in y.
    Y(i32),
}

impl Entry {
    /// The outward normal of the face entered, in grid axes (zero for [`Entry::Start`]).
    pub fn face_normal(self) -> Vec2 {
        match self {
            Entry::Start => Vec2::default(),
            Entry::X(s) => Vec2::new(-f64::from(s), 0.0),
            Entry::Y(s) => Vec2::new(0.0, -f64::from(s)),
        }
    }
}

/// One cell on the ray's way: its indices, the parameter range [t_in, t_out] inside it, and the
/// face it was entered through.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Column, from 0.
    pub i: usize,
    /// Row, from 0.
    pub j: usize,
    /// Where the ray enters the cell.
    pub t_in: f64,
    /// Where it leaves it (or `max`).
    pub t_out: f64,
    /// The face it came in through.
    pub entry: Entry,
}

/// Calls `visit` for each cell from t = 0 to `max`, in order, until it returns `Some`.
///
/// ```
/// use utilitor_core::math::Vec2;
/// use utilitor_core::world::dda::walk;
/// let mut cells = vec![];
/// walk(Vec2::new(0.5, 0.5), Vec2::new(1.0, 0.0), 4, 1, 10.0, |s| { cells.push(s.i); None::<()> });
/// assert_eq!(cells, [0, 1, 2, 3]);
/// ```
pub fn walk<T>(
    origin: Vec2,
    dir: Vec2,
    nx: usize,
    ny: usize,
    max: f64,
    mut visit: impl FnMut(Step) -> Option<T>,
) -> Option<T> {
    let (mut t0, mut t1) = (0.0_f64, max);
    for (o, d, n) in [(origin.x, dir.x, nx as f64), (origin.y, dir.y, ny as f64)] {
        if d == 0.0 {
            if o < 0.0 || o >= n {
                return None;
            }
        } else {
            let (a, b) = ((0.0 - o) / d, (n - o) / d);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
    }
    if t0 > t1 || nx == 0 || ny == 0 {
        return None;
    }
    let p = origin + dir * t0;
    let mut i = cell(p.x, nx) as i64;
    let mut j = cell(p.y, ny) as i64;
    let axis = |o: f64, d: f64, c: i64| -> (i64, f64, f64) {
        if d > 0.0 {
            (1, (c as f64 + 1.0 - o) / d, 1.0 / d)
        } else if d < 0.0 {
            (-1, (c as f64 - o) / d, -1.0 / d)
        } else {
            (0, f64::INFINITY, f64::INFINITY)
        }
    };
    let (sx, mut tx, dtx) = axis(origin.x, dir.x, i);
    let (sy, mut ty, dty) = axis(origin.y, dir.y, j);
    let (mut t_in, mut entry) = (t0, Entry::Start);
    loop {
        let t_out = tx.min(ty).min(t1);
        if let Some(found) = visit(Step {
            i: i as usize,
            j: j as usize,
            t_in,
            t_out,
            entry,
        }) {
            return Some(found);
        }
        if t_out >= t1 {
            return None;
        }
        if tx < ty {
            i += sx;
            t_in = tx;
            tx += dtx;
            entry = Entry::X(sx as i32);
        } else {
            j += sy;
            t_in = ty;
            ty += dty;
            entry = Entry::Y(sy as i32);
        }
        if i < 0 || j < 0 || i >= nx as i64 || j >= ny as i64 {
            return None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(o: (f64, f64), d: (f64, f64), n: usize, max: f64) -> Vec<(usize, usize)> {
        let mut out = vec![];
        walk(Vec2::new(o.0, o.1), Vec2::new(d.0, d.1), n, n, max, |s| {
            out.push((s.i, s.j));
            None::<()>
        });
        out
    }

    #[test]
    fn a_diagonal_visits_a_staircase_without_gaps() {
        // From (0.5, 0.2) along (1, 1): x = 1 at t = 0.5, y = 1 at 0.8, x = 2 at 1.5, y = 2 at 1.8.
        let path = cells((0.5, 0.2), (1.0, 1.0), 3, 10.0);
        assert_eq!(path, [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2)]);
        for w in path.windows(2) {
            let step = w[1].0.abs_diff(w[0].0) + w[1].1.abs_diff(w[0].1);
            assert_eq!(step, 1, "cells share a face");
        }
    }

    #[test]
    fn rays_from_outside_enter_and_stop_at_max() {
        assert_eq!(cells((-2.0, 1.5), (1.0, 0.0), 3, 10.0), [(0, 1), (1, 1), (2, 1)]);
        assert_eq!(cells((-2.0, 1.5), (1.0, 0.0), 3, 3.5), [(0, 1), (1, 1)]);
        assert!(cells((-2.0, 1.5), (-1.0, 0.0), 3, 10.0).is_empty());
    }
}
