//! The public API on bad and special input: clear errors, never a panic or a NaN.

use integrals::kernels::{Cubic, Wendland4};
use integrals::{IntegralError, Triangle};
use nalgebra::Point2;

fn tri() -> Triangle {
    Triangle::from([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
}

#[test]
fn non_finite_coordinates_are_errors() {
    let x = Point2::new(f64::NAN, 0.0);
    let e = integrals::integrate::<Wendland4>(&tri(), x, 0.5).unwrap_err();
    assert!(matches!(
        e,
        IntegralError::NonFiniteCoordinate { what: "x", .. }
    ));
    assert!(e.to_string().contains("not finite"));
    let bad = Triangle::from([[0.0, 0.0], [f64::INFINITY, 0.0], [0.0, 1.0]]);
    let e = integrals::value::<Wendland4>(&bad, Point2::new(0.1, 0.1), 0.5).unwrap_err();
    assert!(matches!(
        e,
        IntegralError::NonFiniteCoordinate { what: "tri[1]", .. }
    ));
}

#[test]
fn bad_support_radius_is_an_error() {
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e =
            integrals::value_and_gradient::<Cubic>(&tri(), Point2::new(0.1, 0.1), h).unwrap_err();
        assert!(matches!(e, IntegralError::BadSupport { .. }), "{h}");
        assert!(e.to_string().contains("support radius"));
    }
}

#[test]
fn overflowing_normalisation_is_an_error_not_a_nan() {
    let far = Triangle::from([[1e300, 0.0], [-1e300, 0.0], [0.0, 1e300]]);
    let r = integrals::integrate::<Wendland4>(&far, Point2::new(0.0, 0.0), 1e-300);
    assert!(matches!(r, Err(IntegralError::Overflow)));
}

#[test]
fn zero_area_and_outside_give_exact_zeros() {
    let flat = Triangle::from([[0.0, 0.0], [1.0, 1.0], [0.5, 0.5]]);
    let repeated = Triangle::from([[0.1, 0.2], [0.1, 0.2], [0.5, 0.5]]);
    let outside = Triangle::from([[3.0, 3.0], [4.0, 3.0], [3.0, 4.0]]);
    for t in [flat, repeated, outside] {
        let r = integrals::integrate::<Wendland4>(&t, Point2::new(0.2, 0.3), 1.0).unwrap();
        assert_eq!(r.value(), 0.0);
        assert_eq!(r.value_weights(), [0.0; 3]);
        assert_eq!(r.gradient(), nalgebra::Vector2::zeros());
        assert_eq!(
            integrals::value::<Wendland4>(&t, Point2::new(0.2, 0.3), 1.0).unwrap(),
            0.0
        );
    }
}

#[test]
fn precision_fast_agrees_with_exact_to_its_stated_accuracy() {
    let t = Triangle::from([[-0.3, -0.2], [0.7, 0.1], [0.1, 0.6]]);
    let x = Point2::new(0.05, 0.1);
    let exact = integrals::integrate::<Wendland4>(&t, x, 0.8).unwrap();
    let fast =
        integrals::integrate_with::<Wendland4>(&t, x, 0.8, integrals::Precision::Fast).unwrap();
    for i in 0..3 {
        assert!((exact.value_weights()[i] - fast.value_weights()[i]).abs() < 1e-12);
        assert!((exact.gradient_weights()[i] - fast.gradient_weights()[i]).norm() * 0.8 < 1e-11);
    }
}
