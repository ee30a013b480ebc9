//! The `[[boundaries]]` sections: the boundary solids, each a polygon (triangulated here) or
//! explicit triangles, and the size of their triangles (`physics.triangle_size`).

use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use crate::geometry::{self, P2, V2};

use super::{closed_ring, finite_pt, positive, BoundaryModel, Ctx, Overrides, SceneError};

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
    /// The surface velocity's translation part (default zero).
    pub velocity: Option<Spanned<[f64; 2]>>,
    /// The surface velocity's rotation rate ω (rad/s, counter-clockwise), about `centre`.
    pub angular_velocity: Option<Spanned<f64>>,
    /// The centre of that rotation (required with `angular_velocity`).
    pub centre: Option<Spanned<[f64; 2]>>,
    /// A prescribed motion of the geometry (`[boundaries.motion]`).
    pub motion: Option<Spanned<MotionFile>>,
    /// A free body, moved by the fluid and gravity (`[boundaries.body]`).
    pub body: Option<Spanned<BodyFile>>,
}

/// `[boundaries.body]`: the solid is a free rigid body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BodyFile {
    pub density: Option<Spanned<f64>>,
    pub mass: Option<Spanned<f64>>,
    pub rotates: Option<bool>,
    pub vertical_only: Option<bool>,
}

/// A free rigid body (`[boundaries.body]`): its mass per unit depth (from `density` times the
/// area of its triangles, or `mass`), and its constraints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodySpec {
    /// Its density (kg/m³), when given (the mass is then density × area).
    pub density: Option<f64>,
    /// Its mass per unit depth, when given instead.
    pub mass: Option<f64>,
    /// Whether it may turn (`rotates`, default true).
    pub rotates: bool,
    /// Whether it moves vertically only (`vertical_only`, default false).
    pub vertical_only: bool,
}

/// `[boundaries.motion]`: the solid's geometry moves rigidly, as a function of time.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MotionFile {
    pub velocity: Option<Spanned<[f64; 2]>>,
    pub amplitude: Option<Spanned<[f64; 2]>>,
    pub angular_frequency: Option<Spanned<f64>>,
    pub phase: Option<Spanned<[f64; 2]>>,
    pub angular_velocity: Option<Spanned<f64>>,
    pub angle_amplitude: Option<Spanned<f64>>,
    pub angle_phase: Option<Spanned<f64>>,
    pub centre: Option<Spanned<[f64; 2]>>,
    pub start_time: Option<Spanned<f64>>,
}

/// A prescribed rigid motion of a solid's geometry (`[boundaries.motion]`): every point `x₀`
/// of the solid as declared is at time `t` at
/// ```text
/// x(t) = R(θ(t)) (x₀ − c) + c + D(t)
/// D(t) = V t + A ∘ (sin(ω t + φ) − sin φ)           (per axis: a piston, a shaker)
/// θ(t) = Ω t + Θ (sin(ω t + φ_θ) − sin φ_θ)         (a stirrer; a flap about its hinge c)
/// ```
/// so that it starts where it is declared; `t` counts from `start_time` (the solid is at rest
/// before it: the water may settle first). Its velocity field is rigid:
/// `v(x) = D'(t) + θ'(t) × (x − c − D(t))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// `V`: a constant velocity.
    pub velocity: V2,
    /// `A`: the sinusoidal translation's amplitude per axis.
    pub amplitude: V2,
    /// `ω` (rad/s) of the sinusoidal translation and rotation.
    pub angular_frequency: f64,
    /// `φ` per axis.
    pub phase: V2,
    /// `Ω`: a constant rotation rate (rad/s, counter-clockwise).
    pub angular_velocity: f64,
    /// `Θ`: the sinusoidal rotation's amplitude (rad).
    pub angle_amplitude: f64,
    /// `φ_θ`.
    pub angle_phase: f64,
    /// `c`: the point the rotation turns about, as declared (it moves with `D`).
    pub centre: P2,
    /// When the motion starts (s).
    pub start_time: f64,
}

impl Motion {
    /// The motion's own clock at the simulation's time `t`: zero until it starts.
    #[inline]
    fn clock(&self, t: f64) -> f64 {
        (t - self.start_time).max(0.0)
    }

    /// Whether it has started by `t` (its velocity is zero before).
    #[inline]
    fn started(&self, t: f64) -> bool {
        t >= self.start_time
    }

    /// `D(t)`.
    pub fn displacement(&self, t: f64) -> V2 {
        let t = self.clock(t);
        let w = self.angular_frequency;
        let (a, p) = (self.amplitude, self.phase);
        self.velocity * t + V2::new(wave(a.x, w, t, p.x)[0], wave(a.y, w, t, p.y)[0])
    }

    /// `D'(t)`.
    pub fn translation_velocity(&self, t: f64) -> V2 {
        if !self.started(t) {
            return V2::zeros();
        }
        let t = self.clock(t);
        let w = self.angular_frequency;
        let (a, p) = (self.amplitude, self.phase);
        self.velocity + V2::new(wave(a.x, w, t, p.x)[1], wave(a.y, w, t, p.y)[1])
    }

    /// `θ(t)`.
    pub fn angle(&self, t: f64) -> f64 {
        let t = self.clock(t);
        let w = wave(
            self.angle_amplitude,
            self.angular_frequency,
            t,
            self.angle_phase,
        );
        self.angular_velocity * t + w[0]
    }

    /// `θ'(t)`.
    pub fn angular_rate(&self, t: f64) -> f64 {
        if !self.started(t) {
            return 0.0;
        }
        let t = self.clock(t);
        let w = wave(
            self.angle_amplitude,
            self.angular_frequency,
            t,
            self.angle_phase,
        );
        self.angular_velocity + w[1]
    }

    /// The velocity field at time `t`, in the world frame: `D'(t) + θ'(t) × (x − c − D(t))`.
    pub fn surface_velocity(&self, t: f64) -> SurfaceVelocity {
        SurfaceVelocity {
            v: self.translation_velocity(t),
            omega: self.angular_rate(t),
            centre: self.centre + self.displacement(t),
        }
    }

    /// A bound on the speed of any point within `reach` of the centre, at any time.
    pub fn max_speed(&self, reach: f64) -> f64 {
        let w = self.angular_frequency.abs();
        (self.velocity.norm() + self.amplitude.norm() * w)
            + (self.angular_velocity.abs() + self.angle_amplitude.abs() * w) * reach
    }
}

/// The velocity of a solid's surface, `v_b(x) = V + ω × (x − c)`: zero (a no-slip wall, the
/// default), a constant one (a lid sliding along itself), or a rigid rotation about a point
/// (a rotating cylinder). The geometry does not move: the velocity is the wall's boundary
/// condition. Linear in `x`, so its values at a triangle's vertices represent it exactly over
/// the triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceVelocity {
    /// The translation `V`.
    pub v: V2,
    /// The rotation rate `ω`.
    pub omega: f64,
    /// The centre `c` of the rotation.
    pub centre: P2,
}

impl SurfaceVelocity {
    /// A wall at rest.
    pub const ZERO: SurfaceVelocity = SurfaceVelocity {
        v: V2::new(0.0, 0.0),
        omega: 0.0,
        centre: P2::new(0.0, 0.0),
    };

    /// `V + ω × (x − c)`.
    #[inline]
    pub fn at(&self, x: P2) -> V2 {
        let r = x - self.centre;
        self.v + V2::new(-r.y, r.x) * self.omega
    }

    /// Whether the surface moves.
    #[inline]
    pub fn moving(&self) -> bool {
        self.v != V2::zeros() || self.omega != 0.0
    }

    /// Whether it rotates (varies along the wall).
    #[inline]
    pub fn rotating(&self) -> bool {
        self.omega != 0.0
    }
}

/// A boundary solid as the scene declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidSpec {
    /// Its name (`name`, or `boundary N` for the N-th `[[boundaries]]` entry).
    pub name: String,
    /// The point about which its torque is reported (`reference`, default the origin).
    pub reference: P2,
    /// Its surface velocity (`velocity`, `angular_velocity` about `centre`; default zero).
    pub velocity: SurfaceVelocity,
    /// Its prescribed motion (`[boundaries.motion]`; none: the geometry stays put).
    pub motion: Option<Motion>,
    /// A free body (`[boundaries.body]`).
    pub body: Option<BodySpec>,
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
        let point = |key: &str, p: &Option<Spanned<[f64; 2]>>| {
            p.as_ref()
                .map(|p| finite_pt(c, p, &format!("{what}: {key}")))
                .transpose()
        };
        let reference = point("reference", &b.reference)?.unwrap_or_else(P2::origin);
        let v = point("velocity", &b.velocity)?.map_or(V2::zeros(), |p| p.coords);
        let centre = point("centre", &b.centre)?;
        let omega = match &b.angular_velocity {
            None => 0.0,
            Some(w) if w.get_ref().is_finite() => *w.get_ref(),
            Some(w) => {
                return Err(c.err(w.span(), format!("{what}: angular_velocity must be finite")))
            }
        };
        let centre = match (&b.angular_velocity, centre) {
            (Some(_), Some(p)) => p,
            (Some(w), None) => {
                return Err(c.err(
                    w.span(),
                    format!(
                    "{what}: angular_velocity needs the centre of the rotation, centre = [x, y]"
                ),
                ))
            }
            (None, Some(_)) => {
                let span = b.centre.as_ref().map_or(0..0, |p| p.span());
                return Err(c.err(
                    span,
                    format!("{what}: centre is the centre of angular_velocity, which is not given"),
                ));
            }
            (None, None) => P2::origin(),
        };
        let motion = match &b.motion {
            None => None,
            Some(m) => {
                if b.velocity.is_some() || b.angular_velocity.is_some() {
                    return Err(c.err(
                        m.span(),
                        format!("{what}: a moving solid's surface moves with it; `velocity` and `angular_velocity` (a surface velocity of a solid that stays put) cannot be given with `[boundaries.motion]`"),
                    ));
                }
                Some(motion(c, m, &what)?)
            }
        };
        let body = match &b.body {
            None => None,
            Some(bf) => {
                if b.velocity.is_some() || b.angular_velocity.is_some() || b.motion.is_some() {
                    return Err(c.err(
                        bf.span(),
                        format!("{what}: a free body moves as the fluid and gravity push it; `velocity`, `angular_velocity` and `[boundaries.motion]` cannot be given with `[boundaries.body]`"),
                    ));
                }
                let f = bf.get_ref();
                let pos = |key: &str, v: &Option<Spanned<f64>>| match v {
                    None => Ok(None),
                    Some(x) if x.get_ref().is_finite() && *x.get_ref() > 0.0 => {
                        Ok(Some(*x.get_ref()))
                    }
                    Some(x) => Err(c.err(x.span(), format!("{what}: body.{key} must be positive"))),
                };
                let (density, mass) = (pos("density", &f.density)?, pos("mass", &f.mass)?);
                if density.is_some() == mass.is_some() {
                    return Err(c.err(
                        bf.span(),
                        format!("{what}: a body needs exactly one of `density` (kg/m^3) or `mass` (kg per unit depth)"),
                    ));
                }
                Some(BodySpec {
                    density,
                    mass,
                    rotates: f.rotates.unwrap_or(true),
                    vertical_only: f.vertical_only.unwrap_or(false),
                })
            }
        };
        solids.push(SolidSpec {
            name: label,
            reference,
            velocity: SurfaceVelocity { v, omega, centre },
            motion,
            body,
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

/// `a (sin(ω t + φ) − sin φ)` and its rate `a ω cos(ω t + φ)` (both zero for `a = 0`).
#[inline]
fn wave(a: f64, w: f64, t: f64, p: f64) -> [f64; 2] {
    if a == 0.0 {
        [0.0, 0.0]
    } else {
        [a * ((w * t + p).sin() - p.sin()), a * w * (w * t + p).cos()]
    }
}

/// Validates `[boundaries.motion]`.
fn motion(c: &Ctx, m: &Spanned<MotionFile>, what: &str) -> Result<Motion, SceneError> {
    let f = m.get_ref();
    let what = format!("{what}: motion");
    let point = |key: &str, p: &Option<Spanned<[f64; 2]>>| {
        p.as_ref()
            .map(|p| finite_pt(c, p, &format!("{what}.{key}")))
            .transpose()
    };
    let number = |key: &str, v: &Option<Spanned<f64>>| match v {
        None => Ok(None),
        Some(x) if x.get_ref().is_finite() => Ok(Some(*x.get_ref())),
        Some(x) => Err(c.err(x.span(), format!("{what}.{key} must be finite"))),
    };
    let velocity = point("velocity", &f.velocity)?.map_or(V2::zeros(), |p| p.coords);
    let amplitude = point("amplitude", &f.amplitude)?.map_or(V2::zeros(), |p| p.coords);
    let phase = point("phase", &f.phase)?.map_or(V2::zeros(), |p| p.coords);
    let centre = point("centre", &f.centre)?;
    let angular_frequency = number("angular_frequency", &f.angular_frequency)?;
    let angular_velocity = number("angular_velocity", &f.angular_velocity)?.unwrap_or(0.0);
    let angle_amplitude = number("angle_amplitude", &f.angle_amplitude)?.unwrap_or(0.0);
    let angle_phase = number("angle_phase", &f.angle_phase)?.unwrap_or(0.0);
    let start_time = number("start_time", &f.start_time)?.unwrap_or(0.0);
    if start_time < 0.0 {
        let span = f.start_time.as_ref().map_or(m.span(), |s| s.span());
        return Err(c.err(span, format!("{what}.start_time must not be negative")));
    }
    let waves = amplitude != V2::zeros() || angle_amplitude != 0.0;
    let angular_frequency = match (angular_frequency, waves) {
        (Some(w), true) if w > 0.0 => w,
        (Some(_), true) => {
            let span = f.angular_frequency.as_ref().map_or(m.span(), |w| w.span());
            return Err(c.err(span, format!("{what}.angular_frequency must be positive")));
        }
        (None, true) => {
            return Err(c.err(
                m.span(),
                format!(
                    "{what}: `amplitude` and `angle_amplitude` need `angular_frequency` (rad/s)"
                ),
            ))
        }
        (Some(_), false) => {
            let span = f.angular_frequency.as_ref().map_or(m.span(), |w| w.span());
            return Err(c.err(
                span,
                format!("{what}.angular_frequency is the frequency of `amplitude` or `angle_amplitude`, and neither is given"),
            ));
        }
        (None, false) => 0.0,
    };
    let turns = angular_velocity != 0.0 || angle_amplitude != 0.0;
    let centre = match (centre, turns) {
        (Some(p), true) => p,
        (None, true) => {
            return Err(c.err(
                m.span(),
                format!("{what}: a rotation needs the point it turns about, centre = [x, y]"),
            ))
        }
        (Some(_), false) => {
            let span = f.centre.as_ref().map_or(m.span(), |p| p.span());
            return Err(c.err(
                span,
                format!("{what}.centre is the centre of a rotation, and neither `angular_velocity` nor `angle_amplitude` is given"),
            ));
        }
        (None, false) => P2::origin(),
    };
    let motion = Motion {
        velocity,
        amplitude,
        angular_frequency,
        phase,
        angular_velocity,
        angle_amplitude,
        angle_phase,
        centre,
        start_time,
    };
    if motion.max_speed(1.0) == 0.0 {
        return Err(c.err(
            m.span(),
            format!("{what}: no motion given (velocity, amplitude, angular_velocity or angle_amplitude)"),
        ));
    }
    Ok(motion)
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
