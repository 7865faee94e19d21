//! Properties of the three state machines, checked exhaustively over every
//! consistent predicate set.

use std::collections::{BTreeSet, VecDeque};

use behaviour::machine::{MAX_CHAIN, MachineKind};
use messages::Behaviour;
use messages::{Predicate, PredicateSet};

fn consistent_sets() -> Vec<PredicateSet> {
    (0..1u16 << Predicate::ALL.len())
        .map(PredicateSet::from_bits)
        .filter(|p| p.is_consistent())
        .collect()
}

/// States reachable from `from` in one cycle under some predicate set.
fn successors(m: MachineKind, from: Behaviour, sets: &[PredicateSet]) -> BTreeSet<Behaviour> {
    sets.iter().map(|p| m.decide(from, *p).behaviour).collect()
}

fn reachable(m: MachineKind, from: Behaviour, sets: &[PredicateSet]) -> BTreeSet<Behaviour> {
    let mut seen = BTreeSet::from([from]);
    let mut queue = VecDeque::from([from]);
    while let Some(s) = queue.pop_front() {
        for n in successors(m, s, sets) {
            if seen.insert(n) {
                queue.push_back(n);
            }
        }
    }
    seen
}

#[test]
fn every_state_is_reachable_from_the_initial_one() {
    let sets = consistent_sets();
    for m in MachineKind::ALL {
        let all: BTreeSet<_> = m.states().iter().copied().collect();
        assert_eq!(reachable(m, m.initial(), &sets), all, "{m:?}");
    }
}

#[test]
fn no_state_is_a_dead_end() {
    // From every state some input leads elsewhere, and the initial state can be
    // reached again (the machine is strongly connected).
    let sets = consistent_sets();
    for m in MachineKind::ALL {
        for &s in m.states() {
            let next = successors(m, s, &sets);
            assert!(next.iter().any(|n| *n != s), "{m:?}: {s:?} has no way out");
            assert!(
                reachable(m, s, &sets).contains(&m.initial()),
                "{m:?}: {s:?} never returns"
            );
        }
    }
}

#[test]
fn unchanged_inputs_keep_the_machine_where_it_is() {
    // After one cycle's decision (with its chain of same-cycle switches), the same
    // inputs — with the state-bound predicates the switches cleared — switch nothing.
    let sets = consistent_sets();
    for m in MachineKind::ALL {
        for &s in m.states() {
            for &p in &sets {
                let d = m.decide(s, p);
                assert!(
                    usize::from(d.switches) < MAX_CHAIN,
                    "{m:?}: chain from {s:?} under {p:?}"
                );
                assert!(m.states().contains(&d.behaviour));
                let again = m.decide(d.behaviour, d.predicates);
                assert_eq!(
                    again.switches, 0,
                    "{m:?}: {s:?} -> {:?} -> {:?} under {p:?}",
                    d.behaviour, again.behaviour
                );
            }
        }
    }
}

#[test]
fn implemented_machine_always_returns_to_intercept_ball() {
    let m = MachineKind::ReportImplemented;
    let done = PredicateSet::EMPTY.with(Predicate::Success, true);
    let in_danger = done.with(Predicate::BallInDangerzone, true);
    assert_eq!(
        m.decide(Behaviour::SelfLocalize, in_danger).behaviour,
        Behaviour::InterceptBall
    );
    // Without a ball in danger the chain goes on to FollowBall in the same cycle.
    let d = m.decide(Behaviour::SelfLocalize, done);
    assert_eq!(
        (d.behaviour, d.switches),
        (Behaviour::FollowBall, 2),
        "{d:?}"
    );
    let still_due = PredicateSet::EMPTY
        .with(Predicate::GkStill, true)
        .with(Predicate::LocalizeDue, true);
    assert_eq!(
        m.decide(Behaviour::FollowBall, still_due).behaviour,
        Behaviour::SelfLocalize
    );
    // goLocalize alone, while moving, does not stop the keeper.
    let moving = PredicateSet::EMPTY.with(Predicate::LocalizeDue, true);
    assert_eq!(
        m.decide(Behaviour::FollowBall, moving).behaviour,
        Behaviour::FollowBall
    );
}

#[test]
fn ours_localizes_only_for_a_doubtful_pose_and_never_in_danger() {
    let m = MachineKind::Ours;
    let still_due = PredicateSet::EMPTY
        .with(Predicate::GkStill, true)
        .with(Predicate::LocalizeDue, true);
    assert_eq!(
        m.decide(Behaviour::FollowBall, still_due).behaviour,
        Behaviour::FollowBall
    );
    let doubtful = still_due.with(Predicate::PoseDoubtful, true);
    assert_eq!(
        m.decide(Behaviour::FollowBall, doubtful).behaviour,
        Behaviour::SelfLocalize
    );
    let in_danger = doubtful.with(Predicate::BallInDangerzone, true);
    assert_eq!(
        m.decide(Behaviour::FollowBall, in_danger).behaviour,
        Behaviour::FollowBall
    );
    // A shot aborts a localization in the same cycle.
    let shot = PredicateSet::EMPTY
        .with(Predicate::BallInDangerzone, true)
        .with(Predicate::BallMovingTowardsGoal, true);
    assert_eq!(
        m.decide(Behaviour::SelfLocalize, shot).behaviour,
        Behaviour::InterceptBall
    );
}

#[test]
fn same_cycle_chains() {
    // Wait4Ball sees the ball again as a shot: FollowBall and InterceptBall in one cycle.
    let shot = PredicateSet::EMPTY
        .with(Predicate::BallInDangerzone, true)
        .with(Predicate::BallMovingTowardsGoal, true);
    let d = MachineKind::Ours.decide(Behaviour::Wait4Ball, shot);
    assert_eq!(d.behaviour, Behaviour::InterceptBall);
    assert_eq!(
        d.switches, 1,
        "Wait4Ball goes straight to InterceptBall on a shot"
    );
    let d = MachineKind::ReportOriginal.decide(Behaviour::KickBall, shot);
    assert_eq!((d.behaviour, d.switches), (Behaviour::InterceptBall, 2));
}

#[test]
fn diagrams_name_every_transition() {
    for m in MachineKind::ALL {
        let text = m.mermaid();
        assert!(text.starts_with("stateDiagram-v2\n    [*] --> FollowBall\n"));
        assert_eq!(text.lines().count(), 2 + m.transitions().count());
        let table = m.transition_table();
        assert_eq!(table.lines().count(), 2 + m.transitions().count());
        for s in m.states() {
            assert!(text.contains(s.name()), "{m:?} diagram lacks {s:?}");
        }
    }
}

#[test]
fn docs_hold_the_current_diagrams_and_tables() {
    let docs = include_str!("../../../docs/behaviour.md");
    for m in MachineKind::ALL {
        assert!(
            docs.contains(&m.mermaid()),
            "docs/behaviour.md: regenerate the {m:?} diagram (cargo run -p behaviour --example tables)"
        );
        assert!(
            docs.contains(&m.transition_table()),
            "docs/behaviour.md: regenerate the {m:?} table"
        );
    }
}

/// A lost pose takes every behaviour of ours to SelfLocalize in one switch, and
/// SelfLocalize then leaves only on `success` (the goal-frame events are false
/// while lost, see `predicates::evaluate`): no chain, no oscillation.
#[test]
fn a_lost_pose_stops_every_behaviour_to_look() {
    let lost = PredicateSet::EMPTY.with(Predicate::PoseLost, true);
    for from in Behaviour::ALL {
        let with_ball = lost.with(Predicate::BallInFront, from == Behaviour::KickBall);
        let d = MachineKind::Ours.decide(from, with_ball);
        assert_eq!(d.behaviour, Behaviour::SelfLocalize, "from {from:?}");
        assert_eq!(
            d.switches,
            u8::from(from != Behaviour::SelfLocalize),
            "from {from:?}"
        );
    }
    // The report's machines have no such transition: they stay where they are.
    for m in [MachineKind::ReportOriginal, MachineKind::ReportImplemented] {
        assert_eq!(
            m.decide(Behaviour::FollowBall, lost).behaviour,
            Behaviour::FollowBall
        );
    }
}
