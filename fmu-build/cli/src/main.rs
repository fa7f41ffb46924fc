//! `slabtrack`: the command-line front end of the slab track model.

mod fmu;

use clap::{Parser, Subcommand};

/// Vehicle – CRTS I slab track – subgrade dynamics under uneven subgrade settlement.
#[derive(Parser)]
#[command(name = "slabtrack", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Package the FMUs (after `cargo build --release --workspace`).
    Fmu(fmu::FmuArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Fmu(args)) => fmu::run(args),
        None => Ok(()),
    };
    if let Err(e) = result {
        eprintln!("slabtrack: {e}");
        std::process::exit(1);
    }
}
