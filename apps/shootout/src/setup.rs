//! Options shared by the simulation commands, turned into an experiment.

use std::path::PathBuf;

use anyhow::{Context, Result};
use behaviour::{GoalkeeperConfig, Preset};
use clap::{Args, ValueEnum};
use experiment::{ExperimentConfig, ModelKind, SeriesConfig};
use indicatif::{ProgressBar, ProgressStyle};
use sim::{ArcStart, GridConfig, KickerBallConfig, MonteCarloConfig, Shot};

use crate::args;

/// Which model moves the keeper and tells it about the ball.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelChoice {
    /// The report's: kinematics only, perfect knowledge, no delay.
    Seed,
    /// The Scout: dynamics, camera rate and latency, body shape, friction.
    Scout,
}

/// Which keeper design.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum KeeperChoice {
    /// The report's keeper (on the seed model: its chapter-6 form).
    Report,
    /// Our design with every improvement.
    Ours,
}

/// Model and keeper options.
#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    /// The model.
    #[arg(long, value_enum, default_value = "scout")]
    pub model: ModelChoice,
    /// The keeper design (the seed model always runs the report's chapter-6 keeper
    /// unless --keeper-config says otherwise).
    #[arg(long, value_enum, default_value = "report")]
    pub keeper: KeeperChoice,
    /// A behaviour TOML file (may name a `preset`) replacing --keeper.
    #[arg(long)]
    pub keeper_config: Option<PathBuf>,
    /// Camera frame rate of the scout model, Hz (the report measured 5).
    #[arg(long, value_parser = args::positive)]
    pub camera_rate: Option<f64>,
    /// The scout model's camera noise SD,PER_M: the standard deviation of a
    /// detection at the robot, m, and its growth per metre of range (the
    /// default 0.02,0.01 is an assumption; another camera's differs).
    #[arg(long, value_parser = args::pair)]
    pub camera_noise: Option<[f64; 2]>,
    /// A TOML file with the scout model's footprint: `vertices_m = [[x, y], ...]`,
    /// convex, counter-clockwise, robot frame (+x driving direction).
    #[arg(long)]
    pub body: Option<PathBuf>,
    /// Radius of the seed model's round keeper, m (default: half the body width).
    #[arg(long, value_parser = args::positive)]
    pub keeper_radius: Option<f64>,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 2003)]
    pub seed: u64,
    /// The keeper watches the ball lying at the kick point this long before each
    /// kick, s (0: it starts blind at the kick).
    #[arg(long, default_value_t = 1.0, value_parser = args::non_negative)]
    pub pre_kick_s: f64,
    /// The scout model's omni camera does not see a ball close in front of the
    /// kicker (`field::BlindSector`'s defaults, on the keeper's kicker side).
    #[arg(long)]
    pub blind_sector: bool,
    /// The scout model's keeper has the report's front camera (the 740K as in
    /// `pinhole::PinholeConfig::philips_740k`, on its kicker side) and BLOCK and
    /// KICK_BALL ask for it.
    #[arg(long)]
    pub front_camera: bool,
}

/// Consecutive-shot options (`compare --series`, `shots --series`).
#[derive(Args, Debug, Clone)]
pub struct SeriesArgs {
    /// Play the shots as consecutive series: one keeper per series, no
    /// restart, each ball kicked --gap-s after the last shot ended.
    #[arg(long)]
    pub series: bool,
    /// Shots per series (with --series).
    #[arg(long, requires = "series", default_value_t = 25)]
    pub series_len: usize,
    /// From one shot's end to the next kick, the next ball in view at its kick
    /// point, s (with --series).
    #[arg(long, requires = "series", default_value_t = 0.5, value_parser = args::non_negative)]
    pub gap_s: f64,
    /// The next ball is rolled back to its kick point off at this speed, m/s,
    /// in view, from where the last shot's ball ended, slowing uniformly to
    /// rest there, before the gap (with --series; default: it appears there at once).
    #[arg(long, requires = "series", value_parser = args::positive)]
    pub ball_return_mps: Option<f64>,
    /// Share of frames showing an orange ghost instead of the ball (with --series).
    #[arg(long, requires = "series", default_value_t = 0.0, value_parser = args::non_negative)]
    pub ghost_rate: f64,
    /// The keeper's body moves on through each gap's start and each kick at
    /// the speeds it had, instead of being stopped there (with --series).
    #[arg(long, requires = "series")]
    pub carry_motion: bool,
}

impl SeriesArgs {
    /// The series these options ask for, if --series.
    ///
    /// # Errors
    /// A bad setting.
    pub fn config(&self) -> Result<Option<SeriesConfig>> {
        // A series option without --series is refused by clap (`requires`).
        if !self.series {
            return Ok(None);
        }
        Ok(Some(
            SeriesConfig {
                shots_per_series: self.series_len,
                gap_s: self.gap_s,
                ghost_rate: self.ghost_rate,
                ball_return_mps: self.ball_return_mps,
                carry_motion: self.carry_motion,
            }
            .validate()?,
        ))
    }
}

impl ModelArgs {
    /// The experiment these options describe.
    pub fn experiment(&self) -> Result<ExperimentConfig> {
        let keeper = match &self.keeper_config {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                GoalkeeperConfig::from_toml_str(&text)
                    .with_context(|| format!("bad keeper configuration in {}", path.display()))?
            }
            None => GoalkeeperConfig::preset(match (self.model, self.keeper) {
                (ModelChoice::Seed, KeeperChoice::Report) => Preset::Chapter6,
                (_, KeeperChoice::Report) => Preset::Report,
                (_, KeeperChoice::Ours) => Preset::Ours,
            }),
        };
        let mut config = match self.model {
            ModelChoice::Seed => ExperimentConfig {
                keeper,
                ..ExperimentConfig::seed_model()
            },
            ModelChoice::Scout => ExperimentConfig::scout_model(keeper),
        };
        if let Some(rate) = self.camera_rate {
            config.camera.rate_hz = rate;
        }
        if let Some([sd, per_m]) = self.camera_noise {
            config.camera.noise_sd_m = sd;
            config.camera.noise_sd_per_m = per_m;
        }
        if self.blind_sector {
            config.camera.blind_sector = Some(blind_sector(&config.keeper));
        }
        if self.front_camera {
            with_front_camera(&mut config);
        }
        config.seed = self.seed;
        config.pre_kick_s = self.pre_kick_s;
        config.seed_keeper_radius_m = self.keeper_radius;
        if let Some(path) = &self.body {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let body: sim::BodyShape =
                toml::from_str(&text).with_context(|| format!("bad body in {}", path.display()))?;
            body.validate()
                .with_context(|| format!("bad body in {}", path.display()))?;
            config.body = Some(body);
        }
        debug_assert_eq!(
            config.model == ModelKind::Seed,
            self.model == ModelChoice::Seed
        );
        Ok(config)
    }
}

/// The default blind sector on `keeper`'s kicker side.
pub fn blind_sector(keeper: &GoalkeeperConfig) -> field::BlindSector {
    field::BlindSector {
        bearing_rad: keeper.kicker.mount_rad(),
        ..field::BlindSector::default()
    }
}

/// Gives the scout model's keeper the front camera, mounted on its kicker side.
pub fn with_front_camera(config: &mut ExperimentConfig) {
    let mut front = sim::FrontCameraConfig::default();
    front.calibration.mounting.yaw_rad = config.keeper.kicker.mount_rad();
    let (s, c) = front.calibration.mounting.yaw_rad.sin_cos();
    let out = front
        .calibration
        .mounting
        .y_m
        .hypot(front.calibration.mounting.x_m);
    front.calibration.mounting.x_m = out * c;
    front.calibration.mounting.y_m = out * s;
    config.camera.front = Some(front);
    config.keeper.tasks.front_camera = true;
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress(total: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} shots, {per_sec}, eta {eta}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Which shots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShotSetChoice {
    /// The report's 625 shots (reconstructed grid).
    #[value(name = "seed-2003")]
    Seed2003,
    /// Seeded Monte Carlo over the attacking area.
    Random,
    /// Slow balls (0.2-1.5 m/s) starting 0.5-0.7 m in front of the keeper's
    /// kicker, where it hides them from the omni camera (`sim::KickerBallConfig`).
    #[value(name = "kicker-balls")]
    KickerBalls,
}

/// Builds a shot set; `keeper` starts each shot as `start` (needed by the
/// kicker balls, which lie in front of its kicker).
pub fn shot_set(
    set: ShotSetChoice,
    count: usize,
    seed: u64,
    speed: Option<[f64; 2]>,
    start: Option<&ArcStart>,
) -> Result<Vec<Shot>> {
    Ok(match set {
        ShotSetChoice::KickerBalls => {
            let start = start.context(
                "--set kicker-balls lies in front of one keeper's kicker: use `shootout shots`",
            )?;
            let mut kb = KickerBallConfig::default();
            if let Some(s) = speed {
                kb.speed_mps = s;
            }
            kb.shots(start, count, seed)?
        }
        ShotSetChoice::Seed2003 => GridConfig::default().shots()?,
        ShotSetChoice::Random => {
            let mut mc = MonteCarloConfig::default();
            if let Some(s) = speed {
                mc.speed_mps = s;
            }
            mc.shots(count, seed)?
        }
    })
}
