//! `slabtrack`: the command-line front end of the slab track model.

use clap::Parser;

/// Vehicle – CRTS I slab track – subgrade dynamics under uneven subgrade settlement.
#[derive(Parser)]
#[command(name = "slabtrack", version, about)]
struct Cli {}

fn main() {
    let _cli = Cli::parse();
}
