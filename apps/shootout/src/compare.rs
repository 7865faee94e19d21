//! `shootout compare`: keeper designs side by side on the same shots.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use experiment::{comparison_variants, run_comparison};

use crate::setup::{ShotSetChoice, progress, shot_set};
use crate::{args, table};

/// Arguments of `shootout compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Which shots.
    #[arg(long, value_enum, default_value = "seed-2003")]
    pub set: ShotSetChoice,
    /// Number of random shots (with --set random).
    #[arg(long, default_value_t = 2000)]
    pub count: usize,
    /// Speed range LOW,HIGH of random shots, m/s.
    #[arg(long, value_parser = args::pair)]
    pub speed_range: Option<[f64; 2]>,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 2003)]
    pub seed: u64,
    /// Write the table as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: &CompareArgs) -> Result<()> {
    let shots = shot_set(a.set, a.count, a.seed, a.speed_range)?;
    let variants = comparison_variants(a.seed);
    let bar = progress(shots.len() * variants.len(), "compare");
    let rows = run_comparison(&variants, &shots, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let width = rows.iter().map(|r| r.label.len()).max().unwrap_or(10);
    println!("{} shots per design", shots.len());
    println!("{}", table::header(&format!("{:width$}", "design")));
    for r in &rows {
        println!("{}", table::line(&format!("{:width$}", r.label), r, None));
    }
    if let Some(path) = &a.json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
