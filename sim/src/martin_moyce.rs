//! The Martin & Moyce (1952) dam-break surge-front data (docs/design.md §4) and the comparison
//! with a simulated front.
//!
//! Column of width `a` and height `2a` (a = 2.25 in), `T = t √(2g/a)`, `Z` = front distance from
//! the back wall divided by `a`.
//!
//! # References
//! J. C. Martin, W. J. Moyce, "An experimental study of the collapse of liquid columns on a rigid
//! horizontal plane", Phil. Trans. R. Soc. Lond. A 244 (1952).

/// Measured `(T, Z)` pairs.
pub const DATA: [[f64; 2]; 10] = [
    [0.832, 1.217],
    [1.219, 1.474],
    [1.997, 2.292],
    [2.547, 2.995],
    [3.345, 4.134],
    [4.034, 4.944],
    [4.418, 5.881],
    [5.091, 6.980],
    [5.685, 7.945],
    [6.306, 8.966],
];

/// The simulated `Z` at `t`, linearly interpolated in a `[T, Z]` series sorted by `T`.
pub fn interpolate(series: &[[f64; 2]], t: f64) -> Option<f64> {
    let k = series.iter().position(|p| p[0] >= t)?;
    if k == 0 {
        return (series[0][0] == t).then_some(series[0][1]);
    }
    let (a, b) = (series[k - 1], series[k]);
    let f = (t - a[0]) / (b[0] - a[0]);
    Some(a[1] + f * (b[1] - a[1]))
}

/// Per data point with `T ≤ t_max`: `(T, Z_measured, Z_simulated, relative deviation)`.
pub fn compare(series: &[[f64; 2]], t_max: f64) -> Vec<[f64; 4]> {
    DATA.iter()
        .filter(|d| d[0] <= t_max)
        .filter_map(|d| {
            let z = interpolate(series, d[0])?;
            Some([d[0], d[1], z, (z - d[1]).abs() / d[1]])
        })
        .collect()
}

/// Mean relative deviation of `Z` over the data points with `T ≤ t_max`, or `None` when the
/// series does not reach every such point.
pub fn mean_deviation(series: &[[f64; 2]], t_max: f64) -> Option<f64> {
    let rows = compare(series, t_max);
    let expected = DATA.iter().filter(|d| d[0] <= t_max).count();
    if rows.is_empty() || rows.len() < expected {
        return None;
    }
    Some(rows.iter().map(|r| r[3]).sum::<f64>() / rows.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_data_itself_has_zero_deviation() {
        let series: Vec<[f64; 2]> = DATA.to_vec();
        assert_eq!(mean_deviation(&series, 3.5), Some(0.0));
        assert_eq!(
            interpolate(&series, 1.0),
            Some(1.217 + (1.0 - 0.832) / (1.219 - 0.832) * (1.474 - 1.217))
        );
        assert_eq!(mean_deviation(&series[..3], 3.5), None);
    }
}
