//! The referee's side: game events.

use field::{Pose2, World};
use serde::{Deserialize, Serialize};

/// A game event from the referee (or the simulated game).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum GameEvent {
    /// Play restarts; the robot has been placed at `placed_at` and its odometry
    /// defined there. The keeper starts afresh.
    Restart {
        /// Where the robot stands, world frame.
        placed_at: Pose2<World>,
        /// Counter of restarts (the shot number in a simulated game).
        number: u64,
    },
    /// The game is over: the program may stop.
    End,
    /// The referee's START: play (again).
    Start,
    /// Play is stopped until the next [`GameEvent::Start`]; the keeper holds
    /// still.
    Stop(StopCause),
}

/// Why play stopped: what the referee box said.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopCause {
    /// STOP.
    Stop,
    /// A set piece is being prepared; `ours` when our team takes it.
    SetPiece {
        /// Which set piece.
        kind: SetPiece,
        /// Our team takes it.
        ours: bool,
    },
    /// A dropped ball is being prepared.
    DroppedBall,
    /// Robots are to park (leave the field).
    Park,
    /// A half or the regular time ended.
    EndOfPart,
    /// The game is over (the program keeps running: the next game may follow).
    GameOver,
    /// The referee box reset the game.
    Reset,
}

/// The set pieces of the MSL rules.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SetPiece {
    /// Kick-off.
    KickOff,
    /// Free kick.
    FreeKick,
    /// Goal kick.
    GoalKick,
    /// Throw-in.
    ThrowIn,
    /// Corner kick.
    Corner,
    /// Penalty kick.
    Penalty,
}
