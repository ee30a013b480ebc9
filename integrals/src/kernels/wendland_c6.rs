crate::kernel! {
    /// Wendland C6 kernel on the unit support.
    ///
    /// # References
    /// H. Wendland (1995); W. Dehnen, H. Aly (2012).
    ///
    /// # Example
    /// ```
    /// use integrals::{Kernel, kernels::Wendland6};
    /// assert_eq!(Wendland6::INFO.normalization, "78/(7π)");
    /// ```
    #[kernel(laplacian = Wendland6Laplacian)]
    pub Wendland6 = "(1 - q)^8 (1 + 8q + 25q^2 + 32q^3)";
}
