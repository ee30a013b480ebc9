// Continuous and zero at q = 1, but ∫₀¹ k q dq < 0: there is no positive normalisation.
integrals::kernel! {
    pub Bad = "-(1 - q)^2";
}

fn main() {}
