// Every error of a declaration is reported, each on its own piece.
integrals::kernel! {
    pub Bad = {
        0 .. 1/2 => "(1 - q)^3 - 4(1/2 - q)^3 / q",
        1/2 .. 1 => "exp(-q)",
    };
}

fn main() {}
