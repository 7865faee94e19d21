//! Telemetry: one [`CycleView`] per control cycle, for a viewer on another machine
//! (the report's Relay agent fed an outside game interface the same way).
//!
//! A view is plain data in the world frame (metres, radians, seconds), with
//! names as text, so a viewer needs none of the keeper's crates to draw it. The
//! wire form is postcard, which is not self-describing: it starts with
//! [`WIRE_MAGIC`], and a keeper and a viewer must share this crate's version
//! (a view of another version is refused, not misread). It carries its own
//! geometry (arc, danger zone, defending line) because those move with the
//! keeper's configuration and, for the arc, with the ball.
//!
//! - [`CycleView::to_bytes`]/[`CycleView::from_bytes`]: the wire form (postcard, one
//!   view per UDP datagram: a lost datagram is a dropped view, nothing queues);
//! - [`Latest`]: the hand-off from the control loop to a publisher thread.

mod latest;

pub use latest::{Latest, Offer};
use serde::{Deserialize, Serialize};

/// A point in the world frame, m.
pub type Xy = [f64; 2];

/// Largest encoded view, bytes: fits one UDP datagram with room to spare.
pub const MAX_VIEW_BYTES: usize = 16 * 1024;

/// First bytes of every encoded view: format name and version. Bump the last
/// byte whenever [`CycleView`] changes shape.
pub const WIRE_MAGIC: [u8; 4] = *b"GKT\x02";

/// One control cycle as a viewer draws it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CycleView {
    /// The robot on the team (blackboard id).
    pub robot: u8,
    /// Cycle index since the program started (or in the recording).
    pub cycle: u64,
    /// The keeper's clock (since the last restart), s.
    pub time_s: f64,
    /// The backend's clock, s.
    pub stamp_s: f64,
    /// The field, fixed for a game.
    pub field: FieldView,
    /// The keeper's pose estimate.
    pub keeper: Option<PoseView>,
    /// Teammates' positions from the blackboard.
    pub teammates: Vec<Xy>,
    /// The ball as the keeper's tracker believes it.
    pub ball: Option<BallView>,
    /// Where the ball will roll over the next seconds (tracker's model), from now.
    pub predicted_path: Vec<Xy>,
    /// The arc the keeper tracks: centre (own goal centre), radius and its ends.
    pub arc: ArcView,
    /// The danger zone, as a closed polygon.
    pub danger_zone: Vec<Xy>,
    /// The defending line of InterceptBall, its two ends, when it is fixed.
    pub defending_line: Option<[Xy; 2]>,
    /// Where the keeper means to meet a shot (its Intercept target).
    pub intercept: Option<Xy>,
    /// Where the running task drives to, when it has a point.
    pub target: Option<Xy>,
    /// The commands of this cycle.
    pub command: CommandView,
    /// Behaviour that ran (report names).
    pub behaviour: String,
    /// Primitive task that ran.
    pub task: String,
    /// Predicates that were true.
    pub predicates: Vec<String>,
    /// The last behaviour switch, as `from → to (guard)`.
    pub last_switch: Option<String>,
    /// An input fault this cycle.
    pub fault: Option<String>,
    /// Shot outcomes so far, when the source knows them (a simulated game).
    pub score: Option<Score>,
    /// Devices and safety.
    pub health: HealthView,
    /// The referee, when there is one.
    pub referee: Option<RefereeView>,
}

/// The field's lines, world frame: origin at the centre, +x to the opponent goal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FieldView {
    /// Length (goal line to goal line), m.
    pub length_m: f64,
    /// Width, m.
    pub width_m: f64,
    /// Goal mouth width, m.
    pub goal_width_m: f64,
    /// Goal depth behind the line, m.
    pub goal_depth_m: f64,
    /// Goal area depth from the goal line, m.
    pub goal_area_depth_m: f64,
    /// Goal area width, m.
    pub goal_area_width_m: f64,
    /// Centre circle radius, m.
    pub centre_circle_radius_m: f64,
    /// Ball radius, m.
    pub ball_radius_m: f64,
    /// Keeper body length and width, m (drawn to scale).
    pub keeper_size_m: [f64; 2],
    /// Centre of the own goal mouth.
    pub own_goal_centre: Xy,
}

/// A pose with what is known of its quality.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseView {
    /// Position, m.
    pub position: Xy,
    /// Heading, rad.
    pub heading_rad: f64,
    /// Position standard deviation, m, when the source gives one.
    pub position_std_m: Option<f64>,
    /// Where the pose comes from (`odometry`, `self_localization`, `truth`, `tracking`, `lost`).
    pub source: String,
    /// Time since the source last fixed it, s.
    pub age_s: f64,
    /// Known to be doubtful (a bump, a failed odometry read).
    pub suspect: bool,
}

/// The tracked ball.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BallView {
    /// Position, m.
    pub position: Xy,
    /// Position standard deviation (larger axis), m, when known.
    pub position_std_m: Option<f64>,
    /// Velocity, m/s, when known.
    pub velocity_mps: Option<Xy>,
    /// Velocity standard deviation, m/s, when known.
    pub velocity_std_mps: Option<f64>,
    /// Track status (`tracking`, `coasting`, `tentative`, `lost`).
    pub status: String,
    /// Since the last accepted detection, s.
    pub age_s: f64,
}

/// The tracked arc: points at `radius_m` from `centre` between the two angles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ArcView {
    /// Centre, m.
    pub centre: Xy,
    /// Radius this cycle, m.
    pub radius_m: f64,
    /// Start and end angle in the world frame, rad (counter-clockwise).
    pub angles_rad: [f64; 2],
}

/// The cycle's commands.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CommandView {
    /// Forward speed, m/s.
    pub linear_mps: f64,
    /// Turn rate, rad/s.
    pub angular_radps: f64,
    /// The kicker fires.
    pub kick: bool,
    /// Vision mode for the next frame (`up`, `self`).
    pub vision: String,
}

/// Shot outcomes so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Score {
    /// Saves.
    pub saves: u32,
    /// Goals conceded.
    pub goals: u32,
    /// Shots wide of the goal.
    pub wide: u32,
    /// Shots that stopped or timed out.
    pub stopped: u32,
}

/// Device and safety state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct HealthView {
    /// Odometry answered this cycle.
    pub odometry_ok: bool,
    /// Sonars and bumpers answered this cycle.
    pub ranges_ok: bool,
    /// Frames lost so far (sequence gaps).
    pub dropped_frames: u64,
    /// Watchdog motor stops so far, when the source counts them.
    pub watchdog_stops: Option<u64>,
    /// Motion commands the base refused so far, when the source counts them.
    pub command_failures: Option<u64>,
}

/// The referee's state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RefereeView {
    /// Restarts so far (the shot number in a simulated game).
    pub restarts: u64,
    /// A restart happened just before this cycle.
    pub restart_now: bool,
}

/// A frame that does not decode.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    /// Cut short or corrupt.
    #[error("telemetry view: {0}")]
    Decode(#[from] postcard::Error),
    /// Not a telemetry view, or one of another version.
    #[error("not a telemetry view of this version (expected it to start with {WIRE_MAGIC:?})")]
    Magic,
    /// Too large for one datagram.
    #[error("telemetry view of {0} bytes is over the {MAX_VIEW_BYTES}-byte limit")]
    TooLarge(usize),
}

impl CycleView {
    /// The wire form, appended to `buf` (cleared first; reuse it across views).
    ///
    /// # Errors
    /// A view over [`MAX_VIEW_BYTES`] (a teammate list gone wild).
    pub fn to_bytes(&self, buf: &mut Vec<u8>) -> Result<(), WireError> {
        buf.clear();
        buf.extend_from_slice(&WIRE_MAGIC);
        let bytes = postcard::to_extend(self, std::mem::take(buf))?;
        *buf = bytes;
        if buf.len() > MAX_VIEW_BYTES {
            return Err(WireError::TooLarge(buf.len()));
        }
        Ok(())
    }

    /// Decodes one datagram.
    ///
    /// # Errors
    /// Bytes that are not one view.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, WireError> {
        if bytes.len() > MAX_VIEW_BYTES {
            return Err(WireError::TooLarge(bytes.len()));
        }
        let body = bytes.strip_prefix(&WIRE_MAGIC).ok_or(WireError::Magic)?;
        Ok(postcard::from_bytes(body)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> CycleView {
        CycleView {
            robot: 3,
            cycle: 42,
            time_s: 1.5,
            keeper: Some(PoseView {
                position: [-8.2, 0.3],
                heading_rad: 1.2,
                source: "odometry".into(),
                ..PoseView::default()
            }),
            ball: Some(BallView {
                position: [-5.0, 1.0],
                velocity_mps: Some([-3.0, 0.2]),
                status: "tracking".into(),
                ..BallView::default()
            }),
            predicted_path: vec![[-5.0, 1.0], [-6.0, 1.1]],
            behaviour: "InterceptBall".into(),
            predicates: vec!["ball_in_dangerzone".into()],
            ..CycleView::default()
        }
    }

    #[test]
    fn wire_form_round_trips() {
        let f = sample();
        let mut buf = Vec::new();
        f.to_bytes(&mut buf).unwrap();
        assert_eq!(CycleView::from_bytes(&buf).unwrap(), f);
    }

    #[test]
    fn garbage_and_truncation_are_errors_not_panics() {
        let mut buf = Vec::new();
        sample().to_bytes(&mut buf).unwrap();
        assert!(CycleView::from_bytes(&buf[..buf.len() / 2]).is_err());
        assert!(matches!(
            CycleView::from_bytes(&[0xff; 7]),
            Err(WireError::Magic)
        ));
        // Another version's frame is refused, not misread.
        let mut other = buf.clone();
        other[3] = WIRE_MAGIC[3].wrapping_add(1);
        assert!(matches!(
            CycleView::from_bytes(&other),
            Err(WireError::Magic)
        ));
        assert!(matches!(
            CycleView::from_bytes(&[0; MAX_VIEW_BYTES + 1]),
            Err(WireError::TooLarge(_))
        ));
    }

    #[test]
    fn an_oversized_frame_is_refused_on_encoding() {
        let f = CycleView {
            teammates: vec![[1.0, 2.0]; 2000],
            ..CycleView::default()
        };
        assert!(matches!(
            f.to_bytes(&mut Vec::new()),
            Err(WireError::TooLarge(_))
        ));
    }

    #[test]
    fn json_form_has_the_names_a_page_reads() {
        let v: serde_json::Value = serde_json::to_value(sample()).unwrap();
        assert_eq!(v["keeper"]["position"][0], -8.2);
        assert_eq!(v["ball"]["velocity_mps"][0], -3.0);
        assert_eq!(v["behaviour"], "InterceptBall");
        assert_eq!(v["predicates"][0], "ball_in_dangerzone");
    }
}
