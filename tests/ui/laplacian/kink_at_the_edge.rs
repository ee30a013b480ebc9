integrals::kernel! {
    #[kernel(laplacian = BumpLaplacian)]
    pub Bump = "1 - q^2";
}

fn main() {}
