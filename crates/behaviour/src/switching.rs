//! The behaviour machine's state across cycles: the running behaviour, a switch
//! held back by the report's blackboard delay, and what a switch resets.

use field::{Goal, Pose2};
use messages::{Behaviour, PredicateSet, SwitchRecord};

use crate::config::{GoalkeeperConfig, Improvements};
use crate::machine::{Decision, resets};

/// The running behaviour and the state bound to it.
#[derive(Clone, Copy, Debug)]
pub struct Switching {
    /// The running behaviour.
    pub behaviour: Behaviour,
    /// The last switch (this cycle or earlier).
    pub last_switch: Option<SwitchRecord>,
    /// A decided switch held back by `switch_delay_cycles`: target and cycles waited.
    pub pending: Option<(Behaviour, u32)>,
    /// The running behaviour reported success (a kick made, a localization done).
    pub success: bool,
    /// Cycles since the last self-localization (`countLocalize`).
    pub localize_count: u32,
    /// InterceptBall's defending line, fixed on entry (goal frame y), m.
    pub entry_line_y_m: f64,
    /// When SelfLocalize was entered, s.
    pub localize_since_s: f64,
}

impl Switching {
    /// The initial state of `config`'s machine.
    #[must_use]
    pub const fn new(config: &GoalkeeperConfig) -> Self {
        Self {
            behaviour: config.machine.initial(),
            last_switch: None,
            pending: None,
            success: false,
            localize_count: 0,
            entry_line_y_m: config.line.line_y_m,
            localize_since_s: 0.0,
        }
    }

    /// This cycle's decision on `predicates`, held back while the blackboard delay
    /// runs (the second value: true while held); a switch that takes effect
    /// resets what it resets ([`resets`]) and enters its target.
    pub fn decide(
        &mut self,
        config: &GoalkeeperConfig,
        predicates: PredicateSet,
        keeper: Pose2<Goal>,
        time_s: f64,
    ) -> (Decision, bool) {
        let mut decision = config.machine.decide(self.behaviour, predicates);
        let held = self.hold(&mut decision, config.switch_delay_cycles);
        if let Some((from, event, to)) = decision.last_switch {
            let r = resets(self.behaviour, to);
            if r.localize_count {
                self.localize_count = 0;
            }
            if r.success {
                self.success = false;
            }
            self.enter(to, keeper, time_s, &config.improvements);
            self.last_switch = Some(SwitchRecord {
                time_s,
                from,
                to,
                event,
            });
        }
        self.behaviour = decision.behaviour;
        (decision, held)
    }

    /// Counts the cycle for `countLocalize` (not while self-localizing).
    pub fn end_cycle(&mut self) {
        if self.behaviour != Behaviour::SelfLocalize {
            self.localize_count = self.localize_count.saturating_add(1);
        }
    }

    /// The report's blackboard delay: a switch takes effect only after the machine
    /// has wanted it for `delay` more cycles, the keeper standing still meanwhile.
    /// Returns true while a switch is held back (0 cycles: never).
    fn hold(&mut self, decision: &mut Decision, delay: u32) -> bool {
        if decision.switches == 0 || delay == 0 {
            self.pending = None;
            return false;
        }
        let waited = match self.pending {
            Some((to, n)) if to == decision.behaviour => n + 1,
            _ => 1,
        };
        if waited > delay {
            self.pending = None;
            return false;
        }
        self.pending = Some((decision.behaviour, waited));
        *decision = Decision {
            behaviour: self.behaviour,
            last_switch: None,
            switches: 0,
            predicates: decision.predicates,
        };
        true
    }

    /// What entering `behaviour` fixes: InterceptBall its defending line at the
    /// keeper's (predicted) position, SelfLocalize its start time.
    fn enter(
        &mut self,
        behaviour: Behaviour,
        keeper: Pose2<Goal>,
        time_s: f64,
        imp: &Improvements,
    ) {
        match behaviour {
            Behaviour::InterceptBall => {
                self.entry_line_y_m = keeper
                    .position
                    .y
                    .clamp(imp.entry_line_min_m, imp.entry_line_max_m);
            }
            Behaviour::SelfLocalize => self.localize_since_s = time_s,
            Behaviour::FollowBall
            | Behaviour::Wait4Ball
            | Behaviour::KickBall
            | Behaviour::Go2Area => {}
        }
    }
}
