// The piecewise form (cubic B-spline, breakpoint at 1/2), several declarations in one call,
// a private kernel, a `name` override and a `crate = path` override.
use integrals::Kernel;

integrals::kernel! {
    /// Cubic B-spline.
    pub MyCubic = {
        0 .. 1/2 => "(1 - q)^3 - 4(1/2 - q)^3",
        1/2 .. 1 => "(1 - q)^3",
    };

    /// Poly6, with a trailing comma after the last piece omitted.
    #[kernel(name = "my-poly6", crate = ::integrals)]
    Poly6 = { 0 .. 1 => "(1 - q^2)^3" };
}

fn main() {
    assert_eq!(MyCubic::INFO.normalization, "80/(7π)");
    assert_eq!(MyCubic::BREAKPOINTS, &[0.5, 1.0]);
    assert_eq!(Poly6::INFO.name, "my-poly6");
    assert_eq!(Poly6::INFO.normalization, "4/π");
}
