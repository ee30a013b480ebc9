integrals::kernel! {
    pub Bad = {
        0 .. 1/0 => "(1 - q)^3",
    };
}

fn main() {}
