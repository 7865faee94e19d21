//! `shootout`: control-law trajectories, shot simulations and parameter sweeps for
//! the SocRob goalkeeper. Every command is a thin layer over the library crates.

mod args;
mod plot;
mod trajectory;

use std::process::ExitCode;

use clap::{Parser, Subcommand, error::ErrorKind};

#[derive(Parser)]
#[command(
    name = "shootout",
    version,
    about = "Goalkeeper trajectories, shot simulations and sweeps"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one control law in closed loop (goal frame, metres, radians) and report
    /// its settling time; optionally write a CSV and a plot (the report's Figs. 4.6/4.15).
    Trajectory(trajectory::TrajectoryArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            // One line: clap's first line, without the usage block.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            eprintln!("shootout: {}", first.trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Trajectory(a) => trajectory::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("shootout: {e:#}");
            ExitCode::from(1)
        }
    }
}
