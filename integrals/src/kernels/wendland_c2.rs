crate::kernel! {
    /// Wendland C2 kernel on the unit support (Wendland 1995; Dehnen & Aly 2012).
    ///
    /// # References
    /// H. Wendland, "Piecewise polynomial, positive definite and compactly supported radial
    /// functions of minimal degree", Adv. Comput. Math. 4 (1995).
    ///
    /// # Example
    /// ```
    /// use integrals::{Kernel, kernels::Wendland2};
    /// assert_eq!(Wendland2::INFO.normalization, "7/π");
    /// ```
    #[kernel(laplacian = Wendland2Laplacian)]
    pub Wendland2 = "(1 - q)^4 (1 + 4q)";
}
