//! The `[[boundaries]]` sections: the boundary solids, each a polygon (triangulated here) or
//! explicit triangles, and the size of their triangles (`physics.triangle_size`).

use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use crate::geometry::{self, P2};

use super::{closed_ring, positive, BoundaryModel, Ctx, Overrides, SceneError};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BoundaryFile {
    #[serde(default)]
    pub name: Option<String>,
    pub polygon: Option<Spanned<Vec<[f64; 2]>>>,
    pub triangles: Option<Spanned<Vec<[[f64; 2]; 3]>>>,
    pub max_edge: Option<Spanned<f64>>,
    /// The point about which `wall_forces.csv` reports the solid's torque (default the
    /// origin).
    pub reference: Option<Spanned<[f64; 2]>>,
}

/// A boundary solid as the scene declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidSpec {
    /// Its name (`name`, or `boundary N` for the N-th `[[boundaries]]` entry).
    pub name: String,
    /// The point about which its torque is reported (`reference`, default the origin).
    pub reference: P2,
}

/// A boundary triangle with its origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryTriangle {
    /// Counter-clockwise vertices.
    pub vertices: [P2; 3],
    /// Index of the boundary solid it belongs to.
    pub solid: usize,
}

/// Validates `physics.triangle_size` (in spacings), with the override; the barycentric model
/// caps it at one spacing unless the override says otherwise.
pub(super) fn triangle_size(
    c: &Ctx,
    size: &Spanned<f64>,
    model: BoundaryModel,
    ov: &Overrides,
) -> Result<f64, SceneError> {
    let mut triangle_size = positive(c, size, "physics.triangle_size")?;
    if let Some(t) = ov.triangle_size {
        triangle_size = t;
    }
    if !(0.2..=1e6).contains(&triangle_size) {
        return Err(c.err(
            size.span(),
            format!("physics.triangle_size must be at least 0.2 (spacings), got {triangle_size}"),
        ));
    }
    if model == BoundaryModel::MlsBarycentric && ov.triangle_size.is_none() {
        // The barycentric model needs triangles no larger than the spacing (paper §VII).
        triangle_size = triangle_size.min(1.0);
    }
    Ok(triangle_size)
}

/// Validates the boundary solids and triangulates their polygons (triangles of at most
/// `triangle_size` spacings of `spacing` by default): the triangles, each with its solid, and
/// the solids.
pub(super) fn solids(
    c: &Ctx,
    boundaries: &[BoundaryFile],
    triangle_size: f64,
    spacing: f64,
) -> Result<(Vec<BoundaryTriangle>, Vec<SolidSpec>), SceneError> {
    // Boundaries.
    let mut triangles = Vec::new();
    let mut solids = Vec::new();
    let mut rings: Vec<(usize, Vec<P2>, Range<usize>)> = Vec::new();
    for (bi, b) in boundaries.iter().enumerate() {
        let label = b
            .name
            .clone()
            .unwrap_or_else(|| format!("boundary {}", bi + 1));
        let what = format!("boundary `{label}`");
        let max_edge = match &b.max_edge {
            Some(m) => Some(positive(c, m, &format!("{what}: max_edge"))?),
            // By default triangles of `triangle_size` spacings: the barycentric model
            // needs them no larger than the spacing (paper §VII), and MLS contact
            // pressures need several triangles per support to carry a pressure gradient
            // along a wall.
            None => Some(triangle_size * spacing),
        };
        match (&b.polygon, &b.triangles) {
            (Some(poly), None) => {
                let ring = closed_ring(c, poly, &format!("{what}: polygon"))?;
                let tris = geometry::triangulate_ring(&ring, max_edge)
                    .map_err(|e| c.err(poly.span(), format!("{what}: {e}")))?;
                triangles.extend(tris.into_iter().map(|v| BoundaryTriangle {
                    vertices: v,
                    solid: bi,
                }));
                rings.push((bi, ring, poly.span()));
            }
            (None, Some(tris)) => {
                if tris.get_ref().is_empty() {
                    return Err(c.err(tris.span(), format!("{what}: no triangles given")));
                }
                for (ti, t) in tris.get_ref().iter().enumerate() {
                    let v = t.map(|p| P2::new(p[0], p[1]));
                    if v.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
                        return Err(c.err(
                            tris.span(),
                            format!("{what}: triangle {ti} has a non-finite coordinate"),
                        ));
                    }
                    let a2 = geometry::orient(v[0], v[1], v[2]);
                    if a2 == 0.0 {
                        return Err(
                            c.err(tris.span(), format!("{what}: triangle {ti} has zero area"))
                        );
                    }
                    let v = if a2 < 0.0 { [v[0], v[2], v[1]] } else { v };
                    triangles.push(BoundaryTriangle {
                        vertices: v,
                        solid: bi,
                    });
                }
            }
            _ => {
                let span = b
                    .polygon
                    .as_ref()
                    .map(|p| p.span())
                    .or_else(|| b.triangles.as_ref().map(|t| t.span()))
                    .unwrap_or(0..0);
                return Err(c.err(
                    span,
                    format!("{what} needs exactly one of `polygon` or `triangles`"),
                ));
            }
        }
        let reference = match &b.reference {
            None => P2::origin(),
            Some(r) => {
                let [x, y] = *r.get_ref();
                if !(x.is_finite() && y.is_finite()) {
                    return Err(c.err(r.span(), format!("{what}: reference must be finite")));
                }
                P2::new(x, y)
            }
        };
        solids.push(SolidSpec {
            name: label,
            reference,
        });
    }
    // Boundary polygons must not overlap each other.
    for (i, (bi, ri, _)) in rings.iter().enumerate() {
        for (bj, rj, span) in rings.iter().skip(i + 1) {
            if rings_overlap(ri, rj) {
                return Err(c.err(
                    span.clone(),
                    format!(
                        "boundaries `{}` and `{}` overlap; boundary solids must not overlap",
                        solids[*bi].name, solids[*bj].name
                    ),
                ));
            }
        }
    }

    Ok((triangles, solids))
}

fn rings_overlap(a: &[P2], b: &[P2]) -> bool {
    let (na, nb) = (a.len(), b.len());
    for i in 0..na {
        for j in 0..nb {
            if geometry::segments_cross_properly(a[i], a[(i + 1) % na], b[j], b[(j + 1) % nb]) {
                return true;
            }
        }
    }
    let strictly_inside = |p: P2, ring: &[P2]| {
        geometry::point_in_ring(p, ring)
            && (0..ring.len())
                .all(|k| geometry::segment_distance(p, ring[k], ring[(k + 1) % ring.len()]) > 0.0)
    };
    a.iter().any(|p| strictly_inside(*p, b)) || b.iter().any(|p| strictly_inside(*p, a))
}
