//! Configuration: built-in defaults, then a TOML file, then command-line
//! overrides (`--set key.path=value` and the named flags). A bad value stops
//! start-up with a message naming it.

use std::path::{Path, PathBuf};

use behaviour::GoalkeeperConfig;
pub use cycle::PoseSourceKind;
use field::{Pose2, World};
use scout::ScoutConfig;
use serde::{Deserialize, Serialize};
use sim::{GridConfig, MonteCarloConfig};
use simrobot::SimRobotConfig;

/// Which hardware the keeper runs on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BackendKind {
    /// The simulated robot playing a series of shots.
    #[default]
    Sim,
    /// A Nomadic Scout on a serial port.
    Scout,
}

/// The most random shots a game plays (a million: 32 MB of shots, hours of play).
pub const MAX_SHOTS: usize = 1_000_000;

/// Which shots the simulated game plays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShotSet {
    /// The report's grid (625 shots by default).
    #[default]
    Grid,
    /// Seeded Monte Carlo shots.
    Random,
}

/// The simulated game's shots.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShotsConfig {
    /// Grid or random. Default: `grid`.
    pub set: ShotSet,
    /// Play only the first `limit` shots of the set (all when absent). Default: none.
    pub limit: Option<usize>,
    /// Number of random shots. Default: 0.
    pub count: usize,
    /// Seed of the random shots. Default: 0.
    pub seed: u64,
    /// The grid.
    pub grid: GridConfig,
    /// The random shots' ranges.
    pub monte_carlo: MonteCarloConfig,
}

impl ShotsConfig {
    /// The shots.
    ///
    /// # Errors
    /// The simulator's message naming the bad setting.
    pub fn shots(&self) -> Result<Vec<sim::Shot>, sim::SimError> {
        let mut shots = match self.set {
            ShotSet::Grid => self.grid.shots()?,
            ShotSet::Random => self.monte_carlo.shots(self.count, self.seed)?,
        };
        if let Some(n) = self.limit {
            shots.truncate(n);
        }
        Ok(shots)
    }
}

/// How the simulated robot's vision works.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SimVisionKind {
    /// Direct noisy ball measurements and the stand-in localization (fast).
    #[default]
    Measured,
    /// Omni frames rendered from the true scene, processed by the real vision:
    /// ball blob detection and goal-post self-localization (`omnipercept`).
    Rendered,
}

/// How the team blackboard reaches the teammates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransportKind {
    /// Teammates in this process only (simulation needs no network).
    #[default]
    InProcess,
    /// The team network: zenoh peer mode (`teamnet`; goalkeeper feature `team-zenoh`).
    Zenoh,
}

/// The team blackboard (`[team]`, docs/team.md). The key is never a setting:
/// it is read from `key_file`, else from the environment variable `key_env`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeamConfig {
    /// In-process or zenoh. Default: `in_process`.
    pub transport: TransportKind,
    /// The team's name: first chunk of its key expressions. Default: `socrob`.
    pub name: String,
    /// Endpoints to connect to, e.g. `tcp/192.168.1.12:7447`. Default: `[]`.
    pub connect: Vec<String>,
    /// Endpoints to listen on, e.g. `tcp/0.0.0.0:7447`. Default: `[]`.
    pub listen: Vec<String>,
    /// Find teammates by UDP multicast as well. Default: false.
    pub multicast_scouting: bool,
    /// A teammate's entry older than this is ignored, ms. Default: 500.
    pub stale_ms: u64,
    /// File holding the team key. Default: none.
    pub key_file: Option<PathBuf>,
    /// Environment variable holding the team key (when no `key_file`). Default: `SOCROB_TEAM_KEY`.
    pub key_env: String,
}

impl Default for TeamConfig {
    fn default() -> Self {
        Self {
            transport: TransportKind::InProcess,
            name: "socrob".into(),
            connect: Vec::new(),
            listen: Vec::new(),
            multicast_scouting: false,
            stale_ms: 500,
            key_file: None,
            key_env: "SOCROB_TEAM_KEY".into(),
        }
    }
}

impl TeamConfig {
    /// The transport settings for robot `robot`.
    #[must_use]
    pub fn settings(&self, robot: u8) -> teamnet::TeamSettings {
        teamnet::TeamSettings {
            team: self.name.clone(),
            robot,
            connect: self.connect.clone(),
            listen: self.listen.clone(),
            multicast_scouting: self.multicast_scouting,
            stale: std::time::Duration::from_millis(self.stale_ms),
        }
    }
}

/// What the keeper does when its referee fails (`[referee]`; the connection
/// itself is `[refbox]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RefereeConfig {
    /// `stop`: hold still once the link has been lost for `loss_grace_s`, and
    /// play again only on the next START; `play_on`: keep playing. Default: `stop`.
    pub on_loss: crate::safe_start::OnLoss,
    /// How long a lost link is tolerated before the keeper stops, s (a RefBox
    /// restarting, a Wi-Fi hiccup), in [0, 10]. Default: 1.
    pub loss_grace_s: f64,
}

impl Default for RefereeConfig {
    fn default() -> Self {
        Self {
            on_loss: crate::safe_start::OnLoss::Stop,
            loss_grace_s: 1.0,
        }
    }
}

impl RefereeConfig {
    /// The safe start's rule (the grace checked by [`Config::validate`]).
    #[must_use]
    pub fn policy(&self) -> crate::safe_start::LossPolicy {
        crate::safe_start::LossPolicy {
            on_loss: self.on_loss,
            grace: std::time::Duration::try_from_secs_f64(self.loss_grace_s).unwrap_or_default(),
        }
    }
}

/// Where the robot stands at start-up, world frame (the operator's word).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// x, m. Required.
    pub x_m: f64,
    /// y, m. Required.
    pub y_m: f64,
    /// Heading, rad. Required.
    pub heading_rad: f64,
}

impl StartPose {
    /// As a pose.
    #[must_use]
    pub fn pose(&self) -> Pose2<World> {
        Pose2::from_xy_heading(self.x_m, self.y_m, self.heading_rad)
    }
}

/// Everything but the keeper's behaviour (which has its own `[keeper]` table,
/// parsed by `behaviour::GoalkeeperConfig::from_toml_str`, `preset` included).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// Hardware backend. Default: `sim`.
    pub backend: BackendKind,
    /// Serial device of the Scout. Default: `"/dev/ttyS0"`.
    pub port: String,
    /// Motors stop when no valid command reached the base for this long, ms. Default: 200.
    pub watchdog_ms: u64,
    /// The loop gives up waiting for one frame after this long, ms. Default: 100.
    pub frame_timeout_ms: u64,
    /// Pose source. Default: `odometry`.
    pub pose_source: PoseSourceKind,
    /// Convert each frame with the pose at its capture time from the odometry
    /// history (false: with the pose at delivery, the old shortcut; for measuring). Default: true.
    pub pose_history: bool,
    /// Interpolate that pose with the wheel speeds measured with each reading
    /// (false: linearly between the poses, 5 points of saves lost at 5 Hz). Default: true.
    pub pose_rates: bool,
    /// Where the robot stands at start-up; without it (and without a
    /// self-localization fix) the keeper holds still. Default: none.
    pub start_pose: Option<StartPose>,
    /// The kicker (`[kicker]`: which one, its pulse, the GPIO valve's line).
    pub kicker: crate::kicker::KickerConfig,
    /// The floor mouse (`[mouse]`: which one, its CPI and mounting, Halt's thresholds).
    pub mouse: crate::mouse::MouseSettings,
    /// This robot on the team blackboard. Default: 1.
    pub robot_id: u8,
    /// Stop after this many control cycles (none: run until the game ends or Ctrl-C).
    /// Default: none.
    pub max_cycles: Option<u64>,
    /// Stop after this long on the backend's clock, s. Default: none.
    pub max_time_s: Option<f64>,
    /// Record every cycle to this file. Default: none.
    pub record: Option<PathBuf>,
    /// Send each cycle's telemetry to a viewer at this UDP address (`viewer --live`).
    /// Default: none.
    pub view: Option<std::net::SocketAddr>,
    /// Frame rate of the blind stand-in vision when no camera is given, Hz. Default: 30.0.
    pub scout_frame_rate_hz: f64,
    /// The omni camera on the real robot: `v4l:/dev/video0` (a V4L2 device;
    /// needs the `v4l2` build feature) or `frames:DIR` (a recorded or rendered
    /// set played at its pace); none: blind (no ball, no fix). Default: none.
    pub camera: Option<String>,
    /// The omni camera's whole calibration (`calibrate --out`: geometry and an
    /// optional `[colours]` table; a set's `calibration.toml` is one too).
    /// Needed for a `v4l:` camera; for a `frames:` set it replaces the set's
    /// own (as `replay --calibration`). Without `[colours]`: the default
    /// colour thresholds (`v4l:`) or the set's (`frames:`). Default: none.
    pub camera_calibration: Option<PathBuf>,
    /// The front camera on the real robot (the kicker's side, report §4.3.3):
    /// `v4l:/dev/video1` (a V4L2 device; needs the `v4l2` build feature) or
    /// `frames:DIR` (a set of front frames, `manifest.csv` and PNGs, with an
    /// optional `front.toml` calibration, played at its pace); it serves
    /// `VisionMode::Front` (`keeper.tasks.front_camera`). None: no front
    /// camera, the omni camera serves that mode. Default: none.
    pub front_camera: Option<String>,
    /// The front camera's calibration (a `pinhole::PinholeConfig` TOML file:
    /// image size, focal lengths, centre, `k1`, `[mounting]`); for a
    /// `frames:` set it replaces the set's own `front.toml`. None: the
    /// report's Philips 740K as mounted in `pinhole::PinholeConfig::philips_740k`.
    /// Default: none.
    pub front_camera_calibration: Option<PathBuf>,
    /// Exposure, gain and white balance of a `v4l:` camera, and the optional
    /// servo holding the field lines or the robot's marking at a level
    /// (`[camera_settings]`, `[camera_settings.servo]`; docs/vision.md
    /// "Calibrating at a venue"); empty: the device's own settings.
    pub camera_settings: v4l2camera::CameraSettings,
    /// The referee box; none: play starts at once. Default: none.
    pub refbox: Option<refbox::RefboxConfig>,
    /// What the keeper does when the referee box's link is lost.
    pub referee: RefereeConfig,
    /// The simulated robot's vision. Default: `measured`.
    pub sim_vision: SimVisionKind,
    /// The simulated robot.
    pub sim: SimRobotConfig,
    /// The simulated game's shots. Default: its type's, except `count = 1000`, `seed = 2003`.
    pub shots: ShotsConfig,
    /// The Scout and its link.
    pub scout: ScoutConfig,
    /// The team blackboard.
    pub team: TeamConfig,
    /// A simulated defender on the same team (simulated backend; none by default). Default: none.
    pub defender: Option<defender::DefenderConfig>,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            backend: BackendKind::Sim,
            port: "/dev/ttyS0".into(),
            watchdog_ms: 200,
            frame_timeout_ms: 100,
            pose_source: PoseSourceKind::Odometry,
            pose_history: true,
            pose_rates: true,
            start_pose: None,
            kicker: crate::kicker::KickerConfig::default(),
            mouse: crate::mouse::MouseSettings::default(),
            robot_id: 1,
            max_cycles: None,
            max_time_s: None,
            record: None,
            view: None,
            scout_frame_rate_hz: 30.0,
            camera: None,
            camera_calibration: None,
            front_camera: None,
            front_camera_calibration: None,
            camera_settings: v4l2camera::CameraSettings::default(),
            refbox: None,
            referee: RefereeConfig::default(),
            sim_vision: SimVisionKind::Measured,
            sim: SimRobotConfig::default(),
            shots: ShotsConfig {
                count: 1000,
                seed: 2003,
                ..ShotsConfig::default()
            },
            scout: ScoutConfig::default(),
            team: TeamConfig::default(),
            defender: None,
        }
    }
}

/// Which camera the real robot uses.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CameraSpec {
    /// A V4L2 device.
    V4l2(PathBuf),
    /// A set of frames played at its pace.
    Frames(PathBuf),
}

impl CameraSpec {
    /// Parses `v4l:PATH` or `frames:DIR` (the `camera` setting).
    ///
    /// # Errors
    /// Any other text.
    pub fn parse(s: &str) -> Result<Self, ConfigError> {
        Self::parse_setting("camera", s)
    }

    /// Parses `v4l:PATH` or `frames:DIR` given as setting `name`.
    ///
    /// # Errors
    /// Any other text, named `name`.
    pub fn parse_setting(name: &str, s: &str) -> Result<Self, ConfigError> {
        match s.split_once(':') {
            Some(("v4l", p)) if !p.is_empty() => Ok(Self::V4l2(p.into())),
            Some(("frames", p)) if !p.is_empty() => Ok(Self::Frames(p.into())),
            _ => Err(invalid(name, s, "must be v4l:DEVICE or frames:DIR")),
        }
    }
}

/// The whole configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Robot, backends, safety, recording.
    pub robot: RobotConfig,
    /// The keeper's behaviour.
    pub keeper: GoalkeeperConfig,
}

/// A configuration that cannot be used; the message names the value.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// Which file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The TOML does not parse or has an unknown or mistyped key.
    #[error("{context}: {message}")]
    Parse {
        /// File or override.
        context: String,
        /// The parser's message (names the key).
        message: String,
    },
    /// A `--set` override is not `key.path=value`.
    #[error("override `{0}` is not of the form key.path=value")]
    Override(String),
    /// A number out of its bound, named by a crate that does not know the
    /// table it sits in: `prefix` is that table (`keeper.arc.`, `sim.`).
    #[error("{prefix}{bound}")]
    Bound {
        /// Dotted path of the table, with its final dot.
        prefix: String,
        /// The crate's error (the key within the table, value, range).
        bound: bounds::BoundError,
    },
    /// A value is out of range.
    #[error("{name} = {value}: {reason}")]
    Invalid {
        /// Dotted name.
        name: String,
        /// The value.
        value: String,
        /// What is wrong.
        reason: String,
    },
}

pub(crate) fn invalid(name: &str, value: impl ToString, reason: impl ToString) -> ConfigError {
    ConfigError::Invalid {
        name: name.into(),
        value: value.to_string(),
        reason: reason.to_string(),
    }
}

/// A bound error of a crate, under `prefix` (its table, with the final dot).
fn bound_in(prefix: &str, bound: bounds::BoundError) -> ConfigError {
    ConfigError::Bound {
        prefix: prefix.into(),
        bound,
    }
}

/// A simulator error of the table at `prefix` (`sim.`, `defender.`).
fn sim_in(prefix: &str, e: sim::SimError) -> ConfigError {
    match e {
        sim::SimError::Bound(b) => bound_in(prefix, b),
        sim::SimError::Config { name, reason } => invalid(&format!("{prefix}{name}"), "", reason),
    }
}

/// The keeper's error, its key under `keeper.`.
fn keeper_error(e: behaviour::BehaviourError) -> ConfigError {
    match e.bound() {
        Some((table, b)) => bound_in(&format!("keeper.{table}"), b),
        // A parse error's path (serde's `in `tasks.block``) is the keeper's:
        // said in full.
        None => ConfigError::Parse {
            context: "[keeper]".into(),
            message: e.to_string().replace("\nin `", "\nin `keeper."),
        },
    }
}

/// The leaves of `table` as (dotted key, value), under `prefix`.
fn leaves(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => leaves(&key, t, out),
            v => out.push((key, v.clone())),
        }
    }
}

/// Sets `path` (dotted) in `table` to `value` (TOML syntax; bare words are strings).
fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), ConfigError> {
    let (key, raw) = assignment
        .split_once('=')
        .ok_or_else(|| ConfigError::Override(assignment.into()))?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(ConfigError::Override(assignment.into()));
    }
    let raw = raw.trim();
    let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.into()));
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts
        .pop()
        .ok_or_else(|| ConfigError::Override(assignment.into()))?;
    let mut t = table;
    for p in parts {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| ConfigError::Parse {
            context: format!("override `{assignment}`"),
            message: format!("`{p}` is not a table"),
        })?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

impl Config {
    /// Every setting as (dotted key, value), the keeper's under `keeper.`:
    /// what `--set` takes, in the order of the tables. Absent optional
    /// settings (`start_pose`, `refbox`, …) are not listed.
    ///
    /// # Errors
    /// A value TOML cannot hold (none known).
    pub fn settings(&self) -> Result<Vec<(String, toml::Value)>, ConfigError> {
        let as_table = |what: &str, t: Result<toml::Table, toml::ser::Error>| {
            t.map_err(|e| ConfigError::Parse {
                context: what.into(),
                message: e.to_string(),
            })
        };
        let mut table = as_table("configuration", toml::Table::try_from(&self.robot))?;
        table.insert(
            "keeper".into(),
            toml::Value::Table(as_table("[keeper]", toml::Table::try_from(self.keeper))?),
        );
        let mut out = Vec::new();
        leaves("", &table, &mut out);
        Ok(out)
    }

    /// Defaults, then `file` (if any), then each `key.path=value` of `overrides`.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the file, key or value.
    pub fn load(file: Option<&Path>, overrides: &[String]) -> Result<Self, ConfigError> {
        let mut table = match file {
            Some(path) => {
                let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
                    path: path.into(),
                    source,
                })?;
                toml::from_str::<toml::Table>(&text).map_err(|e| ConfigError::Parse {
                    context: path.display().to_string(),
                    message: e.to_string(),
                })?
            }
            None => toml::Table::new(),
        };
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        Self::from_table(table)
    }

    /// From a parsed TOML table.
    ///
    /// # Errors
    /// As [`Self::load`].
    pub fn from_table(mut table: toml::Table) -> Result<Self, ConfigError> {
        let keeper_text = match table.remove("keeper") {
            None => String::new(),
            Some(toml::Value::Table(t)) => toml::to_string(&t).map_err(|e| ConfigError::Parse {
                context: "[keeper]".into(),
                message: e.to_string(),
            })?,
            Some(_) => {
                return Err(ConfigError::Parse {
                    context: "keeper".into(),
                    message: "must be a table".into(),
                });
            }
        };
        let keeper = GoalkeeperConfig::from_toml_str(&keeper_text).map_err(keeper_error)?;
        // Over the program's full defaults, so that a key changes that key
        // only (a table's own `Default` is not the program's: the simulated
        // camera's rate, the random shots' count and seed).
        let defaults =
            toml::Table::try_from(RobotConfig::default()).map_err(|e| ConfigError::Parse {
                context: "the default configuration".into(),
                message: e.to_string(),
            })?;
        let table = behaviour::config::merge(defaults, table);
        let robot = RobotConfig::deserialize(toml::Value::Table(table)).map_err(|e| {
            ConfigError::Parse {
                context: "configuration".into(),
                message: e.to_string(),
            }
        })?;
        let config = Self { robot, keeper };
        config.validate()?;
        Ok(config)
    }

    /// Checks the values the component crates do not check at construction.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first bad value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let r = &self.robot;
        r.validate_devices()?;
        r.validate_loop()?;
        r.validate_parts()
    }
}

impl RobotConfig {
    /// The camera and the referee box.
    fn validate_devices(&self) -> Result<(), ConfigError> {
        if let Some(c) = &self.camera {
            CameraSpec::parse(c)?;
            if self.backend == BackendKind::Sim {
                return Err(invalid(
                    "camera",
                    c,
                    "the simulated robot has its own camera (sim_vision = \"rendered\"); use --backend scout",
                ));
            }
        }
        if let Some(f) = &self.front_camera {
            CameraSpec::parse_setting("front_camera", f)?;
            if self.backend == BackendKind::Sim {
                return Err(invalid(
                    "front_camera",
                    f,
                    "the simulated robot has its own front camera (sim.camera.front, with sim_vision = \"rendered\"); use --backend scout",
                ));
            }
        }
        if self.front_camera_calibration.is_some() && self.front_camera.is_none() {
            return Err(invalid(
                "front_camera_calibration",
                self.front_camera_calibration
                    .as_deref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_default(),
                "calibrates the front camera: set front_camera too",
            ));
        }
        self.kicker.validate(self.backend == BackendKind::Sim)?;
        self.mouse.validate(self.backend == BackendKind::Sim)?;
        if let Some(rb) = &self.refbox {
            rb.validate()
                .map_err(|e| invalid("refbox", &rb.address, e))?;
        }
        self.camera_settings
            .validate()
            .map_err(|e| invalid(&format!("camera_settings.{}", e.name), e.value, e.reason))?;
        let grace = self.referee.loss_grace_s;
        if !(grace.is_finite() && (0.0..=10.0).contains(&grace)) {
            return Err(invalid(
                "referee.loss_grace_s",
                grace,
                "must be in [0, 10] s (longer is playing on blind: say on_loss = \"play_on\")",
            ));
        }
        Ok(())
    }

    /// The loop's timing and the start pose.
    fn validate_loop(&self) -> Result<(), ConfigError> {
        if !(20..=5000).contains(&self.watchdog_ms) {
            return Err(invalid(
                "watchdog_ms",
                self.watchdog_ms,
                "must be in [20, 5000] ms",
            ));
        }
        if !(1..=5000).contains(&self.frame_timeout_ms) {
            return Err(invalid(
                "frame_timeout_ms",
                self.frame_timeout_ms,
                "must be in [1, 5000] ms",
            ));
        }
        if let Some(t) = self.max_time_s
            && !(t.is_finite() && t > 0.0 && t < 1e9)
        {
            return Err(invalid("max_time_s", t, "must be in (0, 1e9) s"));
        }
        if let Some(p) = self.start_pose {
            let field = -bounds::ceiling::FIELD_M..=bounds::ceiling::FIELD_M;
            bounds::fields!(p, "start_pose.", finite_in(field.clone()): x_m, y_m)
                .and_then(|()| bounds::direction("start_pose.heading_rad", p.heading_rad))
                .map_err(|b| bound_in("", b))?;
        }
        self.validate_frame_rate()
    }

    /// A command per frame: the watchdog must outlast a frame period.
    fn validate_frame_rate(&self) -> Result<(), ConfigError> {
        // Both rates are settings whichever backend runs: each in (0, 1000] Hz.
        for (name, rate) in [
            ("sim.camera.rate_hz", self.sim.camera.rate_hz),
            ("scout_frame_rate_hz", self.scout_frame_rate_hz),
        ] {
            if !(rate.is_finite() && rate > 0.0 && rate <= 1000.0) {
                return Err(invalid(name, rate, "must be in (0, 1000] Hz"));
            }
        }
        let (name, rate) = match self.backend {
            BackendKind::Sim => ("sim.camera.rate_hz", self.sim.camera.rate_hz),
            BackendKind::Scout => ("scout_frame_rate_hz", self.scout_frame_rate_hz),
        };
        if 1000.0 / rate >= self.watchdog_ms as f64 {
            return Err(invalid(
                name,
                rate,
                format!(
                    "a frame period of {:.0} ms is not shorter than watchdog_ms = {}",
                    1000.0 / rate,
                    self.watchdog_ms
                ),
            ));
        }
        Ok(())
    }

    /// The simulated robot, the Scout, the team, the defender, the shots.
    fn validate_parts(&self) -> Result<(), ConfigError> {
        // Its own checks name their keys in full (`sim.odometry_slip_sd`).
        self.sim.validate().map_err(|e| match e {
            simrobot::SimRobotError::Sim(e) => sim_in("", e),
            e => invalid("sim", "", e.to_string()),
        })?;
        self.sim
            .dynamics
            .validate()
            .map_err(|e| sim_in("sim.", e))?;
        self.sim.camera.validate().map_err(|e| sim_in("sim.", e))?;
        self.scout
            .validate()
            .map_err(|e| invalid(&format!("scout.{}", e.field), &e.value, e.why))?;
        self.validate_team()?;
        if self.shots.count > MAX_SHOTS {
            return Err(invalid(
                "shots.count",
                self.shots.count,
                format!("must be in 0..={MAX_SHOTS} (a game of a million shots)"),
            ));
        }
        if self.backend == BackendKind::Sim {
            let shots = self
                .shots
                .shots()
                .map_err(|e| invalid("shots", "", e.to_string()))?;
            if shots.is_empty() {
                return Err(invalid("shots.limit", 0, "no shot to play"));
            }
        }
        Ok(())
    }

    /// The team blackboard and the simulated defender.
    fn validate_team(&self) -> Result<(), ConfigError> {
        if !(1..=60_000).contains(&self.team.stale_ms) {
            return Err(invalid(
                "team.stale_ms",
                self.team.stale_ms,
                "must be in [1, 60000] ms",
            ));
        }
        if let Some(d) = &self.defender {
            // Its camera first, named in full (`defender.camera.noise_sd_m`).
            d.camera.validate().map_err(|e| sim_in("defender.", e))?;
            d.validate()
                .map_err(|e| invalid("defender", "", e.to_string()))?;
            if d.robot_id == self.robot_id {
                return Err(invalid(
                    "defender.robot_id",
                    d.robot_id,
                    "must differ from robot_id",
                ));
            }
        }
        if self.team.transport == TransportKind::Zenoh {
            self.team
                .settings(self.robot_id)
                .validate()
                .map_err(|e| invalid("team", &self.team.name, e.to_string()))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str, sets: &[&str]) -> Result<Config, ConfigError> {
        let mut table: toml::Table = toml::from_str(text).unwrap();
        for s in sets {
            apply_override(&mut table, s)?;
        }
        Config::from_table(table)
    }

    #[test]
    fn defaults_are_valid() {
        let c = load("", &[]).unwrap();
        assert_eq!(c.robot.watchdog_ms, 200);
        assert_eq!(c.keeper, GoalkeeperConfig::default());
    }

    #[test]
    fn file_then_overrides() {
        let c = load(
            "watchdog_ms = 300\n[sim.camera]\nrate_hz = 10.0\n[keeper]\npreset = \"report\"\n",
            &["sim.camera.rate_hz=20", "shots.limit=5", "backend=sim"],
        )
        .unwrap();
        assert_eq!(c.robot.watchdog_ms, 300);
        assert_eq!(c.robot.sim.camera.rate_hz, 20.0);
        assert_eq!(c.robot.shots.limit, Some(5));
        assert_eq!(
            c.keeper,
            GoalkeeperConfig::preset(behaviour::Preset::Report)
        );
    }

    #[test]
    fn bad_values_are_named() {
        let msg = |r: Result<Config, ConfigError>| r.unwrap_err().to_string();
        assert!(msg(load("watchdog_ms = 5", &[])).contains("watchdog_ms"));
        assert!(msg(load("wachdog_ms = 200", &[])).contains("wachdog_ms"));
        assert!(msg(load("", &["sim.camera.rate_hz=4"])).contains("sim.camera.rate_hz"));
        assert!(
            msg(load("", &["camera_settings.servo.target_level=300"]))
                .contains("camera_settings.servo.target_level")
        );
        let with_servo = load(
            "[camera_settings]\nexposure_100us = 120\n[camera_settings.servo]\nreference = { marking = [300, 250, 339, 258] }\n",
            &[],
        )
        .unwrap();
        assert_eq!(with_servo.robot.camera_settings.exposure_100us, Some(120));
        assert!(msg(load("", &["sim.odometry_slip_sd=-1"])).contains("sim.odometry_slip_sd"));
        assert!(msg(load("", &["scout.robot_timeout_s=0"])).contains("robot_timeout_s"));
        assert!(msg(load("[keeper]\narc = 3", &[])).contains("keeper"));
        assert!(msg(load("", &["nonsense"])).contains("nonsense"));
        assert!(msg(load("", &["shots.limit=0"])).contains("shots.limit"));
        assert!(msg(load("", &["team.stale_ms=0"])).contains("team.stale_ms"));
        assert!(msg(load("", &["kicker.pulse_ms=0"])).contains("kicker.pulse_ms"));
        assert!(msg(load("", &["kicker.lin=3"])).contains("lin"));
        let scout = ["backend=scout", "kicker.backend=sim"];
        assert!(msg(load("", &scout)).contains("kicker.backend"));
        let zenoh = [
            "team.transport=zenoh",
            "team.connect=[\"tcp/127.0.0.1:7447\"]",
        ];
        assert!(load("", &zenoh).is_ok());
        assert!(msg(load("", &["team.transport=zenoh"])).contains("no teammate can be reached"));
        let quic = [
            "team.transport=zenoh",
            "team.connect=[\"quic/127.0.0.1:1\"]",
        ];
        assert!(msg(load("", &quic)).contains("quic/127.0.0.1:1"));
        assert!(msg(load("", &["team.key=abc"])).contains("key"));
        assert!(msg(load("", &["max_time_s=1e300"])).contains("max_time_s"));
        // The abort: 1e11 random shots allocated 3.2 TB.
        let huge = ["shots.set=\"random\"", "shots.count=100000000000"];
        assert!(msg(load("", &huge)).contains("shots.count"));
        assert!(
            load(
                "",
                &[
                    "shots.set=\"random\"",
                    "shots.count=1000000",
                    "shots.limit=1"
                ]
            )
            .is_ok()
        );
        assert!(msg(load("", &["scout.robot_timeout_s=255"])).contains("robot_timeout_s"));
        assert!(msg(load("", &["sim.kicker_recharge_s=1e300"])).contains("kicker_recharge_s"));
        assert!(msg(load("", &["sim.kicker_recharge_s=-1"])).contains("kicker_recharge_s"));
        assert!(msg(load("", &["sim.dt_s=1e300"])).contains("sim.dt_s"));
        assert!(
            msg(load(
                "[start_pose]\nx_m = 1e300\ny_m = 0.0\nheading_rad = 0.0",
                &[]
            ))
            .contains("start_pose.x_m")
        );
        let c = load(
            "[start_pose]\nx_m = -4.0\ny_m = 0.5\nheading_rad = 1.0",
            &[],
        )
        .unwrap();
        assert!((c.robot.start_pose.unwrap().pose().position.x + 4.0).abs() < 1e-12);
    }
}
