//! Test configurations shared by the workspace tests: a particle, a support radius and a
//! triangle, built from samples in `[0, 1)`.
//!
//! The builders are plain functions of unit samples (no dependency on a test framework), so
//! property tests drive them with e.g. `proptest::array::uniform14(0.0..1.0).prop_map(ordinary)`
//! and deterministic tests with [`SplitMix64`]. Every builder returns a valid, non-degenerate
//! triangle by construction (no rejection needed).

use integrals::Triangle;
use nalgebra::Point2;

/// A particle at `x` with support radius `h` and a triangle (vertices in the order given).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Particle position.
    pub x: [f64; 2],
    /// Support radius.
    pub h: f64,
    /// Vertices.
    pub tri: [[f64; 2]; 3],
}

impl Config {
    /// The triangle.
    pub fn triangle(&self) -> Triangle {
        Triangle::from(self.tri)
    }

    /// The particle position.
    pub fn particle(&self) -> Point2<f64> {
        Point2::new(self.x[0], self.x[1])
    }

    /// The same configuration with the vertices in the order `perm` (vertex `k` of the result
    /// is vertex `perm[k]` of `self`).
    pub fn permuted(&self, perm: [usize; 3]) -> Config {
        Config {
            tri: perm.map(|i| self.tri[i]),
            ..*self
        }
    }

    /// Everything moved by `t`.
    pub fn translated(&self, t: [f64; 2]) -> Config {
        let mv = |p: [f64; 2]| [p[0] + t[0], p[1] + t[1]];
        Config {
            x: mv(self.x),
            h: self.h,
            tri: self.tri.map(mv),
        }
    }

    /// Everything rotated by `angle` about `centre`.
    pub fn rotated(&self, angle: f64, centre: [f64; 2]) -> Config {
        let (s, c) = angle.sin_cos();
        let rot = |p: [f64; 2]| {
            let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
            [centre[0] + c * dx - s * dy, centre[1] + s * dx + c * dy]
        };
        Config {
            x: rot(self.x),
            h: self.h,
            tri: self.tri.map(rot),
        }
    }

    /// Everything mirrored in the vertical line `x = x0` (orientation flips).
    pub fn mirrored(&self, x0: f64) -> Config {
        let m = |p: [f64; 2]| [2.0 * x0 - p[0], p[1]];
        Config {
            x: m(self.x),
            h: self.h,
            tri: self.tri.map(m),
        }
    }

    /// The particle moved by `d`, the triangle unchanged.
    pub fn with_particle_moved(&self, d: [f64; 2]) -> Config {
        Config {
            x: [self.x[0] + d[0], self.x[1] + d[1]],
            ..*self
        }
    }
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// An "ordinary" configuration from 14 unit samples:
/// - `h ∈ [0.1, 10]` (log-uniform), particle in `[−5, 5]²`;
/// - triangle diameter `0.05 h … 3 h`, centroid within `1.5 h` of the particle (so the
///   particle is inside, outside or straddled, and the support is cut in every way);
/// - vertices at angles `2πk/3 ± 0.6` around the centroid and radii `[0.5, 1]` of the size,
///   so every angle of the triangle is well away from 0 and π;
/// - either orientation (`s[13]`).
pub fn ordinary(s: [f64; 14]) -> Config {
    let tau = std::f64::consts::TAU;
    let h = 10f64.powf(lerp(-1.0, 1.0, s[0]));
    let x = [lerp(-5.0, 5.0, s[1]), lerp(-5.0, 5.0, s[2])];
    let size = lerp(0.05, 3.0, s[3]) * h / 2.0;
    let (rho, phi) = (1.5 * h * s[4], tau * s[5]);
    let centre = [x[0] + rho * phi.cos(), x[1] + rho * phi.sin()];
    let base = tau * s[6];
    let mut tri = [[0.0; 2]; 3];
    for (k, v) in tri.iter_mut().enumerate() {
        let a = base + tau * k as f64 / 3.0 + lerp(-0.6, 0.6, s[7 + k]);
        let r = size * lerp(0.5, 1.0, s[10 + k]);
        *v = [centre[0] + r * a.cos(), centre[1] + r * a.sin()];
    }
    if s[13] < 0.5 {
        tri.swap(1, 2);
    }
    Config { x, h, tri }
}

/// The kernel index `0..6` (into `BuiltIn::ALL`) from a unit sample.
pub fn kernel_index(s: f64) -> usize {
    ((s * 6.0) as usize).min(5)
}

/// A small deterministic generator (SplitMix64) for tests that need many reproducible samples.
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform sample in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `N` uniform samples in `[0, 1)`.
    pub fn units<const N: usize>(&mut self) -> [f64; N] {
        std::array::from_fn(|_| self.unit())
    }
}

/// `n` triangles fanning around `centre` out to radius `radius` (the regular `n`-gon), each
/// `(centre, pₖ, pₖ₊₁)`, counter-clockwise. Covers the disc of radius `radius·cos(π/n)`.
pub fn fan(centre: [f64; 2], radius: f64, n: usize, phase: f64) -> Vec<[[f64; 2]; 3]> {
    let tau = std::f64::consts::TAU;
    let p = |k: usize| {
        let a = phase + tau * k as f64 / n as f64;
        [centre[0] + radius * a.cos(), centre[1] + radius * a.sin()]
    };
    (0..n).map(|k| [centre, p(k), p(k + 1)]).collect()
}

/// A triangulation of the square `[c − half, c + half]²`: an `n × n` grid whose interior
/// nodes are jittered by up to `0.3` of the spacing (cells stay convex), each cell cut along a
/// random diagonal, each triangle in a random orientation.
pub fn jittered_square(
    centre: [f64; 2],
    half: f64,
    n: usize,
    rng: &mut SplitMix64,
) -> Vec<[[f64; 2]; 3]> {
    let step = 2.0 * half / n as f64;
    let mut nodes = vec![[0.0; 2]; (n + 1) * (n + 1)];
    for j in 0..=n {
        for i in 0..=n {
            let mut p = [
                centre[0] - half + step * i as f64,
                centre[1] - half + step * j as f64,
            ];
            if i > 0 && i < n {
                p[0] += 0.3 * step * (2.0 * rng.unit() - 1.0);
            }
            if j > 0 && j < n {
                p[1] += 0.3 * step * (2.0 * rng.unit() - 1.0);
            }
            nodes[j * (n + 1) + i] = p;
        }
    }
    let at = |i: usize, j: usize| nodes[j * (n + 1) + i];
    let mut out = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            let pair = if rng.unit() < 0.5 {
                [[a, b, c], [a, c, d]]
            } else {
                [[a, b, d], [b, c, d]]
            };
            for mut t in pair {
                if rng.unit() < 0.5 {
                    t.swap(1, 2);
                }
                out.push(t);
            }
        }
    }
    out
}
