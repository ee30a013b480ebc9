//! Probes: the fluid sampled along the scene's `[[probes]]` segments at every output time,
//! appended to `DIR/probes.csv` with the columns `t,probe,i,x,y,u,v,rho`.
//!
//! Each field is the Shepard-normalised SPH interpolation of the particles within the support
//! radius `h` of the sample point `x` (volumes `Vⱼ = mⱼ/ρⱼ`, `Wⱼ = W(|x − xⱼ|, h)`):
//! ```text
//! u(x) = Σ Vⱼ Wⱼ uⱼ / Σ Vⱼ Wⱼ,     ρ(x) = Σ mⱼ Wⱼ / Σ Vⱼ Wⱼ
//! ```
//! which reproduces a constant field exactly (to rounding). Where no particle is within `h`
//! the point has no value: its `u`, `v`, `rho` fields are empty in the CSV, never zero.

use std::io::Write;

use integrals::Kernel;

use crate::geometry::{P2, V2};
use crate::scene::Probe;
use crate::solver::Fluid;

/// The interpolated velocity and density at `x`, or `None` where no particle is within `h`.
pub fn sample<K: Kernel>(
    fluid: &Fluid,
    h: f64,
    x: P2,
    periodic: &crate::periodic::Periodic,
) -> Option<(V2, f64)> {
    let (mut vol, mut mom, mut mass) = (0.0, V2::zeros(), 0.0);
    let inv_h = 1.0 / h;
    for j in 0..fluid.len() {
        let q = periodic.wrap(x - fluid.x[j]).norm() * inv_h;
        if q >= 1.0 {
            continue;
        }
        let w = K::w(q) * inv_h * inv_h;
        let v = fluid.mass[j] / fluid.rho[j] * w;
        vol += v;
        mom += fluid.v[j] * v;
        mass += fluid.mass[j] * w;
    }
    (vol > 0.0).then(|| (mom / vol, mass / vol))
}

/// The header line of `probes.csv`.
pub const HEADER: &str = "t,probe,i,x,y,u,v,rho";

/// Appends one row per sample point of every probe at time `t`.
pub fn write_rows<K: Kernel>(
    out: &mut impl Write,
    t: f64,
    probes: &[Probe],
    fluid: &Fluid,
    h: f64,
    periodic: &crate::periodic::Periodic,
) -> std::io::Result<()> {
    for p in probes {
        for (i, x) in p.samples().into_iter().enumerate() {
            write!(
                out,
                "{t},{},{i},{},{}",
                crate::csv::field(&p.name),
                x.x,
                x.y
            )?;
            match sample::<K>(fluid, h, x, periodic) {
                Some((u, rho)) => writeln!(out, ",{},{},{rho}", u.x, u.y)?,
                None => writeln!(out, ",,,")?,
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::periodic::Periodic;
    use integrals::kernels::Wendland4;

    /// A square lattice of spacing `dx` over `[0, 1]²` with the velocity `u` and density `rho`
    /// everywhere, masses `rho dx²`.
    fn lattice(dx: f64, u: V2, rho: f64) -> Fluid {
        let n = (1.0 / dx).round() as usize;
        let x: Vec<P2> = (0..n * n)
            .map(|k| P2::new(((k % n) as f64 + 0.5) * dx, ((k / n) as f64 + 0.5) * dx))
            .collect();
        let mut f = Fluid::new(&x, rho * dx * dx, rho);
        f.v.iter_mut().for_each(|v| *v = u);
        f
    }

    #[test]
    fn constant_fields_are_reproduced_and_empty_space_has_no_value() {
        let (u, rho) = (V2::new(1.5, -0.25), 997.0);
        let f = lattice(0.05, u, rho);
        let h = 0.15;
        for x in [P2::new(0.5, 0.5), P2::new(0.01, 0.3), P2::new(0.999, 0.999)] {
            let (su, srho) =
                sample::<Wendland4>(&f, h, x, &Periodic::none()).expect("fluid nearby");
            assert!((su - u).norm() < 1e-14 * u.norm(), "{x}: {su}");
            assert!((srho - rho).abs() < 1e-12 * rho, "{x}: {srho}");
        }
        assert!(sample::<Wendland4>(&f, h, P2::new(1.5, 0.5), &Periodic::none()).is_none());
    }

    #[test]
    fn a_linear_field_is_reproduced_in_the_interior() {
        // On a symmetric lattice neighbourhood the Shepard interpolant of a linear field is
        // exact at a lattice-symmetric point (the first moments cancel).
        let mut f = lattice(0.05, V2::zeros(), 1000.0);
        for j in 0..f.len() {
            f.v[j] = V2::new(2.0 * f.x[j].x - f.x[j].y, 0.5 + f.x[j].y);
        }
        let x = P2::new(0.525, 0.475); // a lattice point: the neighbourhood is symmetric
        let (su, _) = sample::<Wendland4>(&f, 0.15, x, &Periodic::none()).expect("fluid nearby");
        let want = V2::new(2.0 * x.x - x.y, 0.5 + x.y);
        assert!((su - want).norm() < 1e-13, "{su} vs {want}");
    }

    #[test]
    fn rows_name_each_point_and_leave_empty_fields_where_there_is_no_fluid() {
        let f = lattice(0.1, V2::new(1.0, 0.0), 1000.0);
        let probe = Probe {
            name: "line".into(),
            start: P2::new(0.5, 0.5),
            end: P2::new(3.5, 0.5),
            points: 4,
        };
        let mut out = Vec::new();
        write_rows::<Wendland4>(&mut out, 0.25, &[probe], &f, 0.3, &Periodic::none()).unwrap();
        let text = String::from_utf8(out).unwrap();
        let rows: Vec<&str> = text.lines().collect();
        assert_eq!(rows.len(), 4);
        assert!(rows[0].starts_with("0.25,line,0,0.5,0.5,"), "{}", rows[0]);
        let fields: Vec<&str> = rows[0].split(',').collect();
        assert_eq!(fields.len(), 8);
        assert!((fields[5].parse::<f64>().unwrap() - 1.0).abs() < 1e-14);
        assert_eq!(rows[3], "0.25,line,3,3.5,0.5,,,");
    }
}
