//! `shootout`: control-law trajectories, shot simulations and parameter sweeps for
//! the SocRob goalkeeper. Every command is a thin layer over the library crates.

mod against_single;
mod args;
mod compare;
mod gap_bounds;
mod kick_point;
mod lying;
mod plot;
mod setup;
mod shots;
mod sweep;
mod table;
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
    /// Run the report's three chapter-6 tests (18 configurations x 625 shots) with the
    /// oracle bounds beside every save rate; bar charts like Figs. 6.7-6.9.
    Sweep(sweep::SweepArgs),
    /// Run one configuration over a shot set; per-shot CSV and a picture of every shot.
    Shots(shots::ShotsArgs),
    /// Put keeper designs side by side on the same shots: the report's keeper on both
    /// models, ours, and ours with each improvement on and off.
    Compare(compare::CompareArgs),
    /// Balls lying close in front of the keeper's kicker (where it hides them from
    /// the omni camera): how many KICK_BALL clears.
    Lying(lying::LyingArgs),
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
            // One line: clap's first paragraph (with the list of missing
            // arguments, if any), without the usage block.
            let text = e.render().to_string();
            let first: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let line = first.join(" ");
            let line = line.trim_start_matches("error: ");
            let line = if line.is_empty() {
                "invalid arguments"
            } else {
                line
            };
            eprintln!("shootout: {line}");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Trajectory(a) => trajectory::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Shots(a) => shots::run(&a),
        Command::Compare(a) => compare::run(&a),
        Command::Lying(a) => lying::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("shootout: {e:#}");
            ExitCode::from(1)
        }
    }
}
