//! `shootout compare`: keeper designs side by side on the same shots.

use std::path::PathBuf;

use anyhow::{Context, Result};
use behaviour::GoalkeeperConfig;
use clap::Args;
use experiment::{ExperimentConfig, ModelKind, Row, Variant, comparison_variants, run_comparison};
use serde::Serialize;

use crate::setup::{SeriesArgs, ShotSetChoice, progress, shot_set};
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
    /// Camera frame rate of the scout-model designs, Hz (default: the report's 5).
    #[arg(long, value_parser = args::positive)]
    pub rate_hz: Option<f64>,
    /// Extra latency of each frame of the scout-model designs, drawn uniformly
    /// in [0, this] (seeded), s (default 0: a constant 0.1 s).
    #[arg(long, value_parser = args::non_negative)]
    pub latency_jitter_s: Option<f64>,
    /// The scout-model designs' camera noise SD,PER_M (see `shootout shots
    /// --camera-noise`; default 0.02,0.01).
    #[arg(long, value_parser = args::pair)]
    pub camera_noise: Option<[f64; 2]>,
    /// The keepers watch the ball lying at the kick point this long before each
    /// kick, s (0: they start blind at the kick; with --series, before the first
    /// shot of each series only).
    #[arg(long, default_value_t = 1.0, value_parser = args::non_negative)]
    pub pre_kick_s: f64,
    #[command(flatten)]
    pub series: SeriesArgs,
    /// Also run the keeper of this behaviour TOML file (may name a `preset`) on
    /// the Scout model, labelled with the file name; repeatable.
    #[arg(long)]
    pub keeper_config: Vec<PathBuf>,
    /// The scout-model designs' omni camera does not see a ball close in front
    /// of the kicker (`field::BlindSector`'s defaults, on each keeper's kicker side).
    #[arg(long)]
    pub blind_sector: bool,
    /// The scout-model designs have the front camera (see `shootout shots --front-camera`).
    #[arg(long)]
    pub front_camera: bool,
    /// Write the table as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// One JSON entry: the row, with the design's stable key where it has one.
#[derive(Serialize)]
struct Entry<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    key: Option<&'static str>,
    #[serde(flatten)]
    row: &'a Row<String>,
}

/// Runs the command.
pub fn run(a: &CompareArgs) -> Result<()> {
    let shots = shot_set(a.set, a.count, a.seed, a.speed_range, None)?;
    let mut variants = comparison_variants(a.seed);
    for path in &a.keeper_config {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let keeper = GoalkeeperConfig::from_toml_str(&text)
            .with_context(|| format!("bad keeper configuration in {}", path.display()))?;
        variants.push(Variant {
            label: format!("{}", path.display()),
            key: None,
            config: ExperimentConfig {
                seed: a.seed,
                ..ExperimentConfig::scout_model(keeper)
            },
        });
    }
    for v in &mut variants {
        v.config.pre_kick_s = a.pre_kick_s;
    }
    for v in variants
        .iter_mut()
        .filter(|v| v.config.model == ModelKind::Scout)
    {
        if let Some(rate) = a.rate_hz {
            v.config.camera.rate_hz = rate;
        }
        if let Some([sd, per_m]) = a.camera_noise {
            v.config.camera.noise_sd_m = sd;
            v.config.camera.noise_sd_per_m = per_m;
        }
        if let Some(jitter) = a.latency_jitter_s {
            v.config.camera.latency_jitter_s = jitter;
        }
        if a.blind_sector {
            v.config.camera.blind_sector = Some(crate::setup::blind_sector(&v.config.keeper));
        }
        if a.front_camera {
            crate::setup::with_front_camera(&mut v.config);
        }
    }
    let series = a.series.config()?;
    let bar = progress(shots.len() * variants.len(), "compare");
    let rows = run_comparison(&variants, &shots, series.as_ref(), &|| bar.inc(1))?;
    bar.finish_and_clear();
    let width = rows.iter().map(|r| r.label.len()).max().unwrap_or(10);
    println!("{} shots per design", shots.len());
    println!("{}", table::header(&format!("{:width$}", "design")));
    for r in &rows {
        println!("{}", table::line(&format!("{:width$}", r.label), r, None));
    }
    if let Some(path) = &a.json {
        let entries: Vec<Entry<'_>> = variants
            .iter()
            .zip(&rows)
            .map(|(v, row)| Entry { key: v.key, row })
            .collect();
        std::fs::write(path, serde_json::to_string_pretty(&entries)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
