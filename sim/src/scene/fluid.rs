//! The `[fluid]` section: the particle spacing, the rest density and the fluid blocks, filled
//! with a square lattice and checked against the domain, each other and the walls.

use serde::Deserialize;
use toml::Spanned;

use crate::geometry::{self, P2};

use super::{closed_ring, finite_pt, positive, BoundaryTriangle, Ctx, Overrides, SceneError};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FluidFile {
    pub spacing: Spanned<f64>,
    pub quick_spacing: Option<Spanned<f64>>,
    #[serde(default = "default_density")]
    pub rest_density: Spanned<f64>,
    pub blocks: Spanned<Vec<BlockFile>>,
}

fn default_density() -> Spanned<f64> {
    Spanned::new(0..0, 1000.0)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BlockFile {
    pub min: Option<Spanned<[f64; 2]>>,
    pub max: Option<Spanned<[f64; 2]>>,
    pub polygon: Option<Spanned<Vec<[f64; 2]>>>,
    /// Polygons cut out of `polygon` (an annulus: a circle with a circle cut out).
    pub holes: Option<Vec<Spanned<Vec<[f64; 2]>>>>,
}

/// Validates the particle spacing (with the quick resolution and the override) and the rest
/// density.
pub(super) fn spacing_and_density(
    c: &Ctx,
    file: &FluidFile,
    ov: &Overrides,
) -> Result<(f64, f64), SceneError> {
    let mut spacing = positive(c, &file.spacing, "fluid.spacing")?;
    if ov.quick {
        if let Some(q) = &file.quick_spacing {
            spacing = positive(c, q, "fluid.quick_spacing")?;
        } else {
            spacing *= 4.0;
        }
    }
    if let Some(s) = ov.spacing {
        if !(s.is_finite() && s > 0.0) {
            return Err(c.plain(format!("the spacing must be a positive number, got {s}")));
        }
        spacing = s;
    }
    let rest_density = positive(c, &file.rest_density, "fluid.rest_density")?;
    Ok((spacing, rest_density))
}

/// The fluid particles of the blocks at `spacing`, inside the domain `[dmin, dmax]`, not
/// overlapping each other nor the walls `triangles` (of the solids named `solids`).
pub(super) fn particles(
    c: &Ctx,
    file: &FluidFile,
    spacing: f64,
    (dmin, dmax): (P2, P2),
    triangles: &[BoundaryTriangle],
    solids: &[super::SolidSpec],
) -> Result<Vec<P2>, SceneError> {
    let mut particles = Vec::new();
    let mut block_of = Vec::new();
    let mut block_spans = Vec::new();
    for (k, b) in file.blocks.get_ref().iter().enumerate() {
        let what = format!("fluid block {}", k + 1);
        if b.holes.is_some() && b.polygon.is_none() {
            return Err(c.err(
                file.blocks.span(),
                format!("{what}: `holes` are cut out of a `polygon`, and this block has none"),
            ));
        }
        let (pts, span) = match (&b.min, &b.max, &b.polygon) {
            (Some(mn), Some(mx), None) => {
                let lo = finite_pt(c, mn, &format!("{what}: min"))?;
                let hi = finite_pt(c, mx, &format!("{what}: max"))?;
                if !(hi.x > lo.x && hi.y > lo.y) {
                    return Err(c.err(
                        mx.span(),
                        format!("{what}: max must be above and to the right of min"),
                    ));
                }
                (
                    lattice_rect(lo, hi, spacing),
                    mn.span().start..mx.span().end,
                )
            }
            (None, None, Some(poly)) => {
                let ring = closed_ring(c, poly, &format!("{what}: polygon"))?;
                let mut pts = lattice_ring(&ring, spacing);
                for (h, hole) in b.holes.iter().flatten().enumerate() {
                    let cut = closed_ring(c, hole, &format!("{what}: hole {}", h + 1))?;
                    pts.retain(|p| !geometry::point_in_ring(*p, &cut));
                }
                (pts, poly.span())
            }
            _ => {
                return Err(c.err(
                    file.blocks.span(),
                    format!(
                        "{what} needs either `min` and `max` or `polygon` (with optional `holes`)"
                    ),
                ))
            }
        };
        if pts.is_empty() {
            return Err(c.err(
                span,
                format!(
                    "{what} is smaller than the particle spacing {spacing}: it holds no particle"
                ),
            ));
        }
        if particles.len() + pts.len() > 20_000_000 {
            return Err(c.err(span, "more than 20 million particles: use a larger spacing"));
        }
        block_of.extend(std::iter::repeat_n(k, pts.len()));
        particles.extend(pts);
        block_spans.push(span);
    }
    if particles.is_empty() {
        return Err(c.err(file.blocks.span(), "the scene has no fluid"));
    }
    // Fluid inside the domain.
    for (p, &k) in particles.iter().zip(&block_of) {
        if p.x < dmin.x || p.y < dmin.y || p.x > dmax.x || p.y > dmax.y {
            return Err(c.err(
                block_spans[k].clone(),
                format!(
                    "fluid block {} reaches outside the domain: particle at ({:.6}, {:.6})",
                    k + 1,
                    p.x,
                    p.y
                ),
            ));
        }
    }
    // Blocks must not overlap each other.
    if let Some((i, j)) = overlapping_pair(&particles, 0.5 * spacing) {
        let (bi, bj) = (block_of[i], block_of[j]);
        return Err(c.err(
            block_spans[bi.max(bj)].clone(),
            format!(
                "fluid blocks {} and {} overlap near ({:.6}, {:.6})",
                bi.min(bj) + 1,
                bi.max(bj) + 1,
                particles[i].x,
                particles[i].y
            ),
        ));
    }
    // Fluid must not overlap a wall.
    if let Some((pi, ti)) = fluid_in_wall(&particles, triangles, spacing) {
        let k = block_of[pi];
        let p = particles[pi];
        return Err(c.err(
            block_spans[k].clone(),
            format!(
                "fluid block {} overlaps the wall `{}`: the particle at ({:.6}, {:.6}) is inside it (or closer than a quarter spacing)",
                k + 1,
                solids[triangles[ti].solid].name,
                p.x,
                p.y
            ),
        ));
    }
    Ok(particles)
}

/// A square lattice filling `[lo, hi]`, the first row and column half a spacing inside.
fn lattice_rect(lo: P2, hi: P2, dx: f64) -> Vec<P2> {
    let nx = ((hi.x - lo.x) / dx + 1e-9).floor() as usize;
    let ny = ((hi.y - lo.y) / dx + 1e-9).floor() as usize;
    let mut out = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            out.push(P2::new(
                lo.x + (i as f64 + 0.5) * dx,
                lo.y + (j as f64 + 0.5) * dx,
            ));
        }
    }
    out
}

/// The lattice points of the polygon's bounding box that lie inside it.
fn lattice_ring(ring: &[P2], dx: f64) -> Vec<P2> {
    let (lo, hi) = geometry::bbox(ring);
    lattice_rect(lo, hi, dx)
        .into_iter()
        .filter(|p| geometry::point_in_ring(*p, ring))
        .collect()
}

/// A pair of particles closer than `r`, if any (hash grid).
fn overlapping_pair(pts: &[P2], r: f64) -> Option<(usize, usize)> {
    use std::collections::HashMap;
    let cell = |p: &P2| ((p.x / r).floor() as i64, (p.y / r).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in pts.iter().enumerate() {
        let (cx, cy) = cell(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(list) = grid.get(&(cx + dx, cy + dy)) {
                    for &j in list {
                        if (pts[j] - p).norm() < r {
                            return Some((j, i));
                        }
                    }
                }
            }
        }
        grid.entry((cx, cy)).or_default().push(i);
    }
    None
}

/// A particle inside (or within a quarter spacing of) a boundary triangle, if any.
fn fluid_in_wall(pts: &[P2], tris: &[BoundaryTriangle], dx: f64) -> Option<(usize, usize)> {
    use std::collections::HashMap;
    let cs = dx * 4.0;
    let cell = |p: &P2| ((p.x / cs).floor() as i64, (p.y / cs).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in pts.iter().enumerate() {
        grid.entry(cell(p)).or_default().push(i);
    }
    let margin = 0.25 * dx;
    for (ti, t) in tris.iter().enumerate() {
        let (lo, hi) = geometry::bbox(&t.vertices);
        let (x0, y0) = cell(&P2::new(lo.x - margin, lo.y - margin));
        let (x1, y1) = cell(&P2::new(hi.x + margin, hi.y + margin));
        if (x1 - x0 + 1) * (y1 - y0 + 1) > grid.len() as i64 * 4 {
            // A huge triangle: test every particle.
            if let Some(pi) = pts
                .iter()
                .position(|p| geometry::triangle_distance(*p, &t.vertices) < margin)
            {
                return Some((pi, ti));
            }
            continue;
        }
        for cx in x0..=x1 {
            for cy in y0..=y1 {
                if let Some(list) = grid.get(&(cx, cy)) {
                    for &pi in list {
                        if geometry::triangle_distance(pts[pi], &t.vertices) < margin {
                            return Some((pi, ti));
                        }
                    }
                }
            }
        }
    }
    None
}
