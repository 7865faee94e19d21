//! The safe start: no wheel moves until the keeper knows where it is (a
//! self-localization fix, an operator-given `start_pose`, or a referee
//! placement) and, when a referee is configured, the referee has said START.
//! STOP holds the keeper still again from the cycle it arrives in. Pure: the
//! loop hands in what happened and applies [`StartGate::hold`].

use messages::GameEvent;

/// Why the keeper holds still.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// No pose yet: no self-localization fix and no start pose.
    NoPose,
    /// The referee has not said START (or said STOP since).
    AwaitingStart,
}

impl Hold {
    /// What to tell the operator.
    #[must_use]
    pub const fn reason(self) -> &'static str {
        match self {
            Self::NoPose => {
                "no pose yet: waiting for a self-localization fix (set start_pose to give one)"
            }
            Self::AwaitingStart => "waiting for the referee's START",
        }
    }
}

/// The gate between the behaviour's commands and the wheels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StartGate {
    referee: bool,
    posed: bool,
    started: bool,
}

impl StartGate {
    /// A gate for a run with (or without) a referee, and with `posed` true when
    /// the pose is known from the start (an operator's start pose, or a
    /// ground-truth pose source).
    #[must_use]
    pub const fn new(referee: bool, posed: bool) -> Self {
        Self {
            referee,
            posed,
            started: false,
        }
    }

    /// A referee event.
    pub fn on_event(&mut self, event: &GameEvent) {
        match event {
            // The referee placed the robot and defined its odometry there.
            GameEvent::Restart { .. } => self.posed = true,
            GameEvent::Start => self.started = true,
            GameEvent::Stop(_) => self.started = false,
            GameEvent::End => {}
        }
    }

    /// Self-localization gave a fix.
    pub fn on_fix(&mut self) {
        self.posed = true;
    }

    /// Why the wheels must stay still now, or `None` to let the behaviour drive.
    #[must_use]
    pub const fn hold(&self) -> Option<Hold> {
        if !self.posed {
            Some(Hold::NoPose)
        } else if self.referee && !self.started {
            Some(Hold::AwaitingStart)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use field::Pose2;

    #[test]
    fn needs_a_pose_and_start_and_stop_holds_again() {
        let mut g = StartGate::new(true, false);
        assert_eq!(g.hold(), Some(Hold::NoPose));
        g.on_event(&GameEvent::Start);
        assert_eq!(g.hold(), Some(Hold::NoPose), "START without a pose");
        g.on_fix();
        assert_eq!(g.hold(), None);
        g.on_event(&GameEvent::Stop(messages::StopCause::Stop));
        assert_eq!(g.hold(), Some(Hold::AwaitingStart));
        g.on_event(&GameEvent::Start);
        assert_eq!(g.hold(), None);
    }

    #[test]
    fn without_a_referee_a_pose_is_enough() {
        let mut g = StartGate::new(false, false);
        assert_eq!(g.hold(), Some(Hold::NoPose));
        g.on_event(&GameEvent::Restart {
            placed_at: Pose2::default(),
            number: 1,
        });
        assert_eq!(g.hold(), None);
        assert_eq!(StartGate::new(false, true).hold(), None);
        assert_eq!(StartGate::new(true, true).hold(), Some(Hold::AwaitingStart));
    }
}
