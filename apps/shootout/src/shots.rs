//! `shootout shots`: one configuration over a shot set, shot by shot.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use experiment::{Experiment, Row, ShotRecord, Summary};

use crate::setup::{ModelArgs, ShotSetChoice, progress, shot_set};
use crate::{args, plot, table};

/// Arguments of `shootout shots`.
#[derive(Args, Debug)]
pub struct ShotsArgs {
    /// Which shots.
    #[arg(long, value_enum, default_value = "seed-2003")]
    pub set: ShotSetChoice,
    /// Number of random shots (with --set random).
    #[arg(long, default_value_t = 1000)]
    pub count: usize,
    /// Speed range LOW,HIGH of random shots, m/s (2,4 like the report; 2,10 for today's kicks).
    #[arg(long, value_parser = args::pair)]
    pub speed_range: Option<[f64; 2]>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Per-shot CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Picture of the field with every shot coloured by outcome (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: &ShotsArgs) -> Result<()> {
    let exp = Experiment::new(a.model.experiment()?)?;
    let shots = shot_set(a.set, a.count, a.model.seed, a.speed_range)?;
    let bar = progress(shots.len(), "shots");
    let started = std::time::Instant::now();
    let records = exp.run_all(&shots, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let row = Row {
        label: (),
        summary: Summary::of(&records),
        knowledge_s: exp.knowledge_s(),
    };
    println!(
        "{} shots, model {:?}, {:.2} s ({:.0} shots/s)",
        shots.len(),
        exp.config().model,
        elapsed,
        shots.len() as f64 / elapsed
    );
    println!("{}", table::header("set"));
    println!("{}", table::line("   ", &row, None));
    println!(
        "sensing: the keeper can know a shot {:.2} s after the kick at the earliest",
        exp.knowledge_s()
    );
    if let Some(path) = &a.csv {
        write_csv(path, &records).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &a.plot {
        plot::shots(path, &records, &exp.config().keeper.field)
            .with_context(|| format!("cannot plot {}", path.display()))?;
        println!("plot: {}", path.display());
    }
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4}")).unwrap_or_default()
}

fn verdict(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "save",
        Some(false) => "goal",
        None => "no-threat",
    }
}

fn write_csv(path: &Path, records: &[ShotRecord]) -> Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record([
        "shot",
        "start_x",
        "start_y",
        "aim_x",
        "speed",
        "outcome",
        "time",
        "contact_x",
        "contact_y",
        "crossing_x",
        "oracle_body",
        "oracle_sensor",
        "oracle_drive",
    ])?;
    for (i, r) in records.iter().enumerate() {
        let outcome = serde_json::to_value(r.result.outcome)?
            .as_str()
            .unwrap_or("?")
            .to_string();
        w.write_record([
            i.to_string(),
            format!("{:.4}", r.shot.start.x),
            format!("{:.4}", r.shot.start.y),
            format!("{:.4}", r.shot.aim_x_m),
            format!("{:.4}", r.shot.speed_mps),
            outcome,
            format!("{:.3}", r.result.time_s),
            opt(r.result.contact.map(|c| c.x)),
            opt(r.result.contact.map(|c| c.y)),
            opt(r.result.crossing_x_m),
            verdict(r.oracle_body).to_string(),
            verdict(r.oracle_sensor).to_string(),
            verdict(r.oracle_drive).to_string(),
        ])?;
    }
    w.flush()?;
    Ok(())
}
