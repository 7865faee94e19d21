//! The whole calibration: geometry from the frames against the field model,
//! then (in [`crate::colours`]) the colour classes from the pixels the fitted
//! model predicts.

use field::{Field, Point2, Pose2, World, normalize_angle};
use omnirender::Surface;
use omnivision::{Calibration, CalibrationConfig, CameraCalibration, ImagePoint, RgbView};

use crate::features::{Annulus, Observations, observe};
use crate::fit::{self, FrameData, Geometry, KNOTS, Kind, Model, Params, Solved};
use crate::looks::Looks;
use crate::model::FieldView;

/// Fewest calibration frames.
pub const MIN_FRAMES: usize = 3;
/// Most calibration frames.
pub const MAX_FRAMES: usize = 20;
/// How far outside the field's border lines a spot may be, metres.
const SPOT_MARGIN_M: f64 = 0.3;
/// A refined pose this far from its spot means the robot was not there.
const MAX_MOVE_M: f64 = 0.2;
const MAX_TURN_RAD: f64 = 0.26;
/// A frame fits when this share of its points lie within 3 σ.
const MIN_INLIER_SHARE: f64 = 0.6;
/// Fewest line points a frame must give.
const MIN_LINE_POINTS: usize = 60;
/// The coarse stage matches points out to this floor distance.
const NEAR_M: f64 = 2.0;
/// Reweighting passes of the first round's two stages (both mirrorings run
/// them; the wrong one never settles, so this bounds its cost) ...
const FIRST_PASSES: usize = 5;
/// ... and of the second round (the chosen mirroring only).
const FINAL_PASSES: usize = 12;
/// The other mirroring must cost this much more (in σ², a log-likelihood
/// margin of 12.5) to be ruled out.
const MIRROR_MARGIN: f64 = 25.0;

/// One calibration frame.
#[derive(Clone, Copy, Debug)]
pub struct Shot<'a> {
    /// Its file, for messages.
    pub file: &'a str,
    /// The frame.
    pub frame: RgbView<'a>,
    /// Where the robot was placed.
    pub placed: Pose2<World>,
    /// Where a ball was placed, if one was.
    pub ball: Option<Point2<World>>,
}

/// A calibration that cannot be made: each says why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrateError {
    /// Fewer frames than a fit needs (or more than it takes).
    #[error(
        "{found} calibration frames given; {MIN_FRAMES} to {MAX_FRAMES} are needed (3–5 at marked spots)"
    )]
    TooFewFrames {
        /// Frames given.
        found: usize,
    },
    /// A spot outside the field.
    #[error(
        "{file}: the spot ({x:.2}, {y:.2}) m lies off the field (more than {SPOT_MARGIN_M} m outside its border lines)"
    )]
    PoseOffField {
        /// The frame.
        file: String,
        /// World x, metres.
        x: f64,
        /// World y, metres.
        y: f64,
    },
    /// A frame of another size than the calibration's.
    #[error("{file}: {size}")]
    WrongSize {
        /// The frame.
        file: String,
        /// Its size and the calibration's.
        size: omnivision::SizeMismatch,
    },
    /// A frame the field model does not explain.
    #[error("{file}: the field model does not fit this frame: {reason}")]
    ModelDoesNotFit {
        /// The frame.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// Both mirrorings fit about as well.
    #[error(
        "the frames fit mirrored and unmirrored about as well (cost {mirrored:.1} vs {plain:.1}); take frames off the field's long axis, facing along it"
    )]
    MirroringUndetermined {
        /// Cost with the image mirrored.
        mirrored: f64,
        /// Cost unmirrored.
        plain: f64,
    },
    /// The fitted radial table does not increase, or the geometry is not
    /// physical.
    #[error("the fitted geometry is not a calibration: {0}")]
    NotPhysical(String),
}

/// A fitted figure and its standard deviation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Figure {
    /// Value.
    pub value: f64,
    /// Standard deviation (from the fit's normal matrix).
    pub sigma: f64,
}

/// The fitted table at one floor distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableFigure {
    /// Floor distance, metres (by the fitted table).
    pub distance_m: f64,
    /// Image radius there, pixels.
    pub radius_px: f64,
    /// Fitted distance over the starting table's at that radius.
    pub factor: Figure,
}

/// One frame after the fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameReport {
    /// The frame.
    pub file: String,
    /// The refined pose.
    pub pose: Pose2<World>,
    /// Standard deviations of x, y (metres) and heading (radians).
    pub pose_sigma: [f64; 3],
    /// How far the refined pose is from the spot, metres and radians.
    pub moved: (f64, f64),
    /// Line points, goal feet, post edges found.
    pub points: [usize; 3],
    /// Of those, within 3 σ of the model.
    pub inliers: usize,
    /// RMS of the inliers' residuals, pixels.
    pub rms_px: f64,
}

/// The fitted geometry with what it rests on.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryFit {
    /// The calibration.
    pub calibration: Calibration,
    /// Optical centre u and v.
    pub centre: [Figure; 2],
    /// Image rotation, degrees.
    pub rotation_deg: Figure,
    /// Whether mirrored, and how much more the other mirroring costs (σ²).
    pub mirrored: (bool, f64),
    /// The table's correction at round distances.
    pub table: Vec<TableFigure>,
    /// The residuals' robust scale, pixels.
    pub noise_px: f64,
    /// Per frame.
    pub frames: Vec<FrameReport>,
    /// The mirror rim's circle (`None`: not found, the rim stays at its
    /// limit, 10 px beyond the start's); the calibration's rim is the
    /// radius about the fitted centre that holds it.
    pub rim: Option<RimCircle>,
}

/// Which stage the calibration is at, for a progress display.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Finding points in frame `n` of `of` (`pass` 1 with the starting
    /// calibration, 2 with the first fit).
    Observing {
        /// Pass.
        pass: usize,
        /// Frame, from 1.
        n: usize,
        /// Frames.
        of: usize,
    },
    /// Fitting (`mirrored` or not, `pass` as above).
    Fitting {
        /// Pass.
        pass: usize,
        /// The mirroring tried.
        mirrored: bool,
    },
    /// Fitting the colours.
    Colours,
}

/// The own goal's surface.
fn own_goal(field: &Field) -> Surface {
    Surface::goal(field.config().own_goal_colour)
}

fn annulus(c: &Calibration) -> Annulus {
    Annulus {
        centre: c.centre(),
        inner_px: c.body_radius_px(),
        outer_px: c.rim_radius_px(),
    }
}

/// `start` with its centre, rotation, mirroring and table replaced by `x`'s.
fn calibration_of(
    g: &Geometry<'_>,
    x: &Params,
    body_px: Option<f64>,
    rim_px: f64,
) -> Result<Calibration, CalibrateError> {
    let start = g.start;
    let c = x.centre();
    let moved = (c.u - start.centre().u).hypot(c.v - start.centre().v);
    let last = rim_px.floor().max(2.0) as u32;
    let table: Vec<[f64; 2]> = (0..=last)
        .filter_map(|r| {
            let rho = f64::from(r);
            let d = if r == 0 {
                0.0
            } else {
                g.distance(x.knots(), rho)?.0
            };
            Some([rho, d])
        })
        .collect();
    let config = CalibrationConfig {
        centre_u_px: c.u,
        centre_v_px: c.v,
        mirrored: g.mirrored,
        // Without a measured body, the stated one stays excluded about the
        // new centre.
        body_radius_px: body_px.unwrap_or(start.body_radius_px() + moved),
        rim_radius_px: rim_px,
        radial_table: table,
        image_rotation_deg: normalize_angle(x.rotation_rad()).to_degrees(),
        ..start.config().clone()
    };
    Calibration::new(config).map_err(|e| CalibrateError::NotPhysical(e.to_string()))
}

/// Observations of every shot through `calibration` at `poses`.
fn observe_all(
    shots: &[Shot<'_>],
    calibration: &Calibration,
    poses: &[Pose2<World>],
    field: &Field,
    pass: usize,
    progress: &mut dyn FnMut(Step),
) -> Result<Vec<Observations>, CalibrateError> {
    let view = FieldView::new(calibration, *field);
    shots
        .iter()
        .zip(poses)
        .enumerate()
        .map(|(i, (shot, pose))| {
            progress(Step::Observing {
                pass,
                n: i + 1,
                of: shots.len(),
            });
            let predicted = view.predict(*pose, None);
            let looks =
                Looks::of_frame(shot.frame, calibration, predicted.as_ref(), own_goal(field))
                    .ok_or_else(|| CalibrateError::ModelDoesNotFit {
                        file: shot.file.to_owned(),
                        reason: "no carpet around the robot".into(),
                    })?;
            Ok(observe(shot.frame, annulus(calibration), &looks))
        })
        .collect()
}

/// The pixels along bearing `a` (radians, image angle) from `centre`, at
/// 0.5 px steps from radius `from` towards `to`, each once: the radius of its
/// centre and its colour.
fn ray_pixels<'a>(
    frame: RgbView<'a>,
    centre: ImagePoint,
    a: f64,
    (from, to): (f64, f64),
) -> impl Iterator<Item = (f64, [u8; 3])> + 'a {
    let (s, c) = a.sin_cos();
    let steps = ((to - from).abs() / 0.5) as usize;
    let dir = (to - from).signum();
    let mut last = None;
    (0..=steps).filter_map(move |i| {
        let r = from + dir * 0.5 * i as f64;
        let (u, v) = ((centre.u + r * c).round(), (centre.v + r * s).round());
        if u < 0.0 || v < 0.0 || last == Some((u, v)) {
            return None;
        }
        last = Some((u, v));
        let p = frame.pixel(u as u32, v as u32)?;
        Some(((u - centre.u).hypot(v - centre.v), p))
    })
}

/// How far out along bearing `a` from `centre`, from `from` towards `to`, the
/// first pixel meeting `hit` lies: the radius of that pixel's centre.
fn march(
    frame: RgbView<'_>,
    centre: ImagePoint,
    a: f64,
    span: (f64, f64),
    hit: impl Fn([u8; 3]) -> bool,
) -> Option<f64> {
    ray_pixels(frame, centre, a, span).find_map(|(r, p)| hit(p).then_some(r))
}

/// Quantile `q` of `v` (sorted in place); `None` when empty.
fn quantile_of(v: &mut [f64], q: f64) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let i = ((q * (v.len().max(1) - 1) as f64).round() as usize).min(v.len().checked_sub(1)?);
    Some(v[i])
}

/// The mirror's rim as the vision needs it: the circle about the optical
/// centre that holds every pixel the mirror lights. Per bearing (720) where
/// the image falls to half its brightness just inside ([`rim_along`]), the
/// outermost over all frames (a robot or a pole base near the rim darkens a
/// bearing in one frame, not in all); those radii fitted as a circle seen
/// from `centre` ([`RimCircle`]). The rim's own centre is the optical
/// centre only as well as the fit found that (to a tenth of a pixel), and
/// not at all on a mirror mounted off the camera's axis: the median radius
/// about `centre` left the lit ring on the far side out of the vision's
/// annulus (on the rational mirror most of the own goal's misses,
/// docs/vision.md). `None` when fewer than half the bearings find the rim.
fn measured_rim(shots: &[Shot<'_>], centre: ImagePoint, limit: f64) -> Option<RimCircle> {
    let radii: Vec<(f64, f64)> = (0..720)
        .filter_map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 720.0;
            shots
                .iter()
                .filter_map(|s| rim_along(s.frame, centre, a, limit + 8.0))
                .reduce(f64::max)
                .map(|r| (a, r))
        })
        .collect();
    if radii.len() < 360 {
        return None;
    }
    RimCircle::fit(&radii)
}

/// The rim's circle as seen from the optical centre: at bearing θ its
/// radius about that centre is close to `radius_px + offset_px·cos(θ − θ₀)`,
/// θ₀ the bearing of the circle's own centre (the offset small beside the
/// radius).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RimCircle {
    /// Its radius, pixels.
    pub radius_px: f64,
    /// How far its centre lies from the optical centre, pixels.
    pub offset_px: f64,
}

impl RimCircle {
    /// Least squares of r = R + a·cos θ + b·sin θ over `(θ, r)`, refitted
    /// once without the bearings more than 4 robust σ off (a bearing dark in
    /// every frame); `None` when singular.
    fn fit(radii: &[(f64, f64)]) -> Option<Self> {
        let solve = |pts: &[&(f64, f64)]| {
            let mut n = nalgebra::Matrix3::<f64>::zeros();
            let mut y = nalgebra::Vector3::<f64>::zeros();
            for &&(a, r) in pts {
                let row = nalgebra::Vector3::new(1.0, a.cos(), a.sin());
                n += row * row.transpose();
                y += row * r;
            }
            n.lu().solve(&y)
        };
        let all: Vec<&(f64, f64)> = radii.iter().collect();
        let x = solve(&all)?;
        let off = |&(a, r): &(f64, f64)| r - x[0] - x[1] * a.cos() - x[2] * a.sin();
        let scale = fit::robust_scale(radii.iter().map(off));
        let kept: Vec<&(f64, f64)> = radii
            .iter()
            .filter(|p| off(p).abs() <= 4.0 * scale)
            .collect();
        let x = solve(&kept)?;
        Some(Self {
            radius_px: x[0],
            offset_px: x[1].hypot(x[2]),
        })
    }

    /// The radius about the optical centre that holds the whole circle.
    #[must_use]
    pub fn enclosing_px(&self) -> f64 {
        self.radius_px + self.offset_px
    }
}

/// How far inside the outermost lit pixel the level the rim halves is read, pixels.
const RIM_LEVEL_DEPTH_PX: f64 = 3.0;

/// Along bearing `a` (image angle) from `centre`, inwards from radius `from`:
/// the radius where the brightness (channel sum) crosses half the level
/// `RIM_LEVEL_DEPTH_PX` inside the outermost lit pixel, interpolated between
/// the two pixels around the crossing. The rim is a step from the mirror's
/// light to the dark beyond, blurred: its half level lies where the step
/// does, whatever the light (the outermost lit pixel alone lay half a pixel
/// inside on a dim venue and half a pixel beyond on a bright one, where the
/// blur lights the first dark pixel; the vision classifies the pixels whose
/// centre lies within the rim, and the mirror's last ring is where the far
/// goal is a sliver). `None` when nothing is lit.
fn rim_along(frame: RgbView<'_>, centre: ImagePoint, a: f64, from: f64) -> Option<f64> {
    let samples: Vec<(f64, f64)> = ray_pixels(frame, centre, a, (from, 0.0))
        .map(|(r, p)| (r, p.iter().map(|x| f64::from(*x)).sum()))
        .collect();
    let lit = samples.iter().position(|&(_, b)| b > 60.0)?;
    let edge = samples[lit].0;
    let (_, level) = *samples[lit..]
        .iter()
        .find(|&&(r, _)| r <= edge - RIM_LEVEL_DEPTH_PX)?;
    let half = level / 2.0;
    let k = samples.iter().position(|&(_, b)| b >= half)?;
    let (r1, b1) = samples[k];
    Some(match k.checked_sub(1).map(|j| samples[j]) {
        Some((r0, b0)) if b1 > b0 => r0 + (half - b0) / (b1 - b0) * (r1 - r0),
        _ => r1,
    })
}

/// The own body: per bearing (720) the innermost pixel that looks like the
/// carpet or a line in any frame (the robot stood on carpet somewhere), the
/// median over bearings (a bearing where every frame has a robot or the goal
/// right beside the body counts little), less half a pixel: the body's edge
/// lies between that pixel's centre and its inner neighbour's, as the
/// renderer's and the localizer's ρ_body (which samples from a pixel beyond
/// it). `None` when fewer than half the bearings find the floor before
/// `limit`.
fn measured_body(
    shots: &[Shot<'_>],
    looks: &[Looks],
    centre: ImagePoint,
    limit: f64,
) -> Option<f64> {
    let mut radii: Vec<f64> = (0..720)
        .filter_map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 720.0;
            shots
                .iter()
                .zip(looks)
                .filter_map(|(s, l)| {
                    march(s.frame, centre, a, (2.0, limit), |p| {
                        let c = [f32::from(p[0]), f32::from(p[1]), f32::from(p[2])];
                        l.is_carpet(c) || l.is_bright(c)
                    })
                })
                .reduce(f64::min)
        })
        .collect();
    if radii.len() < 360 {
        return None;
    }
    quantile_of(&mut radii, 0.5).map(|r| r - 0.5)
}

/// One mirroring's fit: the start with that mirroring, the frames' points and
/// the solution.
type Hypothesis = (Calibration, Vec<FrameData>, Solved);

/// The frames' points for the fit.
fn frame_data(obs: &[Observations], placed: &[Pose2<World>]) -> Vec<FrameData> {
    obs.iter()
        .zip(placed)
        .map(|(o, p)| FrameData::new(o, *p))
        .collect()
}

/// The first round for one mirroring: points found through the start, fitted
/// near (out to `NEAR_M`) then on all of them.
fn first_round(
    shots: &[Shot<'_>],
    start: &Calibration,
    mirrored: bool,
    field: &Field,
    model: &Model,
    progress: &mut dyn FnMut(Step),
) -> Result<Hypothesis, CalibrateError> {
    let start = Calibration::new(CalibrationConfig {
        mirrored,
        ..start.config().clone()
    })
    .map_err(|e| CalibrateError::NotPhysical(e.to_string()))?;
    let placed: Vec<Pose2<World>> = shots.iter().map(|s| s.placed).collect();
    let obs = observe_all(shots, &start, &placed, field, 1, progress)?;
    let frames = frame_data(&obs, &placed);
    let g = Geometry::new(&start, mirrored);
    let prior = Params::start(&start, &frames);
    progress(Step::Fitting { pass: 1, mirrored });
    let coarse = fit::fit(
        &g,
        model,
        &frames,
        &prior,
        prior.clone(),
        Some(NEAR_M),
        FIRST_PASSES,
    );
    let first = fit::fit(
        &g,
        model,
        &frames,
        &prior,
        coarse.params,
        None,
        FIRST_PASSES,
    );
    Ok((start, frames, first))
}

/// The second round: the points found again through the first fit (scans
/// about the fitted centre, the goal where the fitted model puts it), fitted
/// from it.
fn second_round(
    shots: &[Shot<'_>],
    first: Hypothesis,
    field: &Field,
    model: &Model,
    progress: &mut dyn FnMut(Step),
) -> Result<Hypothesis, CalibrateError> {
    let (start, frames, solved) = first;
    let mirrored = start.config().mirrored;
    let g = Geometry::new(&start, mirrored);
    let round = calibration_of(&g, &solved.params, None, start.rim_radius_px())?;
    let poses: Vec<Pose2<World>> = (0..frames.len()).map(|f| solved.params.pose(f)).collect();
    let placed: Vec<Pose2<World>> = frames.iter().map(|f| f.placed).collect();
    let obs = observe_all(shots, &round, &poses, field, 2, progress)?;
    let frames = frame_data(&obs, &placed);
    let prior = Params::start(&start, &frames);
    progress(Step::Fitting { pass: 2, mirrored });
    let solved = fit::fit(
        &g,
        model,
        &frames,
        &prior,
        solved.params,
        None,
        FINAL_PASSES,
    );
    Ok((start, frames, solved))
}

/// Which mirroring: both scored on the points both found, at the better one's
/// noise scale; the winner and its margin over the other (and both scores).
fn choose(model: &Model, a: Hypothesis, b: Hypothesis) -> (Hypothesis, (f64, f64, f64)) {
    let all: Vec<FrameData> =
        a.1.iter()
            .zip(&b.1)
            .map(|(fa, fb)| FrameData {
                points: fa.points.iter().chain(&fb.points).copied().collect(),
                placed: fa.placed,
            })
            .collect();
    let noise = |h: &Hypothesis| {
        let g = Geometry::new(&h.0, h.0.config().mirrored);
        fit::robust_scale(
            fit::residuals_px(&g, model, &h.1, &h.2.params)
                .iter()
                .flatten()
                .map(|r| r.0),
        )
    };
    let sigma = noise(&a).min(noise(&b));
    let score = |h: &Hypothesis| {
        let g = Geometry::new(&h.0, h.0.config().mirrored);
        let prior = Params::start(&h.0, &all);
        fit::score(&g, model, &all, &prior, &h.2.params, sigma)
    };
    let (sa, sb) = (score(&a), score(&b));
    if sa <= sb {
        (a, (sb - sa, sa, sb))
    } else {
        (b, (sa - sb, sa, sb))
    }
}

/// Checks the shots before any fitting.
fn check_shots(
    shots: &[Shot<'_>],
    start: &Calibration,
    field: &Field,
) -> Result<(), CalibrateError> {
    if !(MIN_FRAMES..=MAX_FRAMES).contains(&shots.len()) {
        return Err(CalibrateError::TooFewFrames { found: shots.len() });
    }
    for s in shots {
        let p = s.placed.position;
        if !s.placed.is_finite() || !field.within_margin(p, SPOT_MARGIN_M) {
            return Err(CalibrateError::PoseOffField {
                file: s.file.to_owned(),
                x: p.x,
                y: p.y,
            });
        }
        start
            .check_size(s.frame.size())
            .map_err(|size| CalibrateError::WrongSize {
                file: s.file.to_owned(),
                size,
            })?;
    }
    Ok(())
}

/// Each frame's report; a named error for the first frame the model does not
/// fit (too few line points, too few inliers, or the robot not where it was
/// placed). Also the residuals' robust scale.
fn frame_reports(
    g: &Geometry<'_>,
    model: &Model,
    frames: &[FrameData],
    solved: &Solved,
    shots: &[Shot<'_>],
) -> Result<(Vec<FrameReport>, f64), CalibrateError> {
    let x = &solved.params;
    let res = fit::residuals_px(g, model, frames, x);
    let noise = fit::robust_scale(res.iter().flatten().map(|r| r.0));
    let cov = &solved.covariance;
    let sd = |i: usize| cov[(i, i)].max(0.0).sqrt();
    let mut reports = Vec::with_capacity(frames.len());
    for (f, (frame, shot)) in frames.iter().zip(shots).enumerate() {
        let pose = x.pose(f);
        let kinds = |k: Kind| frame.points.iter().filter(|p| p.1 == k).count();
        let points = [kinds(Kind::Line), kinds(Kind::Foot), kinds(Kind::Edge)];
        let inl: Vec<f64> = res[f]
            .iter()
            .map(|r| r.0)
            .filter(|r| fit::inlier(r / noise))
            .collect();
        let rms = (inl.iter().map(|r| r * r).sum::<f64>() / inl.len().max(1) as f64).sqrt();
        let moved = (
            pose.position.distance(shot.placed.position),
            normalize_angle(pose.heading() - shot.placed.heading()).abs(),
        );
        let i = Params::pose_index(f);
        let report = FrameReport {
            file: shot.file.to_owned(),
            pose,
            pose_sigma: [sd(i), sd(i + 1), sd(i + 2)],
            moved,
            points,
            inliers: inl.len(),
            rms_px: rms,
        };
        let total = frame.points.len().max(1);
        let share = inl.len() as f64 / total as f64;
        let bad = |reason: String| {
            Err(CalibrateError::ModelDoesNotFit {
                file: shot.file.to_owned(),
                reason,
            })
        };
        if points[0] < MIN_LINE_POINTS {
            return bad(format!(
                "{} line points found, at least {MIN_LINE_POINTS} are needed (is the carpet in view, the lines white?)",
                points[0]
            ));
        }
        if share < MIN_INLIER_SHARE {
            return bad(format!(
                "only {:.0} % of its {total} points lie within 3 σ of the model (robot elsewhere than its spot, or something on the field?)",
                100.0 * share
            ));
        }
        if moved.0 > MAX_MOVE_M || moved.1 > MAX_TURN_RAD {
            return bad(format!(
                "the fit puts the robot {:.2} m and {:.1}° from its spot: it was not placed there",
                moved.0,
                moved.1.to_degrees()
            ));
        }
        reports.push(report);
    }
    Ok((reports, noise))
}

/// Fits the geometry of `start`'s camera from `shots`.
pub fn fit_geometry(
    shots: &[Shot<'_>],
    start: &Calibration,
    field: &Field,
    progress: &mut dyn FnMut(Step),
) -> Result<GeometryFit, CalibrateError> {
    check_shots(shots, start, field)?;
    let model = Model::new(field);
    let stated = start.config().mirrored;
    // Both mirrorings get a first round; the better goes on to the second.
    let a = first_round(shots, start, stated, field, &model, progress);
    let b = first_round(shots, start, !stated, field, &model, progress);
    let (winner, margin) = match (a, b) {
        (Ok(a), Ok(b)) => choose(&model, a, b),
        (Ok(a), Err(_)) => (a, (f64::INFINITY, 0.0, f64::INFINITY)),
        (Err(_), Ok(b)) => (b, (f64::INFINITY, f64::INFINITY, 0.0)),
        (Err(e), Err(_)) => return Err(e),
    };
    {
        let (start, frames, solved) = &winner;
        let g = Geometry::new(start, start.config().mirrored);
        frame_reports(&g, &model, frames, solved, shots)?;
    }
    let (start, frames, solved) = second_round(shots, winner, field, &model, progress)?;
    let mirrored = start.config().mirrored;
    let (margin, score_stated, score_other) = margin;
    if margin < MIRROR_MARGIN {
        let (m, p) = if stated {
            (score_stated, score_other)
        } else {
            (score_other, score_stated)
        };
        return Err(CalibrateError::MirroringUndetermined {
            mirrored: m,
            plain: p,
        });
    }
    let g = Geometry::new(&start, mirrored);
    let x = &solved.params;
    // A frame the model does not fit is named before its data can bend the
    // table out of shape.
    let (reports, noise) = frame_reports(&g, &model, &frames, &solved, shots)?;
    let rim_limit = start.rim_radius_px() + 10.0;
    let rim_circle = measured_rim(shots, x.centre(), rim_limit);
    let rim = rim_circle.map_or(rim_limit, |c| c.enclosing_px().min(rim_limit));
    let looks: Vec<Looks> = shots
        .iter()
        .filter_map(|s| Looks::of_frame(s.frame, &start, None, own_goal(field)))
        .collect();
    let moved = (x.centre().u - start.centre().u).hypot(x.centre().v - start.centre().v);
    let body = (looks.len() == shots.len())
        .then(|| {
            measured_body(
                shots,
                &looks,
                x.centre(),
                start.body_radius_px() + moved + 10.0,
            )
        })
        .flatten();
    let calibration = calibration_of(&g, x, body, rim)?;
    let cov = &solved.covariance;
    let sd = |i: usize| cov[(i, i)].max(0.0).sqrt();
    let table = table_figures(&g, x, cov, &calibration);
    Ok(GeometryFit {
        centre: [
            Figure {
                value: x.0[0],
                sigma: sd(0),
            },
            Figure {
                value: x.0[1],
                sigma: sd(1),
            },
        ],
        rotation_deg: Figure {
            value: normalize_angle(x.rotation_rad()).to_degrees(),
            sigma: sd(2).to_degrees(),
        },
        mirrored: (mirrored, margin),
        table,
        noise_px: noise,
        frames: reports,
        rim: rim_circle,
        calibration,
    })
}

/// The fitted table's factor over the start at 0.5, 1, 2, 3, 4 and 5 m.
fn table_figures(
    g: &Geometry<'_>,
    x: &Params,
    cov: &nalgebra::DMatrix<f64>,
    fitted: &Calibration,
) -> Vec<TableFigure> {
    [0.5, 1.0, 2.0, 3.0, 4.0, 5.0]
        .iter()
        .filter_map(|&d| {
            let rho = fitted.radius_at_distance(d)?;
            let (s, _, basis) = g.correction(x.knots(), rho);
            let mut var = 0.0;
            for a in 0..KNOTS {
                for b in 0..KNOTS {
                    var += basis[a] * basis[b] * cov[(3 + a, 3 + b)];
                }
            }
            Some(TableFigure {
                distance_m: d,
                radius_px: rho,
                factor: Figure {
                    value: s.exp(),
                    sigma: s.exp() * var.max(0.0).sqrt(),
                },
            })
        })
        .collect()
}

/// Fits the whole calibration: the geometry, then the colours.
pub fn calibrate(
    shots: &[Shot<'_>],
    start: &CameraCalibration,
    field: &Field,
    progress: &mut dyn FnMut(Step),
) -> Result<(GeometryFit, CameraCalibration, crate::colours::ColourFit), CalibrateError> {
    let geometry = fit_geometry(shots, &start.geometry, field, progress)?;
    progress(Step::Colours);
    let poses: Vec<Pose2<World>> = geometry.frames.iter().map(|f| f.pose).collect();
    let colours = crate::colours::fit_colours(
        shots,
        &geometry.calibration,
        &poses,
        field,
        start.colours.unwrap_or_default(),
    );
    let camera = CameraCalibration {
        geometry: geometry.calibration.clone(),
        colours: Some(colours.thresholds),
    };
    Ok((geometry, camera, colours))
}

#[cfg(test)]
mod tests {
    use super::RimCircle;

    #[test]
    fn a_rim_off_the_optical_centre_is_held_whole() {
        // A rim of 235 px whose centre lies 1.5 px from the optical centre,
        // seen along 720 bearings, 20 of them dark in every frame.
        let (radius, d, towards) = (235.0_f64, 1.5_f64, 2.0_f64);
        let radii: Vec<(f64, f64)> = (0..720)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 720.0;
                let s = (a - towards).sin();
                let r = d * (a - towards).cos() + (radius * radius - d * d * s * s).sqrt();
                (a, if k % 36 == 0 { r - 30.0 } else { r })
            })
            .collect();
        let c = RimCircle::fit(&radii).unwrap();
        assert!((c.radius_px - radius).abs() < 0.01, "{c:?}");
        assert!((c.offset_px - d).abs() < 0.01, "{c:?}");
        let farthest = radii.iter().map(|p| p.1).fold(0.0, f64::max);
        assert!(
            c.enclosing_px() >= farthest - 0.01,
            "{c:?} against {farthest}"
        );
    }
}
