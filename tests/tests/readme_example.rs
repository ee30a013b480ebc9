//! The README's ten-line example, compiled and run.

integrals::kernel! {
    /// Wendland C2.
    pub Wendland2 = "(1 - q)^4 (1 + 4q)";
}

integrals::kernel! {
    /// Cubic B-spline.
    pub MyCubic = {
        0 .. 1/2 => "(1 - q)^3 - 4(1/2 - q)^3",
        1/2 .. 1 => "(1 - q)^3",
    };
}

#[test]
fn readme_example_runs() -> Result<(), integrals::IntegralError> {
    let tri = integrals::Triangle::from([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let r = integrals::integrate::<Wendland2>(&tri, nalgebra::Point2::new(0.2, 0.3), 0.5)?;
    println!("M0 = {}, G0 = {}", r.value(), r.gradient());
    println!(
        "V = {:?}, G = {:?}",
        r.value_weights(),
        r.gradient_weights()
    );
    // The particle is inside the triangle, 0.2 from two of its edges and 0.5·√2·0.5 from the
    // third: most, not all, of the support is covered, and Σ Vᵢ = M0.
    assert!(r.value() > 0.5 && r.value() < 1.0);
    let v = r.value_weights();
    assert!((v.iter().sum::<f64>() - r.value()).abs() < 1e-15);
    let c = integrals::integrate::<MyCubic>(&tri, nalgebra::Point2::new(0.2, 0.3), 0.5)?;
    assert!(c.value() > 0.5 && c.value() < 1.0);
    Ok(())
}
