//! Periodic domains (`[domain] periodic = ["x"]`, `"y"` or both): the particles live in
//! `[min, max)` along a periodic axis and see each other, and the walls, across it through
//! the nearest image. Walls are not copied: a particle near the seam also looks at the walls
//! from its images `x ± L` (shift the particle, not the mesh), and the integrals are taken
//! there.

use crate::geometry::{P2, V2};

/// The periodic axes of a domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periodic {
    /// The domain's lower corner.
    pub lo: P2,
    /// The period along x and along y (`None`: not periodic).
    pub period: [Option<f64>; 2],
}

/// The shifts to a point's images within reach of the domain, the identity first.
#[derive(Debug, Clone, Copy)]
pub struct Images {
    s: [V2; 4],
    n: usize,
}

impl Images {
    /// The shifts (the first is zero).
    #[inline]
    pub fn iter(&self) -> impl Iterator<Item = V2> + '_ {
        self.s[..self.n].iter().copied()
    }
}

impl Periodic {
    /// No periodic axis.
    pub fn none() -> Periodic {
        Periodic {
            lo: P2::origin(),
            period: [None, None],
        }
    }

    /// Whether an axis is periodic.
    #[inline]
    pub fn any(&self) -> bool {
        self.period[0].is_some() || self.period[1].is_some()
    }

    /// `d` (a difference of positions) as the nearest image's: each periodic component
    /// reduced to `[−L/2, L/2]`. The identity without periodic axes.
    #[inline]
    pub fn wrap(&self, mut d: V2) -> V2 {
        for (a, p) in self.period.iter().enumerate() {
            if let Some(l) = p {
                d[a] -= l * (d[a] / l).round();
            }
        }
        d
    }

    /// `p` moved into `[min, min + L)` along each periodic axis.
    #[inline]
    pub fn wrap_point(&self, mut p: P2) -> P2 {
        for (a, per) in self.period.iter().enumerate() {
            if let Some(l) = per {
                let t = (p[a] - self.lo[a]).rem_euclid(*l);
                // (`rem_euclid` may round up to `l` itself.)
                p[a] = self.lo[a] + if t >= *l { 0.0 } else { t };
            }
        }
        p
    }

    /// The shifts `s` for which `p + s` is an image of `p` within `reach` of the domain's
    /// far side along a periodic axis: zero first, then one per axis whose seam is within
    /// `reach`, and their combination at a corner.
    #[inline]
    pub fn images(&self, p: P2, reach: f64) -> Images {
        let mut ax = [0.0; 2];
        for (a, per) in self.period.iter().enumerate() {
            if let Some(l) = per {
                if p[a] - self.lo[a] < reach {
                    ax[a] = *l;
                } else if self.lo[a] + l - p[a] < reach {
                    ax[a] = -l;
                }
            }
        }
        let z = V2::zeros();
        let mut s = [z; 4];
        let mut n = 1;
        if ax[0] != 0.0 {
            s[n] = V2::new(ax[0], 0.0);
            n += 1;
        }
        if ax[1] != 0.0 {
            s[n] = V2::new(0.0, ax[1]);
            n += 1;
        }
        if ax[0] != 0.0 && ax[1] != 0.0 {
            s[n] = V2::new(ax[0], ax[1]);
            n += 1;
        }
        Images { s, n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_wrap_and_differences_follow_the_period() {
        let p = Periodic {
            lo: P2::new(-1.0, 0.0),
            period: [Some(2.0), None],
        };
        assert_eq!(p.wrap(V2::new(1.5, 3.0)), V2::new(-0.5, 3.0));
        assert_eq!(p.wrap(V2::new(-1.2, 0.0)), V2::new(0.8, 0.0));
        assert_eq!(p.wrap_point(P2::new(1.25, 7.0)), P2::new(-0.75, 7.0));
        assert_eq!(p.wrap_point(P2::new(-1.5, 0.0)), P2::new(0.5, 0.0));
        let near_left: Vec<V2> = p.images(P2::new(-0.9, 0.5), 0.2).iter().collect();
        assert_eq!(near_left, [V2::zeros(), V2::new(2.0, 0.0)]);
        let near_right: Vec<V2> = p.images(P2::new(0.95, 0.5), 0.2).iter().collect();
        assert_eq!(near_right, [V2::zeros(), V2::new(-2.0, 0.0)]);
        assert_eq!(p.images(P2::new(0.0, 0.5), 0.2).iter().count(), 1);
        assert_eq!(
            Periodic::none().wrap(V2::new(5.0, -7.0)),
            V2::new(5.0, -7.0)
        );
        let both = Periodic {
            lo: P2::new(0.0, 0.0),
            period: [Some(1.0), Some(1.0)],
        };
        assert_eq!(both.images(P2::new(0.05, 0.95), 0.1).iter().count(), 4);
    }
}
