crate::kernel! {
    /// Quintic B-spline (M6) kernel on the unit support, breakpoints at `q = 1/3` and `2/3`.
    ///
    /// # References
    /// J. P. Morris, P. J. Fox, Y. Zhu, "Modeling low Reynolds number incompressible flows
    /// using SPH", J. Comput. Phys. 136 (1997).
    ///
    /// # Example
    /// ```
    /// use integrals::{Kernel, kernels::Quintic};
    /// assert_eq!(Quintic::INFO.normalization, "15309/(478π)");
    /// ```
    pub Quintic = {
        0 .. 1/3 => "(1 - q)^5 - 6(2/3 - q)^5 + 15(1/3 - q)^5",
        1/3 .. 2/3 => "(1 - q)^5 - 6(2/3 - q)^5",
        2/3 .. 1 => "(1 - q)^5",
    };
}
