//! The seeded noise of the simulated devices: one stream per shot (seeded from
//! `sim.noise_seed` and the shot's index; a placed ball's from `sim.noise_seed`
//! itself), drawn in step order (odometry slip,
//! the stand-in localization and the opponents seen share it).

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use field::{Goal, Point2, Pose2, Robot, Transform, World};
use messages::{LocalizationReport, OpponentsSeen};
use sim::CameraConfig;

use crate::LocalizationStandIn;

/// A Gaussian sample of standard deviation `sd` (0 when `sd` is not a valid one).
pub(crate) fn gauss(rng: &mut ChaCha8Rng, sd: f64) -> f64 {
    Normal::new(0.0, sd).map_or(0.0, |n| n.sample(rng))
}

/// The stand-in self-localization: the true pose `truth` with seeded noise, or a failure.
pub(crate) fn stand_in_fix(
    l: &LocalizationStandIn,
    truth: Pose2<World>,
    rng: &mut ChaCha8Rng,
) -> LocalizationReport {
    let u: f64 = rand::RngExt::random_range(rng, 0.0..1.0);
    if u < l.failure_probability {
        return LocalizationReport::Failed;
    }
    let dx = gauss(rng, l.position_sd_m);
    let dy = gauss(rng, l.position_sd_m);
    let dh = gauss(rng, l.heading_sd_rad);
    LocalizationReport::Pose(Pose2::from_xy_heading(
        truth.position.x + dx,
        truth.position.y + dy,
        truth.heading() + dh,
    ))
}

/// Other robots (centres, goal frame) as the camera reports them to a keeper at
/// `keeper`: like the ball, each missed with the camera's miss probability and
/// displaced by its distance-dependent noise; robot frame.
pub(crate) fn opponents_seen(
    camera: &CameraConfig,
    robots: impl IntoIterator<Item = Point2<Goal>>,
    keeper: Pose2<Goal>,
    rng: &mut ChaCha8Rng,
) -> OpponentsSeen {
    let to_robot: Transform<Goal, Robot> = keeper.robot_to_frame().inverse();
    let mut seen = OpponentsSeen::default();
    for c in robots {
        let u: f64 = rand::RngExt::random_range(rng, 0.0..1.0);
        if u < camera.miss_probability {
            continue;
        }
        let sd = camera.noise_sd_m + camera.noise_sd_per_m * c.distance(keeper.position);
        let (dx, dy) = (gauss(rng, sd), gauss(rng, sd));
        seen.push(to_robot.point(Point2::new(c.x + dx, c.y + dy)));
    }
    seen
}
