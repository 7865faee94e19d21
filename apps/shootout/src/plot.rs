//! Plots (plotters): SVG or PNG chosen by the file extension. Text is drawn with
//! the DejaVu Sans font embedded by the `dejavu` crate, so PNGs need no system fonts.

use std::f64::consts::PI;
use std::path::Path;
use std::sync::Once;

use anyhow::{Result, anyhow, bail};
use control::closed_loop::{BallMotion, Law, Trajectory};
use plotters::coord::Shift;
use plotters::prelude::*;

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
