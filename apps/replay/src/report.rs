//! Per-frame result rows and the summary.

use std::fmt::Write as _;
use std::time::Instant;

use field::{Pose2, World, angle_difference};
use omnivision::{ColourTable, RgbView};
use selfloc::{Localizer, LocalizerConfig, Odometry};
use serde::Serialize;

use crate::dataset::Dataset;
use crate::manifest::Entry;
use crate::region::Region;

/// What happened to one frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A posture was given.
    Ok,
    /// The localizer declined (a stage failed).
    Failed,
    /// The frame could not be used (missing, corrupt, wrong size, grey-scale).
    Error,
}

/// One output row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameRow {
    /// Frame number.
    pub frame: u64,
    /// File.
    pub file: String,
    /// Status.
    pub status: Status,
    /// Failing stage or error kind.
    pub stage: Option<String>,
    /// Why it failed.
    pub message: Option<String>,
    /// Region of the ground truth.
    pub region: Option<Region>,
    /// Other robots in the scene, when known.
    pub occluders: Option<u32>,
    /// Estimated world x, metres.
    pub x_m: Option<f64>,
    /// Estimated world y, metres.
    pub y_m: Option<f64>,
    /// Estimated heading, radians.
    pub heading_rad: Option<f64>,
    /// Standard deviation of x, metres (from the covariance).
    pub sigma_x_m: Option<f64>,
    /// Standard deviation of y, metres.
    pub sigma_y_m: Option<f64>,
    /// Standard deviation of heading, radians.
    pub sigma_heading_rad: Option<f64>,
    /// Foot points used.
    pub foot_points: Option<u16>,
    /// Own posts whose bearing was used (0–2).
    pub post_bearings: Option<u8>,
    /// White field-line points fitted (0: the own goal sufficed).
    pub line_points: Option<u16>,
    /// Position error against ground truth, metres.
    pub error_m: Option<f64>,
    /// Absolute heading error against ground truth, radians.
    pub heading_error_rad: Option<f64>,
    /// Localizer time, microseconds (decoding excluded).
    pub time_us: Option<f64>,
}

impl FrameRow {
    fn new(entry: &Entry, region: Option<Region>) -> Self {
        Self {
            frame: entry.frame,
            file: entry.file.clone(),
            status: Status::Error,
            stage: None,
            message: None,
            region,
            occluders: entry.occluders,
            x_m: None,
            y_m: None,
            heading_rad: None,
            sigma_x_m: None,
            sigma_y_m: None,
            sigma_heading_rad: None,
            foot_points: None,
            post_bearings: None,
            line_points: None,
            error_m: None,
            heading_error_rad: None,
            time_us: None,
        }
    }

    /// One line for the terminal.
    #[must_use]
    pub fn line(&self) -> String {
        match (self.status, self.x_m, self.y_m, self.heading_rad) {
            (Status::Ok, Some(x), Some(y), Some(h)) => {
                let mut s = format!(
                    "frame {:>5}  pose x={x:+.3} m y={y:+.3} m heading={:+.1}°  posts={} feet={} line points={}",
                    self.frame,
                    h.to_degrees(),
                    self.post_bearings.unwrap_or(0),
                    self.foot_points.unwrap_or(0),
                    self.line_points.unwrap_or(0)
                );
                if let (Some(e), Some(he)) = (self.error_m, self.heading_error_rad) {
                    let _ = write!(s, "  err={:.3} m {:.2}°", e, he.to_degrees());
                }
                s
            }
            _ => format!(
                "frame {:>5}  {} at {}: {}",
                self.frame,
                if self.status == Status::Error {
                    "ERROR"
                } else {
                    "no pose"
                },
                self.stage.as_deref().unwrap_or("?"),
                self.message.as_deref().unwrap_or("")
            ),
        }
    }
}

/// Runs the localizer over every frame of `set`, calling `each` with every row and
/// the decoded frame with the localizer (for debug images).
pub fn replay(
    set: &Dataset,
    config: LocalizerConfig,
    mut each: impl FnMut(&FrameRow, Option<(&image::RgbImage, &Localizer)>),
) -> Result<Vec<FrameRow>, String> {
    let table = ColourTable::new(set.colours).map_err(|e| e.to_string())?;
    let mut localizer = Localizer::new(set.calibration.clone(), set.field, table, config)
        .map_err(|e| e.to_string())?;
    let w2g = set.field.world_to_goal();
    let goal_width = set.field.config().goal.width_m;
    let mut rows = Vec::with_capacity(set.entries.len());
    for entry in &set.entries {
        let region = entry
            .truth
            .map(|t| Region::of(w2g.point(t.position), goal_width));
        let mut row = FrameRow::new(entry, region);
        let frame = match set.load_frame(entry) {
            Ok(f) => f,
            Err(e) => {
                row.stage = Some("frame".into());
                row.message = Some(e.to_string());
                each(&row, None);
                rows.push(row);
                continue;
            }
        };
        let odometry = entry
            .odometry
            .map(|(pose, trusted)| Odometry { pose, trusted });
        let started = Instant::now();
        let result = localizer.localize(RgbView::from(&frame), odometry);
        row.time_us = Some(started.elapsed().as_secs_f64() * 1e6);
        match result {
            Ok(l) => fill_ok(&mut row, &l, entry.truth),
            Err(e) => {
                row.status = Status::Failed;
                row.stage = Some(e.stage().name().into());
                row.message = Some(e.to_string());
            }
        }
        each(&row, Some((&frame, &localizer)));
        rows.push(row);
    }
    Ok(rows)
}

fn fill_ok(row: &mut FrameRow, l: &selfloc::Localization, truth: Option<Pose2<World>>) {
    row.status = Status::Ok;
    row.x_m = Some(l.pose.position.x);
    row.y_m = Some(l.pose.position.y);
    row.heading_rad = Some(l.pose.heading());
    row.sigma_x_m = Some(l.covariance[(0, 0)].max(0.0).sqrt());
    row.sigma_y_m = Some(l.covariance[(1, 1)].max(0.0).sqrt());
    row.sigma_heading_rad = Some(l.covariance[(2, 2)].max(0.0).sqrt());
    row.foot_points = Some(l.features.own_goal_foot_points);
    row.post_bearings = Some(l.features.own_post_bearings);
    row.line_points = Some(l.features.field_line_points);
    if let Some(t) = truth {
        row.error_m = Some(l.pose.position.distance(t.position));
        row.heading_error_rad = Some(angle_difference(l.pose.heading(), t.heading()).abs());
    }
}

/// Median, 95th percentile (nearest rank) and maximum of `values`.
#[must_use]
pub fn quantiles(values: &mut [f64]) -> Option<(f64, f64, f64)> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let at =
        |q: f64| values[((q * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1];
    Some((at(0.5), at(0.95), values[values.len() - 1]))
}

/// Figures over a group of rows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroupStats {
    /// Frames.
    pub frames: usize,
    /// Frames with a posture.
    pub posed: usize,
    /// Position error median, p95, max (metres), posed frames with truth.
    pub position_m: Option<(f64, f64, f64)>,
    /// Heading error median, p95, max (degrees).
    pub heading_deg: Option<(f64, f64, f64)>,
    /// Posed frames within 20 cm and 10°.
    pub within_spec: usize,
    /// Posed frames more than 0.5 m off.
    pub off_by_half_metre: usize,
}

impl GroupStats {
    /// Figures over `rows`.
    #[must_use]
    pub fn of<'a>(rows: impl Iterator<Item = &'a FrameRow>) -> Self {
        let mut frames = 0;
        let mut posed = 0;
        let (mut pos, mut head) = (Vec::new(), Vec::new());
        let (mut within, mut off) = (0, 0);
        for r in rows {
            frames += 1;
            if r.status != Status::Ok {
                continue;
            }
            posed += 1;
            if let (Some(e), Some(h)) = (r.error_m, r.heading_error_rad) {
                pos.push(e);
                head.push(h.to_degrees());
                within += usize::from(e <= 0.2 && h.to_degrees() <= 10.0);
                off += usize::from(e > 0.5);
            }
        }
        Self {
            frames,
            posed,
            position_m: quantiles(&mut pos),
            heading_deg: quantiles(&mut head),
            within_spec: within,
            off_by_half_metre: off,
        }
    }
}

/// The summary printed after a run.
#[must_use]
pub fn summary(rows: &[FrameRow]) -> String {
    let mut s = String::new();
    let all = GroupStats::of(rows.iter());
    let errors = rows.iter().filter(|r| r.status == Status::Error).count();
    let pct = |a: usize, b: usize| {
        if b == 0 {
            0.0
        } else {
            100.0 * a as f64 / b as f64
        }
    };
    let _ = writeln!(
        s,
        "frames {}  posed {} ({:.1} %)  unusable frames {}",
        all.frames,
        all.posed,
        pct(all.posed, all.frames),
        errors
    );
    let _ = writeln!(
        s,
        "{:<13} {:>6} {:>7}  {:>23}  {:>20}  {:>8} {:>6}",
        "region",
        "frames",
        "posed%",
        "pos err m med/p95/max",
        "heading ° med/p95/max",
        "in spec%",
        ">0.5m"
    );
    let mut line = |name: &str, g: &GroupStats| {
        let q = |v: Option<(f64, f64, f64)>, p: usize| {
            v.map_or("-".to_string(), |(a, b, c)| {
                format!("{a:.*}/{b:.*}/{c:.*}", p, p, p)
            })
        };
        let _ = writeln!(
            s,
            "{:<13} {:>6} {:>7.1}  {:>23}  {:>20}  {:>8.1} {:>6}",
            name,
            g.frames,
            pct(g.posed, g.frames),
            q(g.position_m, 3),
            q(g.heading_deg, 2),
            pct(g.within_spec, g.posed),
            g.off_by_half_metre
        );
    };
    for region in Region::ALL {
        let g = GroupStats::of(rows.iter().filter(|r| r.region == Some(region)));
        if g.frames > 0 {
            line(region.name(), &g);
        }
    }
    for n in 0..=3 {
        let g = GroupStats::of(rows.iter().filter(|r| r.occluders == Some(n)));
        if g.frames > 0 {
            line(&format!("{n} occluders"), &g);
        }
    }
    line("all", &all);
    let mut times: Vec<f64> = rows.iter().filter_map(|r| r.time_us).collect();
    if let Some((med, p95, max)) = quantiles(&mut times) {
        let _ = writeln!(
            s,
            "time per frame µs: median {med:.0}  p95 {p95:.0}  max {max:.0}"
        );
    }
    s
}
