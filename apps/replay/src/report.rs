//! Per-frame result rows and the summary.

use std::fmt::Write as _;
use std::time::Instant;

use field::{Pose2, World, angle_difference};
use messages::PoseTrackStatus;
use omnivision::{ColourTable, RgbView};
use selfloc::{
    Localizer, LocalizerConfig, OdometryPose, OdometryStep, PoseTrackerConfig, TrackEstimate,
    TrackEvent, Tracker,
};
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

/// Loads every frame of `set` in manifest order and hands it to `frame` with its
/// row (region and occluders filled); an unloadable frame becomes an error row.
/// `each` sees every finished row.
fn over_frames<T>(
    set: &Dataset,
    context: &mut T,
    mut frame: impl FnMut(&mut T, &Entry, &image::RgbImage, &mut FrameRow),
    mut each: impl FnMut(&FrameRow, Option<(&image::RgbImage, &T)>),
) -> Vec<FrameRow> {
    let w2g = set.field.world_to_goal();
    let goal_width = set.field.config().goal.width_m;
    let mut rows = Vec::with_capacity(set.entries.len());
    for entry in &set.entries {
        let region = entry
            .truth
            .map(|t| Region::of(w2g.point(t.position), goal_width));
        let mut row = FrameRow::new(entry, region);
        match set.load_frame(entry) {
            Ok(img) => {
                frame(context, entry, &img, &mut row);
                each(&row, Some((&img, context)));
            }
            Err(e) => {
                row.stage = Some("frame".into());
                row.message = Some(e.to_string());
                each(&row, None);
            }
        }
        rows.push(row);
    }
    rows
}

/// Runs the localizer over every frame of `set`, calling `each` with every row and
/// the decoded frame with the localizer (for debug images).
pub fn replay(
    set: &Dataset,
    config: LocalizerConfig,
    each: impl FnMut(&FrameRow, Option<(&image::RgbImage, &Localizer)>),
) -> Result<Vec<FrameRow>, String> {
    let mut localizer = localizer(set, config)?;
    Ok(over_frames(
        set,
        &mut localizer,
        |localizer, entry, img, row| {
            let odometry = entry
                .odometry
                .map(|(pose, trusted)| OdometryPose { pose, trusted });
            let started = Instant::now();
            let result = localizer.localize(RgbView::from(img), odometry);
            row.time_us = Some(started.elapsed().as_secs_f64() * 1e6);
            match result {
                Ok(l) => fill_ok(row, &l, entry.truth),
                Err(e) => {
                    row.status = Status::Failed;
                    row.stage = Some(e.stage().name().into());
                    row.message = Some(e.to_string());
                }
            }
        },
        each,
    ))
}

fn localizer(set: &Dataset, config: LocalizerConfig) -> Result<Localizer, String> {
    let table = ColourTable::new(set.colours).map_err(|e| e.to_string())?;
    Localizer::new(set.calibration.clone(), set.field, table, config).map_err(|e| e.to_string())
}

/// Runs the tracker through `set` in manifest order, predicting with the odometry
/// columns (the step between consecutive rows, trusted when both are) and the
/// time column. A frame is posed while the tracker is tracking; the row's time is
/// the whole frame (image stages and tracker).
pub fn track(
    set: &Dataset,
    config: LocalizerConfig,
    tracker_config: PoseTrackerConfig,
    mut each: impl FnMut(&FrameRow, Option<(&image::RgbImage, &Tracker)>),
) -> Result<Vec<FrameRow>, String> {
    let tracker =
        Tracker::new(localizer(set, config)?, tracker_config).map_err(|e| e.to_string())?;
    let mut context = (tracker, None::<(f64, Option<(Pose2<World>, bool)>)>);
    let rows = over_frames(
        set,
        &mut context,
        |(tracker, last), entry, img, row| {
            let (dt, step) = match *last {
                Some((t, odo)) => (
                    entry.time_s - t,
                    odo.zip(entry.odometry)
                        .map(|((a, ta), (b, tb))| OdometryStep::between(a, b, ta && tb)),
                ),
                None => (0.0, None),
            };
            *last = Some((entry.time_s, entry.odometry));
            let started = Instant::now();
            let estimate = tracker.track(RgbView::from(img), step, dt);
            row.time_us = Some(started.elapsed().as_secs_f64() * 1e6);
            fill_track(row, &estimate, entry.truth);
        },
        |row, frame| each(row, frame.map(|(img, c)| (img, &c.0))),
    );
    Ok(rows)
}

fn fill_track(row: &mut FrameRow, e: &TrackEstimate, truth: Option<Pose2<World>>) {
    let event = match e.event {
        TrackEvent::Corrected => "corrected",
        TrackEvent::Predicted => "predicted",
        TrackEvent::Contradicted => "contradicted",
        TrackEvent::Initialized => "initialized",
        TrackEvent::Searching => "searching",
    };
    row.message = Some(event.into());
    match e.status {
        PoseTrackStatus::Tracking => {}
        PoseTrackStatus::Doubtful | PoseTrackStatus::Lost => {
            row.status = Status::Failed;
            row.stage = Some("tracker".into());
            let status = if e.status == PoseTrackStatus::Lost {
                "lost"
            } else {
                "doubtful"
            };
            row.message = Some(format!("{status} ({event})"));
            return;
        }
    }
    row.status = Status::Ok;
    row.x_m = Some(e.pose.position.x);
    row.y_m = Some(e.pose.position.y);
    row.heading_rad = Some(e.pose.heading());
    row.sigma_x_m = Some(e.covariance[(0, 0)].max(0.0).sqrt());
    row.sigma_y_m = Some(e.covariance[(1, 1)].max(0.0).sqrt());
    row.sigma_heading_rad = Some(e.covariance[(2, 2)].max(0.0).sqrt());
    row.post_bearings = Some(e.post_bearings);
    row.foot_points = Some(e.foot_points);
    row.line_points = Some(e.line_points);
    if let Some(t) = truth {
        row.error_m = Some(e.pose.position.distance(t.position));
        row.heading_error_rad = Some(angle_difference(e.pose.heading(), t.heading()).abs());
    }
}

/// What `replay --track` adds to the summary: frames lost, and for every kidnap
/// (the ground truth jumping more than 0.5 m between consecutive rows) the time
/// until the track is back within 20 cm.
#[must_use]
pub fn track_summary(set: &Dataset, rows: &[FrameRow]) -> String {
    let mut s = String::new();
    let lost = rows.iter().filter(|r| r.status != Status::Ok).count();
    let _ = writeln!(s, "frames lost (no tracked pose) {lost} of {}", rows.len());
    for (k, w) in set.entries.windows(2).enumerate() {
        let (Some(a), Some(b)) = (w[0].truth, w[1].truth) else {
            continue;
        };
        if a.position.distance(b.position) <= 0.5 {
            continue;
        }
        let at = w[1].time_s;
        let back = rows
            .iter()
            .zip(&set.entries)
            .skip(k + 1)
            .find(|(r, _)| r.status == Status::Ok && r.error_m.is_some_and(|e| e <= 0.2))
            .map(|(_, e)| e.time_s - at);
        let wrong = rows
            .iter()
            .skip(k + 1)
            .filter(|r| r.status == Status::Ok && r.error_m.is_some_and(|e| e > 0.5))
            .count();
        match back {
            Some(t) => {
                let _ = writeln!(
                    s,
                    "kidnap at {at:.2} s ({:.2} m): back within 20 cm after {t:.2} s; tracked frames > 0.5 m off after it {wrong}",
                    a.position.distance(b.position)
                );
            }
            None => {
                let _ = writeln!(s, "kidnap at {at:.2} s: never back within 20 cm");
            }
        }
    }
    s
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
    /// Posed frames more than 0.5 m or more than 30° off: wrong poses.
    pub wrong: usize,
}

impl GroupStats {
    /// Figures over `rows`.
    #[must_use]
    pub fn of<'a>(rows: impl Iterator<Item = &'a FrameRow>) -> Self {
        let mut frames = 0;
        let mut posed = 0;
        let (mut pos, mut head) = (Vec::new(), Vec::new());
        let (mut within, mut off, mut wrong) = (0, 0, 0);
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
                wrong += usize::from(e > 0.5 || h.to_degrees() > 30.0);
            }
        }
        Self {
            frames,
            posed,
            position_m: quantiles(&mut pos),
            heading_deg: quantiles(&mut head),
            within_spec: within,
            off_by_half_metre: off,
            wrong,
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
        "{:<13} {:>6} {:>7}  {:>23}  {:>20}  {:>8} {:>6} {:>6}",
        "region",
        "frames",
        "posed%",
        "pos err m med/p95/max",
        "heading ° med/p95/max",
        "in spec%",
        ">0.5m",
        "wrong"
    );
    let mut line = |name: &str, g: &GroupStats| {
        let q = |v: Option<(f64, f64, f64)>, p: usize| {
            v.map_or("-".to_string(), |(a, b, c)| {
                format!("{a:.*}/{b:.*}/{c:.*}", p, p, p)
            })
        };
        let _ = writeln!(
            s,
            "{:<13} {:>6} {:>7.1}  {:>23}  {:>20}  {:>8.1} {:>6} {:>6}",
            name,
            g.frames,
            pct(g.posed, g.frames),
            q(g.position_m, 3),
            q(g.heading_deg, 2),
            pct(g.within_spec, g.posed),
            g.off_by_half_metre,
            g.wrong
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
