integrals::kernel! {
    pub Bad = {
        0 .. 2/3 => "(1 - q)^3",
        1/2 .. 1 => "(1 - q)^3",
    };
}

fn main() {}
