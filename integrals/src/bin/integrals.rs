//! The `integrals` command-line tool.

use clap::{Parser, Subcommand};
use integrals::kernels::BuiltIn;
use std::fs::File;
use std::io::{self, BufReader, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "integrals",
    version,
    about = "Exact boundary integrals of 2D SPH kernels over triangles"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in kernels with their exact normalisation constants.
    Kernels {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Evaluate JSON lines: one `{"id", "x", "h", "tri"}` object per line in, one
    /// `{"id", "V", "G", "M0", "G0"}` (or `{"id", "error"}`) line per input line out.
    ///
    /// A line's own "kernel" field overrides --kernel; unknown fields are ignored. Empty lines
    /// are errors (nothing is dropped: output line N answers input line N). Exit status: 0 if
    /// every line was evaluated, 1 if any line failed, 2 for usage or I/O errors.
    Eval {
        /// Kernel for lines without a "kernel" field (wendland2, wendland4, wendland6, cubic,
        /// quintic, poly6).
        #[arg(long, value_parser = parse_kernel)]
        kernel: BuiltIn,
        /// Read from this file instead of standard input ("-" is standard input).
        #[arg(long)]
        input: Option<PathBuf>,
        /// Write to this file instead of standard output ("-" is standard output).
        #[arg(long)]
        output: Option<PathBuf>,
    },
}

fn parse_kernel(name: &str) -> Result<BuiltIn, String> {
    BuiltIn::from_name(name).ok_or_else(|| {
        format!(
            "unknown kernel \"{name}\" (the built-in kernels are {})",
            BuiltIn::names()
        )
    })
}

fn is_stdio(p: &Option<PathBuf>) -> bool {
    match p {
        None => true,
        Some(p) => p.as_os_str() == "-",
    }
}

fn eval(
    kernel: BuiltIn,
    input: &Option<PathBuf>,
    output: &Option<PathBuf>,
) -> io::Result<integrals::jsonl::Summary> {
    let reader: Box<dyn io::BufRead> = if is_stdio(input) {
        Box::new(io::stdin().lock())
    } else {
        let path = input.as_ref().expect("checked");
        let f = File::open(path)
            .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
        Box::new(BufReader::new(f))
    };
    // Standard output is line-buffered (answers stream as lines arrive); a file is buffered.
    let writer: Box<dyn Write> = if is_stdio(output) {
        Box::new(io::stdout().lock())
    } else {
        let path = output.as_ref().expect("checked");
        let f = File::create(path)
            .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
        Box::new(BufWriter::new(f))
    };
    integrals::jsonl::run(reader, writer, kernel)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Kernels { json } => {
            if json {
                println!("{}", integrals::catalog::kernels_json());
            } else {
                print!("{}", integrals::catalog::kernels_table());
            }
            ExitCode::SUCCESS
        }
        Command::Eval {
            kernel,
            input,
            output,
        } => match eval(kernel, &input, &output) {
            Ok(summary) if summary.success() => ExitCode::SUCCESS,
            Ok(summary) => {
                eprintln!(
                    "integrals eval: {} of {} lines failed",
                    summary.failures, summary.lines
                );
                ExitCode::from(1)
            }
            Err(e) => {
                eprintln!("integrals eval: {e}");
                ExitCode::from(2)
            }
        },
    }
}
