//! The `integrals` command-line tool.

use clap::{Parser, Subcommand};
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
    }
}
