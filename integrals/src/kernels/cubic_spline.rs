crate::kernel! {
    /// Cubic B-spline (M4) kernel on the unit support, breakpoint at `q = 1/2`.
    ///
    /// # References
    /// J. J. Monaghan, J. C. Lattanzio, "A refined particle method for astrophysical problems",
    /// A&A 149 (1985).
    ///
    /// # Example
    /// ```
    /// use integrals::{Kernel, kernels::Cubic};
    /// assert_eq!(Cubic::INFO.normalization, "80/(7π)");
    /// ```
    pub Cubic = {
        0 .. 1/2 => "(1 - q)^3 - 4(1/2 - q)^3",
        1/2 .. 1 => "(1 - q)^3",
    };
}
