//! `shootout sweep`: the report's three chapter-6 tests.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use experiment::{Row, SweepPoint, report_sweep, run_sweep};
use sim::GridConfig;

use crate::setup::{ModelArgs, progress};
use crate::{plot, table};

/// The shot set of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PresetChoice {
    /// The report's 625 shots (reconstructed grid) and 18 configurations.
    #[value(name = "seed-2003")]
    Seed2003,
}

/// Arguments of `shootout sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Shots and configurations.
    #[arg(long, value_enum, default_value = "seed-2003")]
    pub preset: PresetChoice,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Write the rows as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the rows as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Bar charts like the report's Figs. 6.7–6.9 (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: &SweepArgs) -> Result<()> {
    let PresetChoice::Seed2003 = a.preset;
    let base = a.model.experiment()?;
    let shots = GridConfig::default().shots()?;
    let points = report_sweep();
    let bar = progress(shots.len() * points.len(), "sweep");
    let started = std::time::Instant::now();
    let rows = run_sweep(&base, &points, &shots, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    println!(
        "{} configurations x {} shots, model {:?}, {:.2} s ({:.0} shots/s)",
        points.len(),
        shots.len(),
        base.model,
        elapsed,
        (points.len() * shots.len()) as f64 / elapsed
    );
    println!("{}", table::header("test  h[m]  w[m]  r[m]"));
    for r in &rows {
        let p = r.label;
        let label = format!(
            "{:>4}  {:>4.1}  {:>4.1}  {:>4.1}",
            p.test, p.depth_m, p.width_m, p.radius_m
        );
        println!("{}", table::line(&label, r, p.report_rate));
    }
    if let Some(path) = &a.json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &a.csv {
        write_csv(path, &rows).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &a.plot {
        plot::sweep(path, &rows).with_context(|| format!("cannot plot {}", path.display()))?;
        println!("plot: {}", path.display());
    }
    Ok(())
}

fn write_csv(path: &std::path::Path, rows: &[Row<SweepPoint>]) -> Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(table::CSV_HEADER.iter().copied().chain([
        "test",
        "h_m",
        "w_m",
        "r_m",
        "report_rate",
    ]))?;
    for r in rows {
        let p = r.label;
        let mut rec = table::csv_fields(r);
        rec.extend([
            p.test.to_string(),
            p.depth_m.to_string(),
            p.width_m.to_string(),
            p.radius_m.to_string(),
            p.report_rate.map(|x| x.to_string()).unwrap_or_default(),
        ]);
        w.write_record(rec)?;
    }
    w.flush()?;
    Ok(())
}
