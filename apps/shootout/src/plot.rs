//! Plots (plotters): SVG or PNG chosen by the file extension. Text is drawn with
//! the DejaVu Sans font embedded by the `dejavu` crate, so PNGs need no system fonts.

use std::f64::consts::PI;
use std::path::Path;
use std::sync::Once;

use anyhow::{Result, anyhow, bail};
use control::closed_loop::{BallMotion, Law, Trajectory};
use experiment::{Row, ShotRecord, SweepPoint};
use plotters::coord::Shift;
use plotters::prelude::*;
use sim::Outcome;

/// Ball orange, as the renderer draws it.
pub const ORANGE: RGBColor = RGBColor(255, 110, 0);
/// Own-goal blue.
pub const GOAL_BLUE: RGBColor = RGBColor(20, 60, 190);

/// Something that can draw itself on any plotters backend.
pub trait Figure {
    /// Pixel size (width, height).
    fn size(&self) -> (u32, u32);
    /// Draws the figure.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

fn register_font() -> Result<()> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        result = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        )
        .map_err(|_| anyhow!("embedded font is invalid"));
    });
    result
}

/// Writes `figure` to `path` (.svg or .png).
pub fn save(path: &Path, figure: &impl Figure) -> Result<()> {
    register_font()?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => {
            let root = SVGBackend::new(path, figure.size()).into_drawing_area();
            figure.draw(&root).map_err(|e| anyhow!(e))?;
            root.present().map_err(|e| anyhow!("{e}"))
        }
        Some("png") => {
            let root = BitMapBackend::new(path, figure.size()).into_drawing_area();
            figure.draw(&root).map_err(|e| anyhow!(e))?;
            root.present().map_err(|e| anyhow!("{e}"))
        }
        _ => bail!("plot file must end in .svg or .png: {}", path.display()),
    }
}

/// Maps a plotters error to text.
pub fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

struct TrajectoryFigure<'a> {
    law: &'a Law,
    ball: BallMotion,
    duration_s: f64,
    traj: &'a Trajectory,
    x_range: (f64, f64),
    y_range: (f64, f64),
}

/// Plots a closed-loop run near the goal: goal, arc or line, ball, keeper path.
pub fn trajectory(
    path: &Path,
    law: &Law,
    ball: BallMotion,
    duration_s: f64,
    traj: &Trajectory,
) -> Result<()> {
    let mut x_range = (-2.5_f64, 2.5_f64);
    let mut y_range = (-0.6_f64, 3.0_f64);
    let ball_end = ball.at(duration_s);
    let points = traj
        .samples
        .iter()
        .map(|s| (s.x_m, s.y_m))
        .chain([(ball.start.x, ball.start.y), (ball_end.x, ball_end.y)]);
    for (x, y) in points {
        x_range = (x_range.0.min(x - 0.3), x_range.1.max(x + 0.3));
        y_range = (y_range.0.min(y - 0.3), y_range.1.max(y + 0.3));
    }
    // Keep the view of a goal area; a ball flying away must not shrink the picture.
    x_range = (x_range.0.max(-8.0), x_range.1.min(8.0));
    y_range = (y_range.0.max(-1.0), y_range.1.min(10.0));
    save(
        path,
        &TrajectoryFigure {
            law,
            ball,
            duration_s,
            traj,
            x_range,
            y_range,
        },
    )
}

impl Figure for TrajectoryFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let w = 900.0;
        let aspect = (self.y_range.1 - self.y_range.0) / (self.x_range.1 - self.x_range.0);
        (
            w as u32,
            ((w - 60.0) * aspect + 110.0).clamp(300.0, 1400.0) as u32,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(err)?;
        let caption = match (self.law, self.traj.settling_time_s) {
            (Law::Arc(_), Some(t)) => format!("arc law: settled after {t:.1} s"),
            (Law::Line(..), Some(t)) => format!("line law: settled after {t:.1} s"),
            (Law::Arc(_), None) => "arc law: not settled".to_string(),
            (Law::Line(..), None) => "line law: not settled".to_string(),
        };
        let mut chart = ChartBuilder::on(root)
            .caption(caption, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(
                self.x_range.0..self.x_range.1,
                self.y_range.0..self.y_range.1,
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (m, goal frame)")
            .y_desc("y (m, into the field)")
            .label_style(("sans-serif", 14))
            .light_line_style(RGBColor(245, 245, 245))
            .draw()
            .map_err(err)?;
        // Goal line and goal (2002 field: 2 m mouth, 0.4 m deep).
        let (x0, x1) = self.x_range;
        chart
            .draw_series(LineSeries::new(
                [(x0, 0.0), (x1, 0.0)],
                BLACK.stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                [(-1.0, 0.0), (-1.0, -0.4), (1.0, -0.4), (1.0, 0.0)],
                GOAL_BLUE.stroke_width(3),
            ))
            .map_err(err)?;
        // The path the law tracks.
        let guide: Vec<(f64, f64)> = match self.law {
            Law::Arc(l) => {
                let d = l.config().radius_m;
                (0..=180)
                    .map(|i| i as f64 * PI / 180.0)
                    .map(|t| (d * t.cos(), d * t.sin()))
                    .collect()
            }
            Law::Line(l, _) => {
                let d = l.config().line_y_m;
                vec![(x0, d), (x1, d)]
            }
        };
        chart
            .draw_series(LineSeries::new(guide, RGBColor(0, 150, 0).stroke_width(2)))
            .map_err(err)?
            .label(match self.law {
                Law::Arc(_) => "defensive arc",
                Law::Line(..) => "defending line",
            })
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(0, 150, 0)));
        // Ball (and its path if it moves).
        let b0 = self.ball.start;
        let b1 = self.ball.at(self.duration_s);
        chart
            .draw_series(LineSeries::new(
                [(b0.x, b0.y), (b1.x, b1.y)],
                ORANGE.stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Circle::new(
                (b0.x, b0.y),
                7,
                ORANGE.filled(),
            )))
            .map_err(err)?
            .label("ball")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, ORANGE.filled()));
        // Keeper path, start and final heading.
        let path: Vec<(f64, f64)> = self.traj.samples.iter().map(|s| (s.x_m, s.y_m)).collect();
        chart
            .draw_series(LineSeries::new(path, BLUE.stroke_width(2)))
            .map_err(err)?
            .label("keeper")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
        if let (Some(first), Some(last)) = (self.traj.samples.first(), self.traj.samples.last()) {
            chart
                .draw_series(std::iter::once(Cross::new(
                    (first.x_m, first.y_m),
                    6,
                    BLUE.stroke_width(2),
                )))
                .map_err(err)?;
            let tip = (
                last.x_m + 0.25 * last.phi_rad.cos(),
                last.y_m + 0.25 * last.phi_rad.sin(),
            );
            chart
                .draw_series(LineSeries::new(
                    [(last.x_m, last.y_m), tip],
                    RED.stroke_width(3),
                ))
                .map_err(err)?
                .label("final heading")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
        Ok(())
    }
}

struct SweepFigure<'a> {
    rows: &'a [Row<SweepPoint>],
}

/// Bar charts of a sweep, one panel per report test (Figs. 6.7–6.9): save rate with
/// its 95 % Wilson interval, the three oracle bounds, and the report's figure.
pub fn sweep(path: &Path, rows: &[Row<SweepPoint>]) -> Result<()> {
    save(path, &SweepFigure { rows })
}

fn sweep_label(p: &SweepPoint) -> String {
    match p.test {
        1 => format!("h={}", p.depth_m),
        2 => format!("h={} w={}", p.depth_m, p.width_m),
        _ => format!("r={}", p.radius_m),
    }
}

impl Figure for SweepFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1500, 520)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(err)?;
        let panels = root.split_evenly((1, 3));
        let titles = [
            "test 1: depth h (w = 5, r = 1.2)",
            "test 2: h × width w (r = 1.2)",
            "test 3: arc radius r (h = 4.5, w = 5)",
        ];
        for (test, (panel, title)) in (1u8..=3).zip(panels.iter().zip(titles)) {
            let rows: Vec<&Row<SweepPoint>> =
                self.rows.iter().filter(|r| r.label.test == test).collect();
            if rows.is_empty() {
                continue;
            }
            let labels: Vec<String> = rows.iter().map(|r| sweep_label(&r.label)).collect();
            let n = rows.len() as f64;
            let mut chart = ChartBuilder::on(panel)
                .caption(title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(45)
                .build_cartesian_2d(-0.6..n - 0.4, 0.0..105.0)
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(rows.len())
                .x_label_formatter(&|x| {
                    let i = x.round();
                    if (x - i).abs() < 0.05 && i >= 0.0 {
                        labels.get(i as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .y_desc("saves (%)")
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(err)?;
            let pct = |x: f64| 100.0 * x;
            chart
                .draw_series(rows.iter().enumerate().map(|(i, r)| {
                    let x = i as f64;
                    Rectangle::new(
                        [(x - 0.35, 0.0), (x + 0.35, pct(r.summary.save_rate))],
                        GOAL_BLUE.mix(0.7).filled(),
                    )
                }))
                .map_err(err)?
                .label("save rate (95 % Wilson)")
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 15, y + 5)], GOAL_BLUE.mix(0.7).filled())
                });
            chart
                .draw_series(rows.iter().enumerate().map(|(i, r)| {
                    let x = i as f64;
                    PathElement::new(
                        vec![
                            (x, pct(r.summary.wilson_95[0])),
                            (x, pct(r.summary.wilson_95[1])),
                        ],
                        BLACK.stroke_width(2),
                    )
                }))
                .map_err(err)?;
            for (value, colour, name) in [
                (
                    Box::new(|r: &Row<SweepPoint>| r.summary.oracle_body_rate)
                        as Box<dyn Fn(&Row<SweepPoint>) -> f64>,
                    BLACK,
                    "oracle, knowing at the kick",
                ),
                (
                    Box::new(|r: &Row<SweepPoint>| r.summary.oracle_sensor_rate),
                    RGBColor(0, 150, 0),
                    "oracle, after sensing delay",
                ),
                (
                    Box::new(|r: &Row<SweepPoint>| r.summary.oracle_drive_rate),
                    RGBColor(0, 90, 200),
                    "body and drive, the shot's frames",
                ),
            ] {
                chart
                    .draw_series(rows.iter().enumerate().map(|(i, r)| {
                        let x = i as f64;
                        PathElement::new(
                            vec![(x - 0.4, pct(value(r))), (x + 0.4, pct(value(r)))],
                            colour.stroke_width(3),
                        )
                    }))
                    .map_err(err)?
                    .label(name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 15, y)], colour.stroke_width(3))
                    });
            }
            chart
                .draw_series(rows.iter().enumerate().filter_map(|(i, r)| {
                    r.label
                        .report_rate
                        .map(|rate| Cross::new((i as f64, pct(rate)), 7, RED.stroke_width(3)))
                }))
                .map_err(err)?
                .label("report (2003)")
                .legend(|(x, y)| Cross::new((x + 7, y), 5, RED.stroke_width(2)));
            if test == 1 {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::LowerRight)
                    .label_font(("sans-serif", 12))
                    .background_style(WHITE.mix(0.9))
                    .border_style(BLACK)
                    .draw()
                    .map_err(err)?;
            }
        }
        Ok(())
    }
}

struct ShotsFigure<'a> {
    records: &'a [ShotRecord],
    half_mouth_m: f64,
    depth_m: f64,
}

/// The field in front of the goal with every shot drawn from its start to where it
/// ended, coloured by outcome.
pub fn shots(path: &Path, records: &[ShotRecord], field: &field::Field) -> Result<()> {
    let g = field.config().goal;
    save(
        path,
        &ShotsFigure {
            records,
            half_mouth_m: g.width_m / 2.0,
            depth_m: g.depth_m,
        },
    )
}

impl Figure for ShotsFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (800, 1000)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(err)?;
        let y_max = self
            .records
            .iter()
            .map(|r| r.shot.start.y)
            .fold(3.0, f64::max)
            + 0.5;
        let x_max = self
            .records
            .iter()
            .map(|r| r.shot.start.x.abs())
            .fold(2.0, f64::max)
            + 0.5;
        let mut chart = ChartBuilder::on(root)
            .caption("shots by outcome", ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-x_max..x_max, -0.8..y_max)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (m, goal frame)")
            .y_desc("y (m)")
            .light_line_style(RGBColor(245, 245, 245))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let (h, d) = (self.half_mouth_m, self.depth_m);
        chart
            .draw_series(LineSeries::new(
                [(-h, 0.0), (-h, -d), (h, -d), (h, 0.0)],
                GOAL_BLUE.stroke_width(3),
            ))
            .map_err(err)?;
        let colours = [
            (Outcome::Save, RGBColor(0, 160, 0), "save"),
            (Outcome::Goal, RED, "goal"),
            (Outcome::Wide, RGBColor(130, 130, 130), "wide"),
            (Outcome::Stopped, RGBColor(60, 60, 220), "stopped"),
            (Outcome::Timeout, BLACK, "timeout"),
        ];
        for (outcome, colour, name) in colours {
            let lines: Vec<PathElement<(f64, f64)>> = self
                .records
                .iter()
                .filter(|r| r.result.outcome == outcome)
                .map(|r| {
                    let end = r.result.contact.map(|c| (c.x, c.y)).unwrap_or_else(|| {
                        match r.result.crossing_x_m {
                            Some(x) => (x, 0.0),
                            None => {
                                let p = r.shot.start + r.shot.velocity() * r.result.time_s;
                                (p.x, p.y)
                            }
                        }
                    });
                    PathElement::new(
                        vec![(r.shot.start.x, r.shot.start.y), end],
                        colour.mix(0.35).stroke_width(1),
                    )
                })
                .collect();
            if lines.is_empty() {
                continue;
            }
            chart
                .draw_series(lines)
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
        Ok(())
    }
}

/// [`kick_point_map`]'s figure.
struct KickPointFigure<'a> {
    bound: &'a experiment::KickPointBound,
    half_mouth_m: f64,
    arc_radius_m: f64,
}

/// The kick-point bound over a grid (`shootout shots --series
/// --kick-point-bound --kick-point-plot`): each position coloured by the
/// share of the threats after a gap that a keeper standing there when the
/// next ball appears, at its best heading, can save at most; the goal mouth
/// and the keeper's arc drawn over it.
pub fn kick_point_map(
    path: &Path,
    bound: &experiment::KickPointBound,
    half_mouth_m: f64,
    arc_radius_m: f64,
) -> Result<()> {
    save(
        path,
        &KickPointFigure {
            bound,
            half_mouth_m,
            arc_radius_m,
        },
    )
}

impl Figure for KickPointFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        use plotters::style::colors::colormaps::ViridisRGB;
        root.fill(&WHITE).map_err(err)?;
        let b = self.bound;
        let [[x0, x1], [y0, y1]] = b.grid.covered_m();
        let threats = b.threats.max(1) as f64;
        let share = |saved: usize| 100.0 * saved as f64 / threats;
        let (lo, hi) = b
            .map
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), &(_, _, s)| {
                (lo.min(share(s)), hi.max(share(s)))
            });
        let (lo, hi) = (lo.max(hi - 30.0), hi.max(lo + 1e-6));
        let caption = format!(
            "at most saved after a {} s gap, by where the keeper stands when the ball appears (dark {} % or less, bright {:.1} %)",
            b.gap_s,
            lo.round(),
            hi
        );
        let mut chart = ChartBuilder::on(root)
            .caption(caption, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, 0.0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (m, goal frame)")
            .y_desc("y (m)")
            .disable_mesh()
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let h = 0.5 * b.grid.step_m;
        chart
            .draw_series(b.map.iter().map(|&(x, y, s)| {
                let colour = ViridisRGB::get_color_normalized(share(s).max(lo), lo, hi);
                Rectangle::new([(x - h, y - h), (x + h, y + h)], colour.filled())
            }))
            .map_err(err)?;
        let m = self.half_mouth_m;
        chart
            .draw_series(LineSeries::new(
                [(-m, y0.min(0.02)), (m, y0.min(0.02))],
                GOAL_BLUE.stroke_width(4),
            ))
            .map_err(err)?;
        let r = self.arc_radius_m;
        chart
            .draw_series(LineSeries::new(
                (0..=90).map(|i| {
                    let a = PI * f64::from(i) / 90.0;
                    (r * a.cos(), r * a.sin())
                }),
                WHITE.stroke_width(2),
            ))
            .map_err(err)?;
        if let Some(best) = b.best.first() {
            let p = best.pose.position;
            chart
                .draw_series(std::iter::once(Circle::new((p.x, p.y), 6, RED.filled())))
                .map_err(err)?;
        }
        Ok(())
    }
}
