//! A driven path for tracking tests: the keeper patrols the arc in front of its
//! goal, dashes out now and then, is kidnapped once (carried 1.4 m
//! without its odometry noticing) and walks back; other robots cross the
//! defensive area. The odometry slips: a scale error, a heading drift per metre,
//! per-step noise, under-reporting during dashes (wheels spinning) and one short
//! outage (untrusted). Seeded: the same spec gives the same path.

use field::{Field, Goal, Point2, Pose2, Vector2, World, angle_difference, normalize_angle};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::OBSTACLE_RADIUS_M;
use crate::scene::{Lighting, Renderer, Scene, SceneError};

/// What to drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SequenceSpec {
    /// Seed of every random choice.
    pub seed: u64,
    /// Frames per second.
    pub rate_hz: f64,
    /// Length, seconds.
    pub duration_s: f64,
    /// Most robots crossing the area (0–this many, drawn once).
    pub max_occluders: usize,
    /// How far the kidnap carries the keeper, metres (0: none).
    pub kidnap_m: f64,
}

impl Default for SequenceSpec {
    fn default() -> Self {
        Self {
            seed: 1,
            rate_hz: 30.0,
            duration_s: 20.0,
            max_occluders: 3,
            kidnap_m: 1.4,
        }
    }
}

/// One frame of the path.
#[derive(Clone, Debug, PartialEq)]
pub struct SequenceFrame {
    /// Time, seconds.
    pub time_s: f64,
    /// Where the keeper is.
    pub truth: Pose2<World>,
    /// What its odometry says (in the odometry frame, which starts at the truth).
    pub odometry: Pose2<World>,
    /// Whether the odometry is trusted on this frame.
    pub odometry_trusted: bool,
    /// Other robots' centres.
    pub obstacles: Vec<Point2<World>>,
    /// True on the first frame after the kidnap.
    pub kidnapped: bool,
}

/// How long the walk back after the kidnap takes, seconds.
const RETURN_S: f64 = 3.0;

/// A robot crossing the area at constant velocity, bouncing off its edges.
#[derive(Clone, Copy, Debug)]
struct Crosser {
    at: Point2<Goal>,
    velocity: Vector2<Goal>,
}

/// The keeper's patrol pose at `t` (goal frame) before any kidnap offset: along
/// an arc of `radius_m` around the goal centre, facing the field with a sway of
/// `sway_rad`, with dashes out towards the field.
/// A dash is (start s, length m).
fn patrol(t: f64, radius_m: f64, sway_rad: f64, dashes: &[(f64, f64)]) -> Pose2<Goal> {
    // ±75° along the arc (at 1.6 m that is beside the post, 0.4 m from the goal
    // line), a full sweep every 8 s.
    let phi = 1.3 * (std::f64::consts::TAU * t / 8.0).sin();
    let mut p = Point2::<Goal>::new(radius_m * phi.sin(), radius_m * phi.cos());
    let out = Vector2::new(phi.sin(), phi.cos());
    for &(start, length) in dashes {
        // 0.6 s out towards the field, 0.6 s back: up to ~2 m/s.
        let u = (t - start) / 1.2;
        if (0.0..1.0).contains(&u) {
            p = p + out * (length * (std::f64::consts::PI * u).sin());
        }
    }
    let heading = std::f64::consts::FRAC_PI_2 + sway_rad * (std::f64::consts::TAU * t / 5.0).sin();
    Pose2::new(p, heading)
}

/// `p` moved out to 0.35 m from a post it is closer to (the body would cut it),
/// and out of the goal.
fn clear_of_posts(mut p: Point2<Goal>, half_width_m: f64) -> Point2<Goal> {
    for post in [
        Point2::<Goal>::new(-half_width_m, 0.0),
        Point2::new(half_width_m, 0.0),
    ] {
        let d = p - post;
        if d.norm() < 0.35 {
            p = post + d * (0.35 / d.norm().max(1e-9));
        }
    }
    Point2::new(p.x, p.y.max(0.05))
}

/// The frames of the path.
#[must_use]
pub fn sequence(field: &Field, spec: &SequenceSpec) -> Vec<SequenceFrame> {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let g2w = field.goal_to_world();
    let half_width = field.config().goal.width_m / 2.0;
    let rate = if spec.rate_hz.is_finite() && spec.rate_hz > 0.0 {
        spec.rate_hz
    } else {
        30.0
    };
    let duration = if spec.duration_s.is_finite() {
        spec.duration_s.clamp(0.0, 600.0)
    } else {
        0.0
    };
    let count = (duration * rate).round() as usize;
    let dt = 1.0 / rate;
    let dashes: Vec<(f64, f64)> = (0..(duration / 6.0).ceil() as usize)
        .map(|k| {
            (
                k as f64 * 6.0 + rng.random_range(1.0..4.0),
                rng.random_range(0.4..0.8),
            )
        })
        .collect();
    // The kidnap: at 55–65 % of the run, carried `kidnap_m` along the goal line
    // (towards the middle when beside it) or away from the goal.
    let kidnap_t = duration * rng.random_range(0.55..0.65);
    let kidnap_dir = rng.random_range(-0.8..0.8f64);
    let kidnap = Vector2::<Goal>::new(kidnap_dir.sin(), kidnap_dir.cos().abs()) * spec.kidnap_m;
    let offset = |t: f64| {
        if spec.kidnap_m <= 0.0 || t < kidnap_t {
            Vector2::zeros()
        } else {
            kidnap * (1.0 - ((t - kidnap_t) / RETURN_S).min(1.0))
        }
    };
    let radius_m = rng.random_range(0.7..1.6);
    let sway_rad = rng.random_range(0.3..1.2);
    let truth_at = |t: f64| {
        let p = patrol(t, radius_m, sway_rad, &dashes);
        Pose2::new(
            clear_of_posts(p.position + offset(t), half_width),
            p.heading(),
        )
    };
    let mut crossers: Vec<Crosser> = (0..rng.random_range(0..=spec.max_occluders))
        .map(|_| Crosser {
            at: Point2::new(rng.random_range(-2.5..2.5), rng.random_range(0.6..3.5)),
            velocity: Vector2::from_angle(rng.random_range(-3.2..3.2)) * rng.random_range(0.3..1.2),
        })
        .collect();
    let noise = Normal::new(0.0, 1.0).unwrap_or_else(|_| unreachable!("σ 1 is valid"));
    // Systematic slip of this run's odometry.
    let scale = 1.0 + rng.random_range(-0.05..0.05);
    let drift_per_m = rng.random_range(-0.03..0.03);
    let outage_t = duration * rng.random_range(0.2..0.4);
    let mut odometry: Pose2<World> = g2w.pose(truth_at(0.0));
    let mut frames = Vec::with_capacity(count);
    let mut previous: Pose2<Goal> = truth_at(0.0);
    for i in 0..count {
        let t = i as f64 * dt;
        let truth = truth_at(t);
        // The wheels see the patrol and the walk back, not the kidnap's jump.
        let kidnapped = spec.kidnap_m > 0.0 && i > 0 && t >= kidnap_t && t - dt < kidnap_t;
        let step = if kidnapped {
            truth.position - previous.position - kidnap
        } else {
            truth.position - previous.position
        };
        let turn = angle_difference(truth.heading(), previous.heading());
        let (s, c) = previous.heading().sin_cos();
        let (fx, fy) = (c * step.x + s * step.y, -s * step.x + c * step.y);
        let d = fx.hypot(fy);
        let dashing = dashes
            .iter()
            .any(|&(start, _)| (start..start + 1.2).contains(&t));
        let spin = if dashing { 0.8 } else { 1.0 };
        let k = scale * spin * (1.0 + 0.05 * noise.sample(&mut rng));
        let (ox, oy) = (fx * k, fy * k);
        let oturn = turn * (1.0 + 0.03 * noise.sample(&mut rng)) + drift_per_m * d;
        let (so, co) = odometry.heading().sin_cos();
        odometry = Pose2::from_xy_heading(
            odometry.position.x + co * ox - so * oy,
            odometry.position.y + so * ox + co * oy,
            normalize_angle(odometry.heading() + oturn),
        );
        for cr in &mut crossers {
            cr.at = cr.at + cr.velocity * dt;
            if cr.at.x.abs() > 2.8 {
                cr.velocity = Vector2::new(-cr.velocity.x, cr.velocity.y);
            }
            if !(0.5..3.8).contains(&cr.at.y) {
                cr.velocity = Vector2::new(cr.velocity.x, -cr.velocity.y);
            }
        }
        // A robot never overlaps the keeper (it would be inside the camera).
        let obstacles = crossers
            .iter()
            .filter(|cr| cr.at.distance(truth.position) > 2.0 * OBSTACLE_RADIUS_M + 0.1)
            .map(|cr| g2w.point(cr.at))
            .collect();
        frames.push(SequenceFrame {
            time_s: t,
            truth: g2w.pose(truth),
            odometry,
            odometry_trusted: !(outage_t..outage_t + 0.3).contains(&t),
            obstacles,
            kidnapped,
        });
        previous = truth;
    }
    frames
}

/// The frames of a path rendered in order under one `lighting` (no ball),
/// frame i as [`Renderer::render_frame`] renders frame i of a series seeded
/// `seed`: what a frame set, a bench and the tracking tests render. Lazy, so a
/// caller can save each frame before the next is drawn.
pub fn render_sequence<'a>(
    renderer: &'a Renderer,
    field: Field,
    frames: &'a [SequenceFrame],
    lighting: &'a Lighting,
    seed: u64,
) -> impl Iterator<Item = Result<image::RgbImage, SceneError>> + 'a {
    frames.iter().enumerate().map(move |(i, f)| {
        let scene = Scene {
            field,
            robot: f.truth,
            obstacles: f.obstacles.clone(),
            ball: None,
        };
        renderer.render_frame(&scene, lighting, seed, i as u64)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_odometry_misses_the_kidnap_and_slips_elsewhere() {
        let field = Field::default();
        let frames = sequence(&field, &SequenceSpec::default());
        assert_eq!(frames.len(), 600);
        let k = frames.iter().position(|f| f.kidnapped).unwrap();
        let jump = frames[k]
            .truth
            .position
            .distance(frames[k - 1].truth.position);
        let odo = frames[k]
            .odometry
            .position
            .distance(frames[k - 1].odometry.position);
        assert!(jump > 1.3, "truth jumps {jump}");
        assert!(odo < 0.15, "odometry moves {odo}");
        // Elsewhere the odometry follows each step to within its slip.
        let mut worst: f64 = 0.0;
        for w in frames.windows(2).filter(|w| !w[1].kidnapped) {
            let (t, o) = (
                w[1].truth.position.distance(w[0].truth.position),
                w[1].odometry.position.distance(w[0].odometry.position),
            );
            worst = worst.max((t - o).abs());
        }
        assert!(worst > 0.0 && worst < 0.05, "largest step mismatch {worst}");
        assert!(frames.iter().any(|f| !f.odometry_trusted));
        // The same spec gives the same path.
        assert_eq!(frames, sequence(&field, &SequenceSpec::default()));
    }
}
