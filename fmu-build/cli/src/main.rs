//! `slabtrack`: the command-line front end of the slab track model.

mod cosim;

use clap::{Parser, Subcommand};

/// Vehicle – CRTS I slab track – subgrade dynamics under uneven subgrade settlement.
#[derive(Parser)]
#[command(name = "slabtrack", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

/// The subcommands.
#[derive(Subcommand)]
enum Command {
    /// Couple FMUs from an SSP system (.ssd) with a fixed-step co-simulation master
    Cosim(cosim::CosimArgs),
}

fn main() {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Cosim(args)) => std::process::exit(cosim::main(args)),
        None => {}
    }
}
