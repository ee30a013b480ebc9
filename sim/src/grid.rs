//! Uniform grids: the particle grid (a counting sort by cell, rebuilt every step) and the grid of
//! boundary triangles (built once).
//!
//! The particle grid uses square cells of half the support radius `h`, so every particle within
//! `h` of a point is found in the 5 × 5 block of cells around it (a search area of 6.25 h²
//! instead of the 9 h² of 3 × 3 cells of `h`: a third fewer candidates); the triangle grid uses
//! cells of `h`, and registers each triangle in every cell it comes within `h` of, so a point's
//! own cell lists every triangle within `h`. Points outside the
//! domain are clamped to the border cells; clamping is 1-Lipschitz in the cell index, so no
//! neighbour is ever missed, a stray particle only costs time.

use crate::geometry::{self, P2};

/// Cell layout shared by both grids.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cells {
    /// Lower-left corner of cell (0, 0).
    pub origin: P2,
    /// Cell edge length.
    pub size: f64,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
}

impl Cells {
    /// Cells of edge `size` covering `[lo, hi]` with one cell of margin on each side.
    pub fn new(lo: P2, hi: P2, size: f64) -> Cells {
        let origin = P2::new(lo.x - size, lo.y - size);
        let nx = (((hi.x - lo.x) / size).ceil() as usize + 2).max(1);
        let ny = (((hi.y - lo.y) / size).ceil() as usize + 2).max(1);
        Cells {
            origin,
            size,
            nx,
            ny,
        }
    }

    /// The (clamped) cell coordinates of a point.
    #[inline]
    pub fn coords(&self, p: P2) -> (usize, usize) {
        let fx = ((p.x - self.origin.x) / self.size).floor();
        let fy = ((p.y - self.origin.y) / self.size).floor();
        // NaN maps to 0 through `as`; the solver stops on NaN before it matters.
        let cx = (fx.max(0.0) as usize).min(self.nx - 1);
        let cy = (fy.max(0.0) as usize).min(self.ny - 1);
        (cx, cy)
    }

    /// The (clamped) cell index of a point.
    #[inline]
    pub fn index(&self, p: P2) -> usize {
        let (cx, cy) = self.coords(p);
        cy * self.nx + cx
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether there are no cells (never: at least one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether a point lies in the unclamped domain of the cells.
    pub fn contains(&self, p: P2) -> bool {
        let rx = (p.x - self.origin.x) / self.size;
        let ry = (p.y - self.origin.y) / self.size;
        rx >= 0.0 && ry >= 0.0 && rx < self.nx as f64 && ry < self.ny as f64
    }
}

/// Particles sorted by cell: `start[c]..start[c + 1]` are the (sorted) indices in cell `c`.
#[derive(Debug, Clone)]
pub struct ParticleGrid {
    /// The cells.
    pub cells: Cells,
    /// Cell start offsets (length `cells + 1`).
    pub start: Vec<u32>,
    keys: Vec<u64>,
}

impl ParticleGrid {
    /// An empty grid over `cells`.
    pub fn new(cells: Cells) -> ParticleGrid {
        ParticleGrid {
            cells,
            start: vec![0; cells.len() + 1],
            keys: Vec::new(),
        }
    }

    /// Sorts `pos` by cell. Returns the permutation `order` (sorted slot `k` holds old particle
    /// `order[k]`); the caller reorders its arrays with it, after which
    /// [`ParticleGrid::rows`] is valid for the reordered positions.
    ///
    /// The particles come sorted from the previous step and few change cells in one step, so a
    /// sort of the keys (fast on nearly sorted input) beats a counting sort over all cells; the
    /// cell starts are then filled in one pass.
    pub fn sort(&mut self, pos: &[P2], order: &mut Vec<u32>) {
        // Key and index in one word: `cell << 32 | i` sorts by cell, then by index (stable),
        // with no indirection in the comparisons.
        self.keys.clear();
        self.keys.extend(
            pos.iter()
                .enumerate()
                .map(|(i, p)| ((self.cells.index(*p) as u64) << 32) | i as u64),
        );
        if !self.keys.is_sorted() {
            self.keys.sort();
        }
        order.clear();
        order.extend(self.keys.iter().map(|&k| k as u32));
        let mut c = 0usize;
        for (k, &key) in self.keys.iter().enumerate() {
            let ci = (key >> 32) as usize;
            while c <= ci {
                self.start[c] = k as u32;
                c += 1;
            }
        }
        let n = pos.len() as u32;
        self.start[c..].iter_mut().for_each(|s| *s = n);
    }

    /// The up to `2k + 1` contiguous index ranges (one per cell row) of the particles in the
    /// `(2k + 1)²` cells around `p`, `k` = [`ParticleGrid::REACH`]: every particle within one
    /// support radius (two cell sizes) of `p` is in them.
    #[inline]
    pub fn rows(&self, p: P2) -> [std::ops::Range<usize>; 2 * Self::REACH + 1] {
        let k = Self::REACH;
        let (cx, cy) = self.cells.coords(p);
        let x0 = cx.saturating_sub(k);
        let x1 = (cx + k).min(self.cells.nx - 1);
        std::array::from_fn(|r| {
            let y = cy as isize + r as isize - k as isize;
            if y < 0 || y >= self.cells.ny as isize {
                return 0..0;
            }
            let base = y as usize * self.cells.nx;
            self.start[base + x0] as usize..self.start[base + x1 + 1] as usize
        })
    }

    /// Cells of the particle grid per support radius (the cell size is `h / REACH`).
    pub const REACH: usize = 2;
}

/// Boundary triangles by cell: `tris[start[c]..start[c + 1]]` are the triangles that come within
/// `h` of some point of cell `c` (a superset).
#[derive(Debug, Clone)]
pub struct TriangleGrid {
    /// The cells (same layout as the particle grid).
    pub cells: Cells,
    start: Vec<u32>,
    tris: Vec<u32>,
}

impl TriangleGrid {
    /// Registers every triangle in the cells it comes within `reach` of.
    pub fn new(cells: Cells, triangles: &[[P2; 3]], reach: f64) -> TriangleGrid {
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); cells.len()];
        let half_diag = cells.size * std::f64::consts::FRAC_1_SQRT_2;
        for (ti, t) in triangles.iter().enumerate() {
            let (lo, hi) = geometry::bbox(t);
            let (x0, y0) = cells.coords(P2::new(lo.x - reach, lo.y - reach));
            let (x1, y1) = cells.coords(P2::new(hi.x + reach, hi.y + reach));
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    let centre = P2::new(
                        cells.origin.x + (cx as f64 + 0.5) * cells.size,
                        cells.origin.y + (cy as f64 + 0.5) * cells.size,
                    );
                    // Border cells also hold everything outside the domain: register them
                    // whenever the bounding boxes meet.
                    let border = cx == 0 || cy == 0 || cx == cells.nx - 1 || cy == cells.ny - 1;
                    if border || geometry::triangle_distance(centre, t) < reach + half_diag {
                        lists[cy * cells.nx + cx].push(ti as u32);
                    }
                }
            }
        }
        let mut start = Vec::with_capacity(cells.len() + 1);
        let mut tris = Vec::new();
        start.push(0);
        for l in lists {
            tris.extend(l);
            start.push(tris.len() as u32);
        }
        TriangleGrid { cells, start, tris }
    }

    /// Candidate triangles within `reach` of `p`.
    #[inline]
    pub fn near(&self, p: P2) -> &[u32] {
        let c = self.cells.index(p);
        &self.tris[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_finds_every_neighbour() {
        // Cells of half the search radius 0.1, as in the solver; points also outside the domain.
        let cells = Cells::new(P2::new(0.0, 0.0), P2::new(1.0, 1.0), 0.05);
        let mut pts: Vec<P2> = (0..500)
            .map(|i| {
                let t = i as f64;
                P2::new(
                    (t * 0.6180339887).fract() * 1.2 - 0.1,
                    (t * 0.41421356).fract(),
                )
            })
            .collect();
        let mut g = ParticleGrid::new(cells);
        let mut order = Vec::new();
        // Sort, check, move some points (as a step does), sort the nearly sorted set again.
        for round in 0..3 {
            g.sort(&pts, &mut order);
            pts = order.iter().map(|&i| pts[i as usize]).collect();
            for (i, p) in pts.iter().enumerate() {
                let mut found: Vec<usize> = g
                    .rows(*p)
                    .into_iter()
                    .flatten()
                    .filter(|&j| j != i && (pts[j] - p).norm() < 0.1)
                    .collect();
                found.sort();
                let expect: Vec<usize> = (0..pts.len())
                    .filter(|&j| j != i && (pts[j] - p).norm() < 0.1)
                    .collect();
                assert_eq!(found, expect, "round {round}");
            }
            for (k, p) in pts.iter_mut().enumerate() {
                if k % 7 == round {
                    *p += crate::geometry::V2::new(0.03, -0.02);
                }
            }
        }
    }
}
