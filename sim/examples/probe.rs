use integrals::kernels::Wendland4;
use integrals::{Kernel, Triangle};
use nalgebra::Point2;
fn main() {
    let tri = Triangle::new(
        Point2::new(-1.0, -1.0),
        Point2::new(1.0, -1.0),
        Point2::new(0.0, 0.0),
    );
    let h = 0.5;
    let x = Point2::new(0.1, 0.2);
    let vg = integrals::value_and_gradient::<Wendland4>(&tri, x, h).unwrap();
    let e = 1e-6;
    let fx = (integrals::value::<Wendland4>(&tri, x + nalgebra::Vector2::new(e, 0.0), h).unwrap()
        - integrals::value::<Wendland4>(&tri, x - nalgebra::Vector2::new(e, 0.0), h).unwrap())
        / (2.0 * e);
    let fy = (integrals::value::<Wendland4>(&tri, x + nalgebra::Vector2::new(0.0, e), h).unwrap()
        - integrals::value::<Wendland4>(&tri, x - nalgebra::Vector2::new(0.0, e), h).unwrap())
        / (2.0 * e);
    println!("M0 {} G0 {:?} fd ({fx}, {fy})", vg.value, vg.gradient);
    let q = 0.3;
    println!(
        "dw {} fd {}",
        Wendland4::dw(q),
        (Wendland4::w(q + 1e-6) - Wendland4::w(q - 1e-6)) / 2e-6
    );
    println!(
        "w(0) {} C {}",
        Wendland4::w(0.0),
        Wendland4::INFO.normalization_f64
    );
}
