//! `shootout trajectory`: one control law in closed loop, the picture of the
//! report's Figs. 4.6, 4.7 and 4.15.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use control::closed_loop::{self, BallMotion, Law, Tolerance, Trajectory};
use control::{
    ArcLaw, ArcLawConfig, FinalApproach, FinalApproachConfig, Interception, InterceptionConfig,
    KickerSide, LineLaw, LineLawConfig,
};
use field::{Goal, Point2, Pose2, Vector2};
use serde::Deserialize;

use crate::{args, plot};

/// Which law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LawChoice {
    /// FollowBall's arc law.
    Arc,
    /// InterceptBall's line law.
    Line,
}

/// Arguments of `shootout trajectory`.
#[derive(Args, Debug)]
pub struct TrajectoryArgs {
    /// Which law to run.
    #[arg(long, value_enum, default_value = "arc")]
    pub law: LawChoice,
    /// Keeper start pose X,Y,PHI (goal frame: m, m, rad). Default: beside the
    /// left post, as in the report's Fig. 4.6.
    #[arg(long, value_parser = args::triple, default_value = "-1.4,0.2,1.5708", allow_hyphen_values = true)]
    pub start: [f64; 3],
    /// Ball position X,Y at t = 0 (goal frame, m).
    #[arg(long, value_parser = args::pair, default_value = "3,1", allow_hyphen_values = true)]
    pub ball: [f64; 2],
    /// Ball velocity VX,VY (goal frame, m/s).
    #[arg(long, value_parser = args::pair, default_value = "0,0", allow_hyphen_values = true)]
    pub ball_velocity: [f64; 2],
    /// Simulated time, s.
    #[arg(long, value_parser = args::positive, default_value = "10")]
    pub duration: f64,
    /// Control rate, Hz.
    #[arg(long, value_parser = args::positive, default_value = "10")]
    pub rate: f64,
    /// Run the report's pure path law, without the posture-law final approach.
    #[arg(long)]
    pub no_final_approach: bool,
    /// TOML file with optional tables [arc], [line], [interception], [final_approach].
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Write every sample as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write a plot; the extension chooses the format (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Parameters of every law, as read from `--config`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct LawsConfig {
    /// The side the kicker faces, for both laws. Default: `left`.
    kicker: KickerSide,
    arc: ArcLawConfig,
    line: LineLawConfig,
    interception: InterceptionConfig,
    final_approach: FinalApproachConfig,
}

fn load_config(path: Option<&Path>) -> Result<LawsConfig> {
    let Some(path) = path else {
        return Ok(LawsConfig::default());
    };
    let text =
        fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    toml::from_str(&text).with_context(|| format!("bad configuration in {}", path.display()))
}

/// Runs the command.
pub fn run(a: &TrajectoryArgs) -> Result<()> {
    let cfg = load_config(a.config.as_deref())?;
    let law = match a.law {
        LawChoice::Arc => Law::Arc(ArcLaw::new(cfg.arc, cfg.kicker).context("[arc]")?),
        LawChoice::Line => Law::Line(
            LineLaw::new(cfg.line, cfg.kicker).context("[line]")?,
            Interception::new(cfg.interception).context("[interception]")?,
        ),
    };
    let finish = FinalApproach::new(cfg.final_approach).context("[final_approach]")?;
    let start = Pose2::<Goal>::from_xy_heading(a.start[0], a.start[1], a.start[2]);
    let ball = BallMotion {
        start: Point2::new(a.ball[0], a.ball[1]),
        velocity_mps: Vector2::new(a.ball_velocity[0], a.ball_velocity[1]),
    };
    let finish = (!a.no_final_approach).then_some(&finish);
    let traj = closed_loop::run(
        &law,
        finish,
        start,
        ball,
        a.rate,
        a.duration,
        Tolerance::default(),
    )?;
    print_summary(&law, a, &traj);
    if let Some(path) = &a.csv {
        write_csv(path, &traj).with_context(|| format!("cannot write {}", path.display()))?;
        println!("csv: {}", path.display());
    }
    if let Some(path) = &a.plot {
        plot::trajectory(path, &law, ball, a.duration, &traj)
            .with_context(|| format!("cannot plot {}", path.display()))?;
        println!("plot: {}", path.display());
    }
    Ok(())
}

fn print_summary(law: &Law, a: &TrajectoryArgs, traj: &Trajectory) {
    match law {
        Law::Arc(l) => {
            let c = l.config();
            println!(
                "arc law: d = {} m, h = {}, gamma = {} 1/s, K_p = {} (m/s)/rad, u_max = {} m/s, {} Hz",
                c.radius_m, c.h, c.gamma_per_s, c.kp_mps_per_rad, c.u_max_mps, a.rate
            );
        }
        Law::Line(l, _) => {
            let c = l.config();
            println!(
                "line law: d = {} m, h = {}, gamma = {} 1/s, K_p = {} 1/s, u_max = {} m/s, {} Hz",
                c.line_y_m, c.h, c.gamma_per_s, c.kp_per_s, c.u_max_mps, a.rate
            );
        }
    }
    match traj.settling_time_s {
        Some(t) => {
            println!("settling time: {t:.1} s (|e1| < 2 cm and |psi - theta| < 1 deg from then on)")
        }
        None => println!("not settled within {} s", a.duration),
    }
    if let Some(s) = traj.last() {
        println!(
            "final pose: x = {:.3} m, y = {:.3} m, phi = {:.3} rad; r = {:.3} m, theta = {:.3} rad, psi = {:.3} rad",
            s.x_m, s.y_m, s.phi_rad, s.r_m, s.theta_rad, s.psi_rad
        );
    }
}

fn write_csv(path: &Path, traj: &Trajectory) -> Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record([
        "t", "x", "y", "phi", "u", "omega", "r", "theta", "psi", "V", "tracking",
    ])?;
    for s in &traj.samples {
        w.write_record([
            format!("{:.3}", s.t_s),
            format!("{:.6}", s.x_m),
            format!("{:.6}", s.y_m),
            format!("{:.6}", s.phi_rad),
            format!("{:.6}", s.u_mps),
            format!("{:.6}", s.omega_radps),
            format!("{:.6}", s.r_m),
            format!("{:.6}", s.theta_rad),
            format!("{:.6}", s.psi_rad),
            format!("{:.6}", s.lyapunov),
            format!("{:?}", s.tracking).to_lowercase(),
        ])?;
    }
    w.flush()?;
    Ok(())
}
