//! One shot played by the goalkeeper program's control cycle in the simulated
//! robot's world: the same driver of `sim`'s physics as the simulated game.
//!
//! [`play`] reads the world as the robot loop reads a simulated robot's
//! devices — the referee's events, then per frame the odometry and the ranges
//! after it — hands them to [`CycleCore::step`] and applies its commands. So an
//! experiment over a set of shots and a game of the same shots through the
//! robot loop give the same bits (`runtime`'s `game_vs_experiment` test);
//! only the loop's own duties (watchdog, safe start, recording, team) are
//! missing, and in a simulated game none of them changes a command.

use std::time::Duration;

use cycle::{CycleCore, INITIAL_VISION_MODE, Sensed};
use field::{Goal, Point2, Pose2, Robot, Transform, World};
use hardware::Timestamp;
use messages::{BallSeen, CycleOutput, GameEvent, OpponentsSeen, VisionFrame, VisionMode};
use simrobot::SimWorld;

/// Longest wait for a frame: longer than any shot (each ends within
/// `sim::MAX_SHOT_TIME_S`, and then play stops).
const FRAME_WAIT: Duration = Duration::from_secs(60);

/// Plays `world`'s script with `core` deciding until the referee ends it;
/// returns the control cycles run. A restart starts the keeper afresh, as the
/// robot loop does, unless `keep_on_restart` (a keeper that watched the ball
/// before the kick keeps what it saw).
pub fn play(world: &mut SimWorld, core: &mut CycleCore, keep_on_restart: bool) -> u32 {
    let mut cycler = Cycler::new(keep_on_restart);
    let mut cycles = 0;
    while !cycler.ended {
        if cycle_once(world, core, &mut cycler).is_some() {
            cycles += 1;
        }
    }
    cycles
}

/// What [`cycle_once`] carries from one cycle to the next: the vision mode
/// asked for, a restart not yet handed to the keeper, the referee's end.
#[derive(Clone, Copy, Debug)]
pub struct Cycler {
    mode: VisionMode,
    restart: bool,
    keep_on_restart: bool,
    /// The referee ended the game.
    pub ended: bool,
}

impl Cycler {
    /// Before the first cycle; `keep_on_restart` as [`play`]'s.
    #[must_use]
    pub const fn new(keep_on_restart: bool) -> Self {
        Self {
            mode: INITIAL_VISION_MODE,
            restart: false,
            keep_on_restart,
            ended: false,
        }
    }
}

/// The referee's events, then one control cycle on `world`'s next frame, its
/// commands applied; `None` when the game ended or play is stopped (no frame).
pub fn cycle_once(
    world: &mut SimWorld,
    core: &mut CycleCore,
    state: &mut Cycler,
) -> Option<CycleOutput> {
    while let Some(event) = world.poll_event() {
        match event {
            GameEvent::Restart { .. } => {
                state.restart = !state.keep_on_restart;
                state.mode = INITIAL_VISION_MODE;
                // A placed robot stands (the loop stops the base).
                let _ = world.command(kinematics::Twist::ZERO);
            }
            GameEvent::End => {
                state.ended = true;
                return None;
            }
            GameEvent::Start | GameEvent::Stop(_) => {}
        }
    }
    // Between shots the world answers at once that play is stopped.
    let frame = world.next_frame(state.mode, FRAME_WAIT).ok()?;
    let odometry = world.odometry();
    let ranges = world.ranges();
    let sensed = Sensed {
        now: world.now(),
        restart: std::mem::take(&mut state.restart),
        frame,
        odometry: Some(odometry),
        ranges: Some(ranges),
        // No floor mouse: the program's default (`mouse.backend = "none"`).
        floor: None,
        teammates: Vec::new(),
        team_balls: Vec::new(),
    };
    let out = core.step(&sensed);
    // As the base: a non-finite command or pose is refused, not applied.
    let _ = world.command(out.twist);
    if let Some(pose) = out.pose_correction {
        let _ = world.set_odometry(pose);
    }
    state.mode = out.vision;
    Some(out)
}

/// The keeper watches the ball lying at `ball` before the kick, standing at
/// `keeper`: one frame per `period_s` for `duration_s`, each `latency_s` old
/// (no noise), its commands dropped (the experiment starts the shot with it at
/// rest there). So at the kick it has a confirmed track of a still ball, as in
/// a game, instead of starting blind and heading for the field centre
/// (GO_CENTER). Returns the core's clock at the kick: the shot's world starts
/// there ([`SimWorld::starting_at`]).
pub fn warm_up(
    core: &mut CycleCore,
    ball: Point2<Goal>,
    keeper: Pose2<Goal>,
    clip: WarmUp,
) -> Timestamp {
    warm_up_seeing(core, ball, keeper, clip, |_| true)
}

/// [`warm_up`] through a camera that may not show the ball: each frame is
/// taken in the mode the keeper asked for last, and has the ball only when
/// `shows(mode)` (the kicker hides a ball close in front of it from the omni
/// camera; the front camera sees it there: `sim::CameraConfig::shows`).
pub fn warm_up_seeing(
    core: &mut CycleCore,
    ball: Point2<Goal>,
    keeper: Pose2<Goal>,
    clip: WarmUp,
    shows: impl Fn(VisionMode) -> bool,
) -> Timestamp {
    let goal_to_world = core.keeper_config().field.goal_to_world();
    let to_robot: Transform<Goal, Robot> = keeper.robot_to_frame().inverse();
    let pose: Pose2<World> = goal_to_world.pose(keeper);
    let frames = (clip.duration_s / clip.period_s).floor().clamp(0.0, 1e4) as u32;
    let mut mode = INITIAL_VISION_MODE;
    for k in 1..=frames {
        let frame = VisionFrame {
            sequence: u64::from(k),
            captured_at: stamp((f64::from(k) * clip.period_s - clip.latency_s).max(0.0)),
            mode,
            ball: shows(mode).then(|| BallSeen {
                position: to_robot.point(ball),
                velocity_mps: None,
            }),
            localization: None,
            free_sector: None,
            tracked: None,
            opponents: OpponentsSeen::default(),
        };
        mode = core
            .step(&Sensed::standing(
                stamp(f64::from(k) * clip.period_s),
                frame,
                pose,
            ))
            .vision;
    }
    stamp(f64::from(frames) * clip.period_s)
}

/// How long the keeper watches the ball before the kick, and its frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WarmUp {
    /// How long, s.
    pub duration_s: f64,
    /// Frame period, s.
    pub period_s: f64,
    /// Age of each frame, s.
    pub latency_s: f64,
}

/// `t_s` (≥ 0) on the integer-nanosecond clock.
fn stamp(t_s: f64) -> Timestamp {
    Timestamp::from_duration(Duration::try_from_secs_f64(t_s.max(0.0)).unwrap_or(Duration::MAX))
}
