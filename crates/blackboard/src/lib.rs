//! The robot's blackboard (report §2.2), without the report's threads.
//!
//! Two kinds of entries:
//! - **local** ([`LocalEntry`]): what the robot's own components leave for each
//!   other and for the log — the last odometry and range readings, the vision
//!   mode, the health of each sensor, the behaviour's last trace;
//! - **global** ([`GlobalEntry`]): what teammates need — own pose, ball
//!   estimate, role and behaviour — one entry per robot, newest wins.
//!
//! [`Blackboard`] is the trait; [`InProcess`] keeps everything in memory, and
//! handles made from one [`Team`] share their global entries (teammates in one
//! process, e.g. a simulated team). Global entries encode to compact bytes
//! ([`GlobalEntry::to_bytes`], postcard) so a network transport can carry them
//! later without changing the trait's users.
//!
//! Writes never block on a slow reader for long: the in-process implementation
//! holds its lock only to copy one entry.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use field::{Point2, Pose2, Vector2, World};
use hardware::{Clock, OdometrySample, RangeSample, Timestamp};
use messages::{Behaviour, PoseSource, VisionMode};
use serde::{Deserialize, Serialize};

/// A robot of the team.
pub type RobotId = u8;

/// A robot's role in the team.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Guards the own goal.
    Goalkeeper,
    /// Plays behind the attackers.
    Defender,
    /// Goes for the ball.
    Attacker,
}

/// A robot's belief about its own pose.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseBelief {
    /// The pose, world frame.
    pub pose: Pose2<World>,
    /// Where it comes from.
    pub source: PoseSource,
    /// Time since its source last fixed it, s.
    pub age_s: f64,
}

/// A robot's belief about the ball.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BallBelief {
    /// Position, world frame, m.
    pub position: Point2<World>,
    /// Velocity, world frame, m/s, when known.
    pub velocity_mps: Option<Vector2<World>>,
    /// Time since the ball was last seen, s: at publication in the entry as
    /// published; brought up to the time of reading by a board that knows it.
    pub age_s: f64,
    /// Position standard deviation (the larger axis), m, when known.
    pub spread_m: Option<f64>,
}

/// What one robot tells its teammates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GlobalEntry {
    /// Who.
    pub robot: RobotId,
    /// When, on the publisher's clock.
    pub stamp: Timestamp,
    /// Its pose, if it has one.
    pub pose: Option<PoseBelief>,
    /// Its ball estimate, if it has one.
    pub ball: Option<BallBelief>,
    /// Its role.
    pub role: Role,
    /// The keeper behaviour it runs (a goalkeeper; `None` for other roles).
    pub behaviour: Option<Behaviour>,
}

/// Encoding or decoding an entry failed.
#[derive(Debug, thiserror::Error)]
pub enum BlackboardError {
    /// The bytes are not an entry (truncated, corrupt, another version).
    #[error("blackboard entry does not decode: {0}")]
    Decode(#[source] postcard::Error),
    /// The entry could not be encoded.
    #[error("blackboard entry does not encode: {0}")]
    Encode(#[source] postcard::Error),
    /// A decoded entry holds NaN or infinities.
    #[error("blackboard entry holds a non-finite value")]
    NonFinite,
}

impl GlobalEntry {
    /// This entry `age` later: pose and ball ages grown by it.
    #[must_use]
    pub fn aged(mut self, age: std::time::Duration) -> Self {
        let s = age.as_secs_f64();
        if let Some(p) = &mut self.pose {
            p.age_s += s;
        }
        if let Some(b) = &mut self.ball {
            b.age_s += s;
        }
        self
    }

    /// Compact bytes (postcard) for a network transport.
    ///
    /// # Errors
    /// [`BlackboardError::Encode`] (not expected for these types).
    pub fn to_bytes(&self) -> Result<Vec<u8>, BlackboardError> {
        postcard::to_stdvec(self).map_err(BlackboardError::Encode)
    }

    /// Decodes bytes from [`Self::to_bytes`]; rejects garbage and non-finite values.
    ///
    /// # Errors
    /// [`BlackboardError::Decode`] or [`BlackboardError::NonFinite`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, BlackboardError> {
        let e: Self = postcard::from_bytes(bytes).map_err(BlackboardError::Decode)?;
        let pose_ok = e
            .pose
            .is_none_or(|p| p.pose.is_finite() && p.age_s.is_finite());
        let ball_ok = e.ball.is_none_or(|b| {
            b.position.is_finite()
                && b.age_s.is_finite()
                && b.spread_m.is_none_or(f64::is_finite)
                && b.velocity_mps.is_none_or(Vector2::is_finite)
        });
        if pose_ok && ball_ok {
            Ok(e)
        } else {
            Err(BlackboardError::NonFinite)
        }
    }
}

/// Health of one sensor, as the control cycle sees it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Health {
    /// Answering.
    #[default]
    Ok,
    /// Failed this cycle; the keeper runs without it.
    Failed,
}

/// Health of the robot's sensors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SensorHealth {
    /// Odometry.
    pub odometry: Health,
    /// Sonars and bumpers.
    pub ranges: Health,
    /// Vision.
    pub vision: Health,
}

/// Which local entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum LocalKey {
    /// [`LocalEntry::Odometry`].
    Odometry,
    /// [`LocalEntry::Ranges`].
    Ranges,
    /// [`LocalEntry::VisionMode`].
    VisionMode,
    /// [`LocalEntry::Health`].
    Health,
    /// [`LocalEntry::Trace`].
    Trace,
    /// [`LocalEntry::Opponents`].
    Opponents,
}

/// What the robot's own components leave on the blackboard.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum LocalEntry {
    /// The last odometry reading.
    Odometry(OdometrySample),
    /// The last sonar and bumper reading.
    Ranges(RangeSample),
    /// The vision mode the behaviour asked for.
    VisionMode(VisionMode),
    /// Which sensors answer.
    Health(SensorHealth),
    /// The behaviour's last trace.
    Trace(messages::Trace),
    /// Other robots the last frame saw, world frame.
    Opponents(messages::Opponents<World>),
}

impl LocalEntry {
    /// Its key.
    #[must_use]
    pub const fn key(&self) -> LocalKey {
        match self {
            Self::Odometry(_) => LocalKey::Odometry,
            Self::Ranges(_) => LocalKey::Ranges,
            Self::VisionMode(_) => LocalKey::VisionMode,
            Self::Health(_) => LocalKey::Health,
            Self::Trace(_) => LocalKey::Trace,
            Self::Opponents(_) => LocalKey::Opponents,
        }
    }
}

/// The blackboard as its users see it.
pub trait Blackboard: Send {
    /// This robot.
    fn robot(&self) -> RobotId;

    /// Writes a local entry, replacing the one with the same key.
    fn put_local(&mut self, entry: LocalEntry);

    /// The local entry under `key`, if any.
    fn local(&self, key: LocalKey) -> Option<LocalEntry>;

    /// Publishes this robot's global entry to the team. An entry older than the
    /// one already held for that robot is ignored (out-of-order delivery).
    fn publish(&mut self, entry: GlobalEntry);

    /// The latest global entry of `robot`, unless it is stale. A board that
    /// knows the time of reading brings the entry's ages up to it.
    fn global(&self, robot: RobotId) -> Option<GlobalEntry>;

    /// The teammates' latest global entries (every robot but this one), in
    /// robot order, into `out` (cleared first; reuse it to avoid allocating);
    /// stale ones left out and ages brought up to date as for [`Self::global`].
    fn teammates(&self, out: &mut Vec<GlobalEntry>);
}

/// A boxed board is a board (a board chosen at run time can be wrapped).
impl<B: Blackboard + ?Sized> Blackboard for Box<B> {
    fn robot(&self) -> RobotId {
        (**self).robot()
    }
    fn put_local(&mut self, entry: LocalEntry) {
        (**self).put_local(entry);
    }
    fn local(&self, key: LocalKey) -> Option<LocalEntry> {
        (**self).local(key)
    }
    fn publish(&mut self, entry: GlobalEntry) {
        (**self).publish(entry);
    }
    fn global(&self, robot: RobotId) -> Option<GlobalEntry> {
        (**self).global(robot)
    }
    fn teammates(&self, out: &mut Vec<GlobalEntry>) {
        (**self).teammates(out);
    }
}

type GlobalTable = Arc<Mutex<BTreeMap<RobotId, GlobalEntry>>>;

/// The team's common clock and staleness limit, when its robots share one
/// (a simulated team on the simulator's clock).
#[derive(Clone)]
struct Freshness {
    clock: Arc<dyn Clock>,
    stale: Duration,
}

impl std::fmt::Debug for Freshness {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Freshness")
            .field("stale", &self.stale)
            .finish_non_exhaustive()
    }
}

/// A team's shared global entries, in one process.
#[derive(Clone, Debug, Default)]
pub struct Team {
    global: GlobalTable,
    freshness: Option<Freshness>,
}

impl Team {
    /// An empty team whose entries never go stale and keep their published ages.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty team on a common `clock`: entries are read with their ages
    /// brought up to the clock's time (entry stamps are on the same clock), and
    /// left out once older than `stale`.
    #[must_use]
    pub fn with_clock(clock: Arc<dyn Clock>, stale: Duration) -> Self {
        Self {
            global: GlobalTable::default(),
            freshness: Some(Freshness { clock, stale }),
        }
    }

    /// A blackboard for robot `robot` of this team.
    #[must_use]
    pub fn join(&self, robot: RobotId) -> InProcess {
        InProcess {
            robot,
            local: BTreeMap::new(),
            global: Arc::clone(&self.global),
            freshness: self.freshness.clone(),
        }
    }
}

/// The in-process blackboard: local entries private to this handle, global
/// entries shared with every handle of the same [`Team`].
#[derive(Debug)]
pub struct InProcess {
    robot: RobotId,
    local: BTreeMap<LocalKey, LocalEntry>,
    global: GlobalTable,
    freshness: Option<Freshness>,
}

impl InProcess {
    /// A blackboard for a robot alone in its team.
    #[must_use]
    pub fn alone(robot: RobotId) -> Self {
        Team::new().join(robot)
    }

    /// `e` as of now, or `None` when stale.
    fn fresh(&self, e: GlobalEntry) -> Option<GlobalEntry> {
        let Some(f) = &self.freshness else {
            return Some(e);
        };
        let age = f.clock.now().saturating_since(e.stamp);
        (age <= f.stale).then(|| e.aged(age))
    }
}

impl Blackboard for InProcess {
    fn robot(&self) -> RobotId {
        self.robot
    }

    fn put_local(&mut self, entry: LocalEntry) {
        self.local.insert(entry.key(), entry);
    }

    fn local(&self, key: LocalKey) -> Option<LocalEntry> {
        self.local.get(&key).copied()
    }

    fn publish(&mut self, entry: GlobalEntry) {
        let mut g = self.global.lock().unwrap_or_else(PoisonError::into_inner);
        match g.get(&entry.robot) {
            Some(old) if old.stamp > entry.stamp => {}
            _ => {
                g.insert(entry.robot, entry);
            }
        }
    }

    fn global(&self, robot: RobotId) -> Option<GlobalEntry> {
        let e = {
            let g = self.global.lock().unwrap_or_else(PoisonError::into_inner);
            g.get(&robot).copied()?
        };
        if robot == self.robot {
            Some(e)
        } else {
            self.fresh(e)
        }
    }

    fn teammates(&self, out: &mut Vec<GlobalEntry>) {
        out.clear();
        let g = self.global.lock().unwrap_or_else(PoisonError::into_inner);
        out.extend(
            g.values()
                .filter(|e| e.robot != self.robot)
                .filter_map(|e| self.fresh(*e)),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering};

    /// A clock the test sets, ms.
    struct Manual(AtomicU64);
    impl Clock for Manual {
        fn now(&self) -> Timestamp {
            Timestamp::from_duration(Duration::from_millis(self.0.load(Ordering::Relaxed)))
        }
    }

    #[test]
    fn on_a_common_clock_entries_age_and_go_stale() {
        let clock = Arc::new(Manual(AtomicU64::new(10)));
        let team = Team::with_clock(clock.clone(), Duration::from_millis(500));
        let mut keeper = team.join(1);
        let mut defender = team.join(2);
        defender.publish(entry(2, 10, 1.0));
        keeper.publish(entry(1, 10, 1.0));
        clock.0.store(310, Ordering::Relaxed);
        let seen = keeper.global(2).unwrap();
        assert!((seen.ball.unwrap().age_s - 0.4).abs() < 1e-12);
        assert!((seen.pose.unwrap().age_s - 1.3).abs() < 1e-12);
        clock.0.store(511, Ordering::Relaxed);
        assert_eq!(keeper.global(2), None);
        let mut mates = Vec::new();
        keeper.teammates(&mut mates);
        assert!(mates.is_empty());
        // Its own entry is not a teammate's: never stale, as published.
        assert_eq!(keeper.global(1), Some(entry(1, 10, 1.0)));
    }

    fn entry(robot: RobotId, ms: u64, x: f64) -> GlobalEntry {
        GlobalEntry {
            robot,
            stamp: Timestamp::from_duration(Duration::from_millis(ms)),
            pose: Some(PoseBelief {
                pose: Pose2::from_xy_heading(x, 0.5, 0.1),
                source: PoseSource::Odometry,
                age_s: 1.0,
            }),
            ball: Some(BallBelief {
                position: Point2::new(1.0, -2.0),
                velocity_mps: Some(Vector2::new(-3.0, 0.0)),
                age_s: 0.1,
                spread_m: Some(0.05),
            }),
            role: Role::Goalkeeper,
            behaviour: Some(Behaviour::FollowBall),
        }
    }

    #[test]
    fn teammates_see_global_entries_but_not_local_ones() {
        let team = Team::new();
        let mut keeper = team.join(1);
        let mut striker = team.join(2);
        keeper.publish(entry(1, 10, -4.0));
        striker.publish(GlobalEntry {
            role: Role::Attacker,
            ..entry(2, 12, 1.0)
        });
        keeper.put_local(LocalEntry::VisionMode(VisionMode::SelfLocalization));
        let mut seen = Vec::new();
        striker.teammates(&mut seen);
        assert_eq!(seen, vec![entry(1, 10, -4.0)]);
        keeper.teammates(&mut seen);
        assert_eq!(seen.len(), 1);
        assert_eq!(seen[0].role, Role::Attacker);
        assert_eq!(
            keeper.local(LocalKey::VisionMode),
            Some(LocalEntry::VisionMode(VisionMode::SelfLocalization))
        );
        assert_eq!(striker.local(LocalKey::VisionMode), None);
    }

    #[test]
    fn newest_entry_wins_even_out_of_order() {
        let mut bb = InProcess::alone(1);
        bb.publish(entry(1, 20, 2.0));
        bb.publish(entry(1, 10, 1.0));
        assert_eq!(bb.global(1), Some(entry(1, 20, 2.0)));
        bb.publish(entry(1, 30, 3.0));
        assert_eq!(bb.global(1), Some(entry(1, 30, 3.0)));
    }

    #[test]
    fn global_entries_round_trip_as_bytes_and_garbage_is_rejected() {
        let e = entry(3, 99, -1.5);
        let bytes = e.to_bytes().unwrap();
        assert!(bytes.len() < 100, "{} bytes", bytes.len());
        assert_eq!(GlobalEntry::from_bytes(&bytes).unwrap(), e);
        assert!(GlobalEntry::from_bytes(&bytes[..bytes.len() / 2]).is_err());
        assert!(GlobalEntry::from_bytes(&[0xFF; 7]).is_err());
        let mut bad = e;
        bad.ball = Some(BallBelief {
            age_s: f64::NAN,
            ..e.ball.unwrap()
        });
        let bytes = bad.to_bytes().unwrap();
        assert!(matches!(
            GlobalEntry::from_bytes(&bytes),
            Err(BlackboardError::NonFinite)
        ));
    }

    #[test]
    fn a_local_entry_replaces_the_one_with_its_key() {
        let mut bb = InProcess::alone(1);
        bb.put_local(LocalEntry::Health(SensorHealth::default()));
        let failed = SensorHealth {
            vision: Health::Failed,
            ..SensorHealth::default()
        };
        bb.put_local(LocalEntry::Health(failed));
        assert_eq!(bb.local(LocalKey::Health), Some(LocalEntry::Health(failed)));
        assert_eq!(bb.local(LocalKey::Trace), None);
    }
}
