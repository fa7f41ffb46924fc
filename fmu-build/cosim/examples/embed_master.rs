//! The co-simulation master embedded in a Rust program: loads an SSP system, runs it with the
//! settings its annotation gives, and records every row with a recorder of its own (a CSV
//! file) while keeping the peak wheel–rail force.
//!
//! ```text
//! cargo run --release -p slabtrack-cosim --example embed_master -- [SYSTEM.ssd] [STOP_S] [OUT.csv]
//! ```
//!
//! Defaults: `examples/default.ssd` (package the FMUs first: `slabtrack fmu build`), the system's
//! stop time, no CSV. With the same system, step, algorithm and extrapolation the rows are those
//! of `slabtrack cosim`, number for number (tests/python/test_examples.py checks it).

use std::error::Error;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use slabtrack_cosim::{
    Algorithm, Extrapolation, Master, RecordError, Recorder, Settings, SystemStructure,
};

/// A recorder of this program's own: the rows to a CSV file (if one was asked for) and the
/// largest value of the wheel–rail force columns.
struct CsvAndPeak {
    csv: Option<BufWriter<File>>,
    force_columns: Vec<usize>,
    peak_force: f64,
    rows: usize,
}

impl Recorder for CsvAndPeak {
    fn record(&mut self, row: &[f64]) -> Result<(), RecordError> {
        if let Some(csv) = &mut self.csv {
            for (i, v) in row.iter().enumerate() {
                // `{}` writes the shortest text that parses back to the same f64.
                write!(csv, "{}{v}", if i == 0 { "" } else { "," })?;
            }
            writeln!(csv)?;
        }
        for &c in &self.force_columns {
            self.peak_force = self.peak_force.max(row[c]);
        }
        self.rows += 1;
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let system_path = args.next().map_or_else(
        || {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../examples/default.ssd"
            ))
        },
        PathBuf::from,
    );
    let system = SystemStructure::load(&system_path)?;
    let stop = match args.next() {
        Some(s) => s.parse()?,
        None => system
            .stop_time
            .ok_or("the system file gives no stop time")?,
    };
    let algorithm = match system.algorithm.as_deref() {
        Some(name) => Algorithm::parse(name).ok_or("unknown algorithm in the annotation")?,
        None => Algorithm::GaussSeidel,
    };
    let start = system.start_time.unwrap_or(0.0);
    let step = system.step.unwrap_or(1e-4);

    let mut settings = Settings::new(start, stop, step, algorithm);
    settings.extrapolation = match system.extrapolation.as_deref() {
        Some(name) => {
            Extrapolation::parse(name).ok_or("unknown extrapolation in the annotation")?
        }
        None => Extrapolation::None,
    };
    let mut master = Master::build(&system, settings)?;
    let mut csv = args
        .next()
        .map(File::create)
        .transpose()?
        .map(BufWriter::new);
    if let Some(csv) = &mut csv {
        writeln!(csv, "{}", master.columns().join(","))?;
    }
    let force_columns = master
        .columns()
        .iter()
        .enumerate()
        .filter(|(_, name)| name.starts_with("wheel[") && name.ends_with("].F"))
        .map(|(i, _)| i)
        .collect();
    let mut recorder = CsvAndPeak {
        csv,
        force_columns,
        peak_force: f64::NEG_INFINITY,
        rows: 0,
    };
    let info = master.run(&mut recorder)?;
    if let Some(csv) = &mut recorder.csv {
        csv.flush()?;
    }
    println!(
        "{} steps of {step} s ({}, order {}), {} rows; peak wheel force {:?} N",
        info.steps,
        algorithm.as_str(),
        info.order.join(" -> "),
        recorder.rows,
        recorder.peak_force
    );
    Ok(())
}
