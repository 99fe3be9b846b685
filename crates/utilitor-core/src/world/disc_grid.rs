//! [`DiscGrid`]: the robots' bodies (discs) filed in a uniform grid, rebuilt every step without
//! allocating, so a ray, a contact test or a nearest-robot query looks only at nearby bodies
//! instead of all N — what keeps a step of N robots O(N) rather than O(N²).
//!
//! A disc is filed in every cell its bounding box touches (compressed rows: `starts`, `items`).

use super::dda::walk;
use super::ray::{ray_circle, Hit, Ray};
use crate::math::{cell, Vec2};

/// The other robots, as a query sees them: their grid and the index of the asking robot (skipped;
/// `usize::MAX` skips none). `None`: no other robots.
pub type Bodies<'a> = Option<(&'a DiscGrid, usize)>;

/// Discs (centre, radius) in a grid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DiscGrid {
    discs: Vec<(Vec2, f64)>,
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    starts: Vec<u32>,
    items: Vec<u32>,
    fill: Vec<u32>,
}

impl DiscGrid {
    /// A grid holding `discs`.
    pub fn of(discs: &[(Vec2, f64)]) -> Self {
        let mut g = DiscGrid::default();
        g.rebuild(discs.iter().copied());
        g
    }

    /// Refiles the discs (reusing the buffers).
    pub fn rebuild(&mut self, discs: impl IntoIterator<Item = (Vec2, f64)>) {
        self.discs.clear();
        self.discs.extend(discs);
        let (mut lo, mut hi, mut rmax) = (
            Vec2::new(f64::INFINITY, f64::INFINITY),
            Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
            0.0f64,
        );
        for &(c, r) in &self.discs {
            lo = Vec2::new(lo.x.min(c.x - r), lo.y.min(c.y - r));
            hi = Vec2::new(hi.x.max(c.x + r), hi.y.max(c.y + r));
            rmax = rmax.max(r);
        }
        if self.discs.is_empty() {
            (lo, hi) = (Vec2::default(), Vec2::new(1.0, 1.0));
        }
        let extent = (hi.x - lo.x).max(hi.y - lo.y);
        // About one body across a cell, and no more than ~4 cells per body on average.
        let n = self.discs.len().max(1) as f64;
        self.cell = (2.0 * rmax).max(extent / (2.0 * n.sqrt())).max(1e-3);
        self.origin = lo;
        self.nx = ((hi.x - lo.x) / self.cell).floor() as usize + 1;
        self.ny = ((hi.y - lo.y) / self.cell).floor() as usize + 1;
        self.starts.clear();
        self.starts.resize(self.nx * self.ny + 1, 0);
        for k in 0..self.discs.len() {
            let (i0, i1, j0, j1) = self.span(k);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    self.starts[j * self.nx + i + 1] += 1;
                }
            }
        }
        for c in 1..self.starts.len() {
            self.starts[c] += self.starts[c - 1];
        }
        self.items.clear();
        self.items.resize(*self.starts.last().unwrap_or(&0) as usize, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.starts[..self.starts.len() - 1]);
        for k in 0..self.discs.len() {
            let (i0, i1, j0, j1) = self.span(k);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let c = j * self.nx + i;
                    self.items[self.fill[c] as usize] = k as u32;
                    self.fill[c] += 1;
                }
            }
        }
    }

    fn span(&self, k: usize) -> (usize, usize, usize, usize) {
        let (c, r) = self.discs[k];
        let f = |v: f64, o: f64, n: usize| cell((v - o) / self.cell, n);
        (
            f(c.x - r, self.origin.x, self.nx),
            f(c.x + r, self.origin.x, self.nx),
            f(c.y - r, self.origin.y, self.ny),
            f(c.y + r, self.origin.y, self.ny),
        )
    }

    fn cell_items(&self, i: usize, j: usize) -> &[u32] {
        let c = j * self.nx + i;
        &self.items[self.starts[c] as usize..self.starts[c + 1] as usize]
    }

    /// The discs, in the order given.
    pub fn discs(&self) -> &[(Vec2, f64)] {
        &self.discs
    }

    /// The first disc other than `skip` that `ray` meets within `max`.
    pub fn raycast(&self, ray: &Ray, max: f64, skip: usize) -> Option<Hit> {
        if self.discs.len() <= usize::from(skip < self.discs.len()) {
            return None;
        }
        let o = (ray.origin - self.origin) * (1.0 / self.cell);
        let d = ray.dir * (1.0 / self.cell);
        let mut best: Option<Hit> = None;
        walk(o, d, self.nx, self.ny, max, |s| {
            for &k in self.cell_items(s.i, s.j) {
                if k as usize != skip {
                    let (c, r) = self.discs[k as usize];
                    best = Hit::nearest(best, ray_circle(ray, c, r, max));
                }
            }
            best.filter(|h| h.distance <= s.t_out)
        })
        .or(best)
    }

    /// Whether a disc of `radius` at `p` overlaps a disc other than `skip`.
    pub fn touches(&self, p: Vec2, radius: f64, skip: usize) -> bool {
        let (i0, i1, j0, j1) = self.box_cells(p, radius);
        (j0..=j1).any(|j| {
            (i0..=i1).any(|i| {
                self.cell_items(i, j)
                    .iter()
                    .any(|&k| k as usize != skip && self.overlaps(k, p, radius))
            })
        })
    }

    /// Whether disc `k` overlaps the disc (`p`, `radius`).
    #[inline]
    pub fn overlaps(&self, k: u32, p: Vec2, radius: f64) -> bool {
        let (c, r) = self.discs[k as usize];
        let d = c - p;
        d.dot(d) < (r + radius) * (r + radius)
    }

    /// Appends to `out` every disc other than `skip` that a disc of `radius` at `p` overlaps
    /// (each once).
    pub fn within(&self, p: Vec2, radius: f64, skip: usize, out: &mut Vec<u32>) {
        let (i0, i1, j0, j1) = self.box_cells(p, radius);
        for j in j0..=j1 {
            for i in i0..=i1 {
                for &k in self.cell_items(i, j) {
                    if k as usize != skip && self.overlaps(k, p, radius) && !out.contains(&k) {
                        out.push(k);
                    }
                }
            }
        }
    }

    /// The cells (i0, i1, j0, j1) that the box about (`p`, `radius`) covers; none when there are
    /// no discs.
    fn box_cells(&self, p: Vec2, radius: f64) -> (usize, usize, usize, usize) {
        if self.discs.is_empty() {
            return (1, 0, 1, 0);
        }
        let f = |v: f64, o: f64, n: usize| cell((v - o) / self.cell, n);
        (
            f(p.x - radius, self.origin.x, self.nx),
            f(p.x + radius, self.origin.x, self.nx),
            f(p.y - radius, self.origin.y, self.ny),
            f(p.y + radius, self.origin.y, self.ny),
        )
    }

    /// The centre of the disc nearest to `p` other than `skip`, searching outward ring by ring.
    pub fn nearest(&self, p: Vec2, skip: usize) -> Option<Vec2> {
        let n = self.discs.len();
        if n <= usize::from(skip < n) {
            return None;
        }
        let ci = ((p.x - self.origin.x) / self.cell).floor() as i64;
        let cj = ((p.y - self.origin.y) / self.cell).floor() as i64;
        let mut best: Option<(f64, Vec2)> = None;
        let max_ring = self.nx.max(self.ny) as i64 + (ci.abs().max(cj.abs()));
        for ring in 0..=max_ring {
            // Every disc whose centre is outside the rings searched is at least this far.
            if let Some((d, _)) = best {
                if d < (ring - 1).max(0) as f64 * self.cell {
                    break;
                }
            }
            for j in (cj - ring)..=(cj + ring) {
                for i in (ci - ring)..=(ci + ring) {
                    if (i - ci).abs() != ring && (j - cj).abs() != ring {
                        continue;
                    }
                    if i < 0 || j < 0 || i >= self.nx as i64 || j >= self.ny as i64 {
                        continue;
                    }
                    for &k in self.cell_items(i as usize, j as usize) {
                        if k as usize == skip {
                            continue;
                        }
                        let c = self.discs[k as usize].0;
                        let d = (c - p).norm();
                        if best.is_none_or(|(b, _)| d < b) {
                            best = Some((d, c));
                        }
                    }
                }
            }
        }
        best.map(|(_, c)| c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn discs() -> Vec<(Vec2, f64)> {
        (0..300)
            .map(|k| {
                (
                    Vec2::new((k * 37 % 101) as f64 * 0.2 - 10.0, (k * 53 % 97) as f64 * 0.2 - 9.0),
                    0.1 + (k % 3) as f64 * 0.05,
                )
            })
            .collect()
    }

    #[test]
    fn grid_queries_match_brute_force() {
        let d = discs();
        let g = DiscGrid::of(&d);
        for k in 0..200 {
            let p = Vec2::new((k * 7 % 41) as f64 * 0.5 - 10.0, (k * 11 % 37) as f64 * 0.5 - 9.0);
            let skip = k % 300;
            let ray = Ray::new(p.x, p.y, k as f64 * 0.37);
            let brute = d
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .fold(None, |b, (_, &(c, r))| Hit::nearest(b, ray_circle(&ray, c, r, 6.0)));
            assert_eq!(
                g.raycast(&ray, 6.0, skip).map(|h| h.distance),
                brute.map(|h| h.distance),
                "ray {k}"
            );
            let touch = d
                .iter()
                .enumerate()
                .any(|(i, &(c, r))| i != skip && (c - p).norm() < r + 0.3);
            assert_eq!(g.touches(p, 0.3, skip), touch, "touch {k}");
            let near = d
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .min_by(|a, b| (a.1 .0 - p).norm().total_cmp(&(b.1 .0 - p).norm()))
                .map(|(_, c)| c.0);
            assert_eq!(g.nearest(p, skip), near, "nearest {k}");
        }
    }

    #[test]
    fn alone_there_is_nothing() {
        let g = DiscGrid::of(&[(Vec2::new(1.0, 1.0), 0.2)]);
        assert!(g.raycast(&Ray::new(0.0, 1.0, 0.0), 5.0, 0).is_none());
        assert!(g.nearest(Vec2::default(), 0).is_none());
        assert!(g.raycast(&Ray::new(0.0, 1.0, 0.0), 5.0, usize::MAX).is_some());
    }
}
