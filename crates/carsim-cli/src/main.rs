//! The `carsim` command: a thin layer that parses flags, calls the carsim crates and prints.

mod car_report;

use std::path::PathBuf;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// carsim: a 3D driving simulator with real car physics.
#[derive(Debug, Parser)]
#[command(version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the car's specification and a dyno report simulated on flat ground.
    Car {
        /// A car parameter file (TOML); the bundled Boxster S when omitted.
        #[arg(long, value_name = "FILE")]
        params: Option<PathBuf>,
        /// Print JSON instead of tables.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Car { params, json }) => car_report::run(params.as_deref(), json),
        // Until the race lands, the default job is the car's dyno report.
        None => car_report::run(None, false),
    }
}
