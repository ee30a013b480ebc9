integrals::kernel! {
    pub Bad = {
        1/4 .. 1 => "(1 - q)^3",
    };
}

fn main() {}
