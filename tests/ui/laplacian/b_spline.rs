integrals::kernel! {
    #[kernel(laplacian = CubicLaplacian)]
    pub Cubic = {
        0 .. 1/2 => "(1 - q)^3 - 4(1/2 - q)^3",
        1/2 .. 1 => "(1 - q)^3",
    };
}

fn main() {}
