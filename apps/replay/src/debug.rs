//! Debug images of each stage, like the report's Figs. 5.3–5.8: the goal mask, its
//! contour, the Hough accumulator as radial bars, the line candidates, the chosen
//! posts with the goal's foot points, and the goal outline re-projected through
//! the estimated pose.

use std::path::Path;

use field::{Field, GoalSide, Point2, Pose2, Robot, World};
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_line_segment_mut};
use omnivision::Calibration;
use selfloc::Localizer;

const RED: Rgb<u8> = Rgb([255, 40, 40]);
const CYAN: Rgb<u8> = Rgb([0, 255, 255]);
const MAGENTA: Rgb<u8> = Rgb([255, 0, 255]);
const WHITE: Rgb<u8> = Rgb([255, 255, 255]);

fn dimmed(frame: &RgbImage) -> RgbImage {
    let mut img = frame.clone();
    for p in img.pixels_mut() {
        p.0 = p.0.map(|c| c / 3);
    }
    img
}

fn radial(
    img: &mut RgbImage,
    cal: &Calibration,
    bearing: f64,
    from_px: f64,
    to_px: f64,
    colour: Rgb<u8>,
) {
    let a = cal.polar_pixel(from_px, bearing);
    let b = cal.polar_pixel(to_px, bearing);
    draw_line_segment_mut(
        img,
        (a.u as f32, a.v as f32),
        (b.u as f32, b.v as f32),
        colour,
    );
}

fn cells(frame: &RgbImage, loc: &Localizer, pick: impl Fn(usize, usize) -> bool) -> RgbImage {
    let cal = loc.calibration();
    let mut img = RgbImage::new(frame.width(), frame.height());
    let (cols, rows) = loc.trace().grid_size();
    for k in 0..cols {
        for j in 0..rows {
            if pick(k, j) {
                let (bearing, rho) = loc.trace().cell_polar(k, j);
                let p = cal.polar_pixel(rho, bearing);
                if p.u >= 0.0
                    && p.v >= 0.0
                    && (p.u as u32) < img.width()
                    && (p.v as u32) < img.height()
                {
                    img.put_pixel(p.u as u32, p.v as u32, WHITE);
                }
            }
        }
    }
    img
}

/// Writes the six stage images of one frame as `DIR/frame_NNNNN_S_stage.png`.
pub fn write_stages(
    dir: &Path,
    frame_no: u64,
    frame: &RgbImage,
    loc: &Localizer,
    field: &Field,
    pose: Option<Pose2<World>>,
) -> Result<(), image::ImageError> {
    let cal = loc.calibration();
    let trace = loc.trace();
    let name = |i: usize, s: &str| dir.join(format!("frame_{frame_no:05}_{i}_{s}.png"));
    cells(frame, loc, |k, j| trace.is_goal(k, j)).save(name(1, "mask"))?;
    cells(frame, loc, |k, j| trace.is_contour(k, j)).save(name(2, "contour"))?;
    // The accumulator: one radial bar per boundary, length = votes.
    let mut acc = dimmed(frame);
    let (ccw, cw) = trace.votes();
    let (cols, _) = trace.grid_size();
    let rim = cal.rim_radius_px();
    for k in 0..cols {
        let bearing = trace.cell_polar(k, 0).0 + std::f64::consts::PI / cols as f64;
        let v = f64::from(ccw[k] + cw[k]);
        if v > 0.0 {
            radial(&mut acc, cal, bearing, rim - v.min(rim), rim, CYAN);
        }
    }
    acc.save(name(3, "hough"))?;
    let mut lines = dimmed(frame);
    for l in trace.lines() {
        radial(
            &mut lines,
            cal,
            l.bearing_rad,
            cal.body_radius_px(),
            rim,
            if l.goal_ccw { CYAN } else { MAGENTA },
        );
    }
    lines.save(name(4, "lines"))?;
    let mut posts = dimmed(frame);
    {
        for post in trace.posts().into_iter().flatten() {
            radial(
                &mut posts,
                cal,
                post.bearing_rad,
                cal.body_radius_px(),
                rim,
                RED,
            );
            if let Some(px) = post.range_m.and_then(|r| {
                cal.floor_to_pixel(Point2::new(
                    r * post.bearing_rad.cos(),
                    r * post.bearing_rad.sin(),
                ))
            }) {
                draw_filled_circle_mut(&mut posts, (px.u as i32, px.v as i32), 5, RED);
            }
        }
    }
    for f in trace.foot_points() {
        if let Some(px) = cal.floor_to_pixel(f) {
            draw_filled_circle_mut(&mut posts, (px.u as i32, px.v as i32), 1, CYAN);
        }
    }
    // White field-line points, when the own goal alone did not suffice.
    for f in trace.line_points() {
        if let Some(px) = cal.floor_to_pixel(f) {
            draw_filled_circle_mut(&mut posts, (px.u as i32, px.v as i32), 1, MAGENTA);
        }
    }
    posts.save(name(5, "posts"))?;
    let mut posed = dimmed(frame);
    if let Some(pose) = pose {
        let to_robot = pose.robot_to_frame().inverse();
        let [p0, p1] = field.posts(GoalSide::Own);
        let back = field::Vector2::new(-field.config().goal.depth_m, 0.0);
        let outline = [p0, p0 + back, p1 + back, p1];
        let project = |w: Point2<World>| -> Option<(f32, f32)> {
            let r: Point2<Robot> = to_robot.point(w);
            cal.floor_to_pixel(r).map(|p| (p.u as f32, p.v as f32))
        };
        for pair in outline.windows(2) {
            // Sample the segment so its curved image is drawn piecewise.
            for i in 0..20 {
                let t0 = f64::from(i) / 20.0;
                let t1 = f64::from(i + 1) / 20.0;
                let a = pair[0] + (pair[1] - pair[0]) * t0;
                let b = pair[0] + (pair[1] - pair[0]) * t1;
                if let (Some(a), Some(b)) = (project(a), project(b)) {
                    draw_line_segment_mut(&mut posed, a, b, RED);
                }
            }
        }
    }
    posed.save(name(6, "pose"))
}
