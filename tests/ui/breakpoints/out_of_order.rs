integrals::kernel! {
    pub Bad = {
        0 .. 1/2 => "(1 - q)^3",
        1/2 .. 1/3 => "(1 - q)^3",
        1/3 .. 1 => "(1 - q)^3",
    };
}

fn main() {}
