//! `dependent INPUT KERNEL CATEGORY exact|fast value|gradient|full [batch]`: one
//! `integrals bench` line for the cases of `INPUT` (the `eval` format) in `CATEGORY`, timed
//! in a crate built with its own (default) flags. See `Cargo.toml`.

use integrals::kernels::KernelChoice;
use integrals::Precision;
use integrals_cli::report::bench::{format_line, parse_cases, run, Entry};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, kernel, category, precision, entry, rest @ ..] = &args[..] else {
        return Err(
            "usage: dependent INPUT KERNEL CATEGORY exact|fast value|gradient|full [batch]".into(),
        );
    };
    let kernel = KernelChoice::from_name(kernel).map_err(|e| format!("{e:?}"))?;
    let precision = match precision.as_str() {
        "exact" => Precision::Exact,
        "fast" => Precision::Fast,
        p => return Err(format!("unknown precision {p}")),
    };
    let entry = Entry::from_name(entry).ok_or(format!("unknown entry {entry}"))?;
    let batch = rest.first().is_some_and(|b| b == "batch");
    let text = std::fs::read_to_string(input).map_err(|e| format!("{input}: {e}"))?;
    let cases = parse_cases(&text, kernel, Some(category.as_str()))?;
    let t = run(&cases, entry, precision, 21, batch)?;
    println!(
        "built with avx2: {}, fma: {}; lanes on this CPU: {}; batch: {batch}",
        cfg!(target_feature = "avx2"),
        cfg!(target_feature = "fma"),
        integrals::simd_lanes()
    );
    println!("{}", format_line(entry, cases.len(), &t));
    Ok(())
}
