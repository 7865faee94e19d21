//! Vision's side of the cycle: the mode the brain asks for, and one processed frame.

use serde::{Deserialize, Serialize};

use field::{Frame, Point2, Robot, Transform, Vector2};

use crate::{BallSeen, LocalizationReport, Timestamp, TrackedPose};

/// Which camera mode vision should run (the report's vision agent modes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum VisionMode {
    /// Omni-directional camera, ball detection.
    #[default]
    #[serde(rename = "up")]
    Up,
    /// Omni-directional camera, self-localization from the goal posts.
    #[serde(rename = "self")]
    SelfLocalization,
    /// Front camera, ball detection: where the kicker hides the ball from the
    /// omni camera (BLOCK, KICK_BALL; docs/robot.md "The front camera").
    #[serde(rename = "front")]
    Front,
}

/// What vision made of one camera frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VisionFrame {
    /// Frame counter; a gap means frames were dropped.
    pub sequence: u64,
    /// When the exposure happened, on the backend's clock.
    pub captured_at: Timestamp,
    /// The mode the frame was processed in.
    pub mode: VisionMode,
    /// The ball, or `None` when nothing orange was found.
    pub ball: Option<BallSeen>,
    /// In [`VisionMode::SelfLocalization`]: the fix, or why there is none.
    pub localization: Option<LocalizationReport>,
    /// The pose tracker's answer on this frame (every frame, in every mode),
    /// or `None` from a vision without a tracker (the stand-in, a blind camera).
    pub tracked: Option<TrackedPose>,
    /// Other robots seen in this frame (black blobs), robot frame.
    pub opponents: OpponentsSeen,
    /// The emptiest sector around the robot (the report's `emptyspot`), or
    /// `None` from a vision that does not look for it (the stand-in, a blind camera).
    pub free_sector: Option<FreeSector<Robot>>,
}

impl VisionFrame {
    /// A frame in which nothing was seen: no ball, no fix, no track, no
    /// robots, no free sector (a blind camera, a stand-in).
    #[must_use]
    pub fn nothing_seen(sequence: u64, captured_at: Timestamp, mode: VisionMode) -> Self {
        Self {
            sequence,
            captured_at,
            mode,
            ball: None,
            localization: None,
            tracked: None,
            opponents: OpponentsSeen::default(),
            free_sector: None,
        }
    }
}

/// The bearing sector around the robot with the most free green (the
/// report's `emptyspot` mode), its middle direction in frame `F`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct FreeSector<F: Frame> {
    /// The sector's middle direction, a unit vector.
    pub direction: Vector2<F>,
    /// Its width, rad.
    pub width_rad: f64,
    /// The nearest obstacle over its bearings, m (`None`: none in view).
    pub nearest_obstacle_m: Option<f64>,
}

impl<F: Frame> FreeSector<F> {
    /// The same sector seen in frame `To`.
    #[must_use]
    pub fn to_frame<To: Frame>(&self, t: &Transform<F, To>) -> FreeSector<To> {
        FreeSector {
            direction: t.vector(self.direction),
            width_rad: self.width_rad,
            nearest_obstacle_m: self.nearest_obstacle_m,
        }
    }
}

/// At most this many robots are reported per frame (an MSL field holds ten;
/// a keeper sees at most the other nine).
pub const MAX_OPPONENTS: usize = 9;

/// Other robots' centres in frame `F`: a fixed-capacity list, so a frame stays
/// `Copy` and the cycle never allocates for it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Opponents<F: Frame> {
    len: u8,
    centres: [Point2<F>; MAX_OPPONENTS],
}

/// The other robots one frame saw, robot frame.
pub type OpponentsSeen = Opponents<Robot>;

impl<F: Frame> Opponents<F> {
    /// Adds a robot centre; `false` (and nothing added) when the list is full.
    pub fn push(&mut self, centre: Point2<F>) -> bool {
        let Some(slot) = self.centres.get_mut(usize::from(self.len)) else {
            return false;
        };
        *slot = centre;
        self.len += 1;
        true
    }

    /// The robots' centres, in the order they were added.
    #[must_use]
    pub fn as_slice(&self) -> &[Point2<F>] {
        self.centres
            .get(..usize::from(self.len))
            .unwrap_or_default()
    }

    /// How many robots were seen.
    #[must_use]
    pub const fn len(&self) -> usize {
        self.len as usize
    }

    /// No robot was seen.
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_list_refuses_more_and_keeps_what_it_has() {
        let mut seen = OpponentsSeen::default();
        assert!(seen.is_empty());
        for k in 0..MAX_OPPONENTS {
            assert!(seen.push(Point2::new(k as f64, 0.0)));
        }
        assert!(!seen.push(Point2::new(99.0, 0.0)));
        assert_eq!(seen.len(), MAX_OPPONENTS);
        assert_eq!(seen.as_slice()[3], Point2::new(3.0, 0.0));
        assert!(seen.as_slice().iter().all(|p| p.x < 99.0));
    }

    #[test]
    fn a_free_sector_turns_with_the_frame_and_keeps_its_width() {
        let sector = FreeSector::<Robot> {
            direction: Vector2::new(1.0, 0.0),
            width_rad: 0.4,
            nearest_obstacle_m: Some(1.5),
        };
        let to_world =
            field::Pose2::<field::World>::from_xy_heading(3.0, -1.0, 0.5).robot_to_frame();
        let seen = sector.to_frame(&to_world);
        assert!((seen.direction.angle() - 0.5).abs() < 1e-12);
        assert!((seen.direction.norm() - 1.0).abs() < 1e-12);
        assert_eq!((seen.width_rad, seen.nearest_obstacle_m), (0.4, Some(1.5)));
    }
}
