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
}
