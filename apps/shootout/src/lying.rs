//! `shootout lying`: balls lying close in front of the keeper's kicker, for
//! KICK_BALL to clear (`experiment::lying`).

use anyhow::Result;
use clap::Args;
use experiment::{Experiment, LyingBallConfig, wilson_95};

use crate::setup::ModelArgs;

/// Arguments of `shootout lying`.
#[derive(Args, Debug)]
pub struct LyingArgs {
    /// Number of balls.
    #[arg(long, default_value_t = 200)]
    pub count: usize,
    /// Time the keeper has for each ball, s.
    #[arg(long, default_value_t = LyingBallConfig::default().duration_s)]
    pub duration_s: f64,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Runs the command.
pub fn run(a: &LyingArgs) -> Result<()> {
    let exp = Experiment::new(a.model.experiment()?)?;
    let config = LyingBallConfig {
        duration_s: a.duration_s,
        ..LyingBallConfig::default()
    };
    let balls = config.balls(&exp, a.count, a.model.seed)?;
    let records = exp.run_lying_all(&balls, config.duration_s)?;
    let mut times: Vec<f64> = records.iter().filter_map(|r| r.kicked_at_s).collect();
    times.sort_by(f64::total_cmp);
    let kicked = times.len();
    let missed: u32 = records.iter().map(|r| r.missed_kicks).sum();
    let [lo, hi] = wilson_95(kicked, records.len());
    println!(
        "{} balls lying {:?} m in front of the kicker, {} s each",
        records.len(),
        config.distance_m,
        config.duration_s
    );
    println!(
        "kicked {kicked} ({:.1} % [{:.1}, {:.1}]), median after {} s; kicks at no ball: {missed}",
        100.0 * kicked as f64 / records.len().max(1) as f64,
        100.0 * lo,
        100.0 * hi,
        times
            .get(times.len() / 2)
            .map_or_else(|| "-".to_string(), |t| format!("{t:.2}"))
    );
    Ok(())
}
