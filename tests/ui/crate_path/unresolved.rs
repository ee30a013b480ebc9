// The `crate = path` override is what the generated code uses for every runtime item.
integrals::kernel! {
    #[kernel(crate = not_integrals)]
    pub Wendland2 = "(1 - q)^4 (1 + 4q)";
}

fn main() {}
