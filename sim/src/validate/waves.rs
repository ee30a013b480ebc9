//! The wave maker's validation: linear wave maker theory, and the wave heights a vertical
//! probe (`gauge`, `probes.csv`) measures.
//!
//! Reference: O. S. Biesel & F. Suquet, "Les appareils générateurs de houle en laboratoire",
//! La Houille Blanche 6 (1951); R. G. Dean & R. A. Dalrymple, "Water Wave Mechanics for
//! Engineers and Scientists", World Scientific (1991), §6.2: a piston of stroke `S` in water
//! of depth `d` makes, far from the paddle, waves of height
//! `H = S · 2 (cosh 2kd − 1) / (sinh 2kd + 2kd)`, `k` the wave number of the dispersion
//! relation `ω² = g k tanh(kd)`.

/// The wave number `k` of `ω² = g k tanh(kd)` (Newton's method from the deep-water value).
pub fn wave_number(omega: f64, depth: f64, g: f64) -> f64 {
    let mut k = (omega * omega / g).max(omega / (g * depth).sqrt());
    for _ in 0..100 {
        let th = (k * depth).tanh();
        let f = g * k * th - omega * omega;
        let df = g * th + g * k * depth * (1.0 - th * th);
        let step = f / df;
        k -= step;
        if step.abs() <= 1e-15 * k {
            break;
        }
    }
    k
}

/// `H/S` of a piston wave maker at `kd` (Biesel's transfer function).
pub fn piston_transfer(kd: f64) -> f64 {
    2.0 * ((2.0 * kd).cosh() - 1.0) / ((2.0 * kd).sinh() + 2.0 * kd)
}

/// The free-surface elevation at one output time from a vertical probe's samples
/// `(y, has fluid)`, bottom to top: the top of the column of samples that have fluid from the
/// bottom up (spray above a gap is not the surface). `None` if the lowest sample is dry.
pub fn column_top(samples: &[(f64, bool)]) -> Option<f64> {
    let mut top = None;
    for &(y, wet) in samples {
        if !wet {
            break;
        }
        top = Some(y);
    }
    top
}

/// The heights of the waves of an elevation record `(t, η)` (ascending `t`) within
/// `[t0, t1]`: zero up-crossings of the window's mean level delimit the waves, each one's
/// height its highest minus its lowest `η`. Returns `(start time, height)` per complete wave.
pub fn wave_heights(eta: &[(f64, f64)], t0: f64, t1: f64) -> Vec<(f64, f64)> {
    let seg: Vec<(f64, f64)> = eta
        .iter()
        .copied()
        .filter(|&(t, _)| t >= t0 && t <= t1)
        .collect();
    if seg.len() < 3 {
        return Vec::new();
    }
    let mean = seg.iter().map(|p| p.1).sum::<f64>() / seg.len() as f64;
    let ups: Vec<usize> = (1..seg.len())
        .filter(|&i| seg[i - 1].1 < mean && seg[i].1 >= mean)
        .collect();
    ups.windows(2)
        .map(|w| {
            let part = &seg[w[0]..w[1]];
            let hi = part.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            let lo = part.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            (seg[w[0]].0, hi - lo)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dispersion relation is solved (residual), and the transfer function has its
    /// known limits: `H/S → kd` in shallow water, `→ 2` in deep water (Dean & Dalrymple
    /// §6.2), and is increasing between.
    #[test]
    fn linear_wave_maker_theory() {
        for (omega, d) in [(0.5, 0.1), (6.0, 0.2), (20.0, 3.0)] {
            let k = wave_number(omega, d, 9.81);
            let r = 9.81 * k * (k * d).tanh() - omega * omega;
            assert!(r.abs() < 1e-12 * omega * omega, "{omega}, {d}: {r}");
        }
        for kd in [1e-4, 1e-3] {
            assert!((piston_transfer(kd) / kd - 1.0).abs() < 1e-3, "{kd}");
        }
        assert!((piston_transfer(20.0) - 2.0).abs() < 1e-12);
        let mut last = 0.0;
        for i in 1..100 {
            let v = piston_transfer(i as f64 * 0.05);
            assert!(v > last);
            last = v;
        }
    }

    #[test]
    fn waves_of_a_sine_record_have_its_height() {
        let eta: Vec<(f64, f64)> = (0..1000)
            .map(|i| {
                let t = i as f64 * 0.01;
                (t, 0.02 * (2.0 * std::f64::consts::PI * t).sin() + 0.003)
            })
            .collect();
        let hs = wave_heights(&eta, 1.0, 9.0);
        assert_eq!(hs.len(), 7);
        for (_, h) in hs {
            assert!((h - 0.04).abs() < 1e-4, "{h}");
        }
        assert_eq!(
            column_top(&[(0.0, true), (0.1, true), (0.2, false), (0.3, true)]),
            Some(0.1)
        );
        assert_eq!(column_top(&[(0.0, false), (0.1, true)]), None);
    }
}
