//! The safe start: no wheel moves until the keeper knows where it is (a
//! self-localization fix, an operator-given `start_pose`, or a referee
//! placement) and, when a referee is configured, the referee has said START.
//! STOP holds the keeper still again from the cycle it arrives in, and so
//! does a referee link lost for longer than the grace of its [`LossPolicy`]:
//! play resumes only on the next START. Pure: the loop hands in what happened
//! and applies [`StartGate::hold`].

use std::time::Duration;

use messages::GameEvent;
use serde::{Deserialize, Serialize};

/// What the keeper does when the referee's link is lost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OnLoss {
    /// Hold still once the link has been lost for the grace, until the next START.
    #[default]
    Stop,
    /// Play on as the last command said (the link is only logged).
    PlayOn,
}

/// The referee-loss rule of the safe start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LossPolicy {
    /// Stop or play on.
    pub on_loss: OnLoss,
    /// How long a lost link is tolerated before the keeper stops (a RefBox
    /// restarting, a Wi-Fi hiccup).
    pub grace: Duration,
}

impl LossPolicy {
    /// Stop after 1 s (`[referee]`'s defaults).
    pub const DEFAULT: Self = Self {
        on_loss: OnLoss::Stop,
        grace: Duration::from_secs(1),
    };
}

impl Default for LossPolicy {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why the keeper holds still.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// No pose yet: no self-localization fix and no start pose.
    NoPose,
    /// The referee has not said START (or said STOP since).
    AwaitingStart,
    /// The referee's link has been lost for longer than the grace.
    RefereeLost,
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
            Self::RefereeLost => {
                "the referee's link is lost: holding still until it is back and says START"
            }
        }
    }
}

/// The gate between the behaviour's commands and the wheels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StartGate {
    referee: bool,
    posed: bool,
    started: bool,
    /// The link is lost beyond the grace (under `OnLoss::Stop`).
    lost: bool,
    policy: LossPolicy,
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
            lost: false,
            policy: LossPolicy::DEFAULT,
        }
    }

    /// The same gate with another referee-loss rule.
    #[must_use]
    pub const fn with_loss_policy(mut self, policy: LossPolicy) -> Self {
        self.policy = policy;
        self
    }

    /// The referee's link: lost for `lost_for`, or up (`None`). True when this
    /// stopped play (the keeper was playing and the grace has run out).
    pub fn on_link(&mut self, lost_for: Option<Duration>) -> bool {
        match (self.policy.on_loss, lost_for) {
            (OnLoss::Stop, Some(d)) if d >= self.policy.grace => {
                let stopped = self.started;
                self.started = false;
                self.lost = true;
                stopped
            }
            (_, None) => {
                self.lost = false;
                false
            }
            _ => false,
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
            Some(if self.lost {
                Hold::RefereeLost
            } else {
                Hold::AwaitingStart
            })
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

    #[test]
    fn a_lost_referee_stops_play_after_the_grace_until_the_next_start() {
        let ms = Duration::from_millis;
        let mut g = StartGate::new(true, true);
        g.on_event(&GameEvent::Start);
        assert_eq!(g.hold(), None);
        // A hiccup shorter than the grace changes nothing.
        assert!(!g.on_link(Some(ms(999))));
        assert_eq!(g.hold(), None);
        assert!(!g.on_link(None));
        assert_eq!(g.hold(), None);
        // Lost for the grace: held, and still held when the link is back.
        assert!(g.on_link(Some(ms(1000))));
        assert_eq!(g.hold(), Some(Hold::RefereeLost));
        assert!(!g.on_link(Some(ms(5000))), "stopped once");
        g.on_link(None);
        assert_eq!(g.hold(), Some(Hold::AwaitingStart));
        g.on_event(&GameEvent::Start);
        assert_eq!(g.hold(), None);
        // Playing on: the link is not the gate's business.
        let mut p = StartGate::new(true, true).with_loss_policy(LossPolicy {
            on_loss: OnLoss::PlayOn,
            grace: ms(1000),
        });
        p.on_event(&GameEvent::Start);
        assert!(!p.on_link(Some(ms(60_000))));
        assert_eq!(p.hold(), None);
    }
}
