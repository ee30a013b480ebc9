integrals::kernel! {
    pub Bad = {
        0 .. 0.5 => "(1 - q)^3 - 4(1/2 - q)^3",
        0.5 .. 1 => "(1 - q)^3",
    };
}

fn main() {}
