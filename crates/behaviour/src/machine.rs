//! The three behaviour state machines, as data.
//!
//! A machine is a transition function `match (state, event)`. Events are named
//! conditions on the predicates; each cycle the events are tried in
//! [`Event::PRIORITY`] order and the first one with a transition out of the
//! current state fires. The new behaviour is evaluated again at once (a chain of
//! at most [`MAX_CHAIN`] switches), so a switch takes effect in the same cycle and
//! the machine ends every cycle where the same inputs would keep it.
//!
//! State-bound predicates are cleared by a switch ([`after_switch`], from the
//! one definition of what a switch [`resets`]): `success` belongs to the
//! behaviour that raised it, and `countLocalize` restarts around SelfLocalize.
//!
//! - [`MachineKind::ReportOriginal`]: the report's design, Fig. 3.1. The figure is
//!   not in our copy of the report; the transitions are reconstructed from the
//!   text of §3.1–3.2 (documented in `docs/behaviour.md`).
//! - [`MachineKind::ReportImplemented`]: Fig. 3.4 — FollowBall ⇄ InterceptBall on
//!   the danger zone, SelfLocalize when still and `countLocalize ≥ goLocalize`,
//!   always back to InterceptBall.
//! - [`MachineKind::Ours`]: all five behaviours plus SelfLocalize only for a
//!   doubtful pose, and aborted by a shot.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use messages::{Behaviour, Event, Predicate, PredicateSet};

/// Which machine runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MachineKind {
    /// The report's design (Fig. 3.1).
    ReportOriginal,
    /// The report's implementation (Fig. 3.4).
    ReportImplemented,
    /// Ours.
    #[default]
    Ours,
}

/// Longest chain of switches within one cycle (each behaviour at most once).
pub const MAX_CHAIN: usize = Behaviour::ALL.len();

/// The result of one cycle's decision.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Decision {
    /// The behaviour to run this cycle.
    pub behaviour: Behaviour,
    /// The last switch made this cycle: (from, event, to).
    pub last_switch: Option<(Behaviour, Event, Behaviour)>,
    /// Switches made this cycle.
    pub switches: u8,
    /// The predicates after the state-bound ones were cleared by switching.
    pub predicates: PredicateSet,
}

/// What a switch from `from` to `to` resets. Defined here once: the machine
/// clears the matching predicates along a cycle's chain of switches
/// ([`after_switch`]), and the keeper clears its own flag and counter for the
/// cycle's switch as a whole (`switching`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Resets {
    /// `success` belongs to the behaviour that raised it: always cleared.
    pub success: bool,
    /// `countLocalize` restarts when SelfLocalize is entered or left.
    pub localize_count: bool,
}

/// What a switch from `from` to `to` resets.
#[must_use]
pub fn resets(from: Behaviour, to: Behaviour) -> Resets {
    Resets {
        success: true,
        localize_count: from == Behaviour::SelfLocalize || to == Behaviour::SelfLocalize,
    }
}

/// Predicates after a switch from `from` to `to`: those bound to what the
/// switch [`resets`] are cleared (`success`, `localize_due`).
#[must_use]
pub fn after_switch(p: PredicateSet, from: Behaviour, to: Behaviour) -> PredicateSet {
    let r = resets(from, to);
    let p = if r.success {
        p.with(Predicate::Success, false)
    } else {
        p
    };
    if r.localize_count {
        p.with(Predicate::LocalizeDue, false)
    } else {
        p
    }
}

impl MachineKind {
    /// All machines.
    pub const ALL: [Self; 3] = [Self::ReportOriginal, Self::ReportImplemented, Self::Ours];

    /// A short name.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::ReportOriginal => "report_original",
            Self::ReportImplemented => "report_implemented",
            Self::Ours => "ours",
        }
    }

    /// The initial behaviour.
    #[must_use]
    pub const fn initial(self) -> Behaviour {
        Behaviour::FollowBall
    }

    /// The behaviours this machine has.
    #[must_use]
    pub fn states(self) -> &'static [Behaviour] {
        use Behaviour::*;
        match self {
            Self::ReportOriginal => &[FollowBall, InterceptBall, Wait4Ball, KickBall, Go2Area],
            Self::ReportImplemented => &[FollowBall, InterceptBall, SelfLocalize],
            Self::Ours => &Behaviour::ALL,
        }
    }

    /// The transition function: where `event` takes `state`, if anywhere.
    #[must_use]
    pub const fn next(self, state: Behaviour, event: Event) -> Option<Behaviour> {
        use Behaviour::*;
        use Event as E;
        match self {
            Self::ReportOriginal => match (state, event) {
                (FollowBall | InterceptBall | Wait4Ball | KickBall, E::GkFarGoal) => Some(Go2Area),
                (FollowBall | InterceptBall, E::BallInFront) => Some(KickBall),
                (FollowBall | InterceptBall | KickBall, E::BallLost) => Some(Wait4Ball),
                (FollowBall | Wait4Ball, E::Shot) => Some(InterceptBall),
                (InterceptBall, E::MovingAway | E::NoDanger) => Some(FollowBall),
                (Wait4Ball, E::BallFound) => Some(FollowBall),
                (KickBall, E::Success | E::BallGone) => Some(FollowBall),
                (Go2Area, E::GkNearGoal) => Some(FollowBall),
                _ => None,
            },
            Self::ReportImplemented => match (state, event) {
                (FollowBall, E::Danger) => Some(InterceptBall),
                (InterceptBall, E::NoDanger) => Some(FollowBall),
                (FollowBall | InterceptBall, E::LocalizeDue) => Some(SelfLocalize),
                (SelfLocalize, E::Success) => Some(InterceptBall),
                _ => None,
            },
            Self::Ours => match (state, event) {
                (FollowBall | InterceptBall | Wait4Ball | KickBall | Go2Area, E::PoseLost) => {
                    Some(SelfLocalize)
                }
                (
                    FollowBall | InterceptBall | Wait4Ball | KickBall | SelfLocalize,
                    E::GkFarGoal,
                ) => Some(Go2Area),
                (FollowBall | InterceptBall, E::BallInFront) => Some(KickBall),
                (FollowBall | InterceptBall | KickBall, E::BallLost) => Some(Wait4Ball),
                (FollowBall | Wait4Ball | SelfLocalize, E::Shot) => Some(InterceptBall),
                (FollowBall | Wait4Ball, E::PoseDoubtful) => Some(SelfLocalize),
                (InterceptBall, E::MovingAway | E::NoDanger) => Some(FollowBall),
                (Wait4Ball, E::BallFound) => Some(FollowBall),
                (KickBall, E::Success | E::BallGone) => Some(FollowBall),
                (SelfLocalize, E::Success) => Some(FollowBall),
                (Go2Area, E::GkNearGoal) => Some(FollowBall),
                _ => None,
            },
        }
    }

    /// One step: the first event in priority order that holds and leaves `state`.
    #[must_use]
    pub fn step(self, state: Behaviour, p: PredicateSet) -> Option<(Event, Behaviour)> {
        Event::PRIORITY
            .into_iter()
            .filter(|e| e.holds(p))
            .find_map(|e| self.next(state, e).map(|to| (e, to)))
    }

    /// This cycle's decision: switch until no event leaves the behaviour.
    #[must_use]
    pub fn decide(self, state: Behaviour, predicates: PredicateSet) -> Decision {
        let mut d = Decision {
            behaviour: state,
            last_switch: None,
            switches: 0,
            predicates,
        };
        for _ in 0..MAX_CHAIN {
            let Some((event, to)) = self.step(d.behaviour, d.predicates) else {
                break;
            };
            d.predicates = after_switch(d.predicates, d.behaviour, to);
            d.last_switch = Some((d.behaviour, event, to));
            d.behaviour = to;
            d.switches += 1;
        }
        d
    }

    /// Every transition: (from, event, to), in state then priority order.
    pub fn transitions(self) -> impl Iterator<Item = (Behaviour, Event, Behaviour)> {
        self.states().iter().flat_map(move |&s| {
            Event::PRIORITY
                .into_iter()
                .filter_map(move |e| self.next(s, e).map(|to| (s, e, to)))
        })
    }

    /// The machine as a Mermaid state diagram.
    #[must_use]
    pub fn mermaid(self) -> String {
        let mut out = String::from("stateDiagram-v2\n");
        let _ = writeln!(out, "    [*] --> {}", self.initial().name());
        for (from, e, to) in self.transitions() {
            let _ = writeln!(out, "    {} --> {}: {}", from.name(), to.name(), e.guard());
        }
        out
    }

    /// The machine as a Markdown transition table (priority = order tried).
    #[must_use]
    pub fn transition_table(self) -> String {
        let mut out = String::from("| from | priority | guard | to |\n| --- | --- | --- | --- |\n");
        for (from, e, to) in self.transitions() {
            let prio = Event::PRIORITY.iter().position(|x| *x == e).unwrap_or(0) + 1;
            let _ = writeln!(
                out,
                "| {} | {} | `{}` | {} |",
                from.name(),
                prio,
                e.guard(),
                to.name()
            );
        }
        out
    }
}
