//! `shootout shots --series --against-single`: which series shots a keeper
//! loses that it saves alone, and where it stood at their kicks.

use anyhow::Result;
use experiment::{Experiment, SeriesConfig, TracedCycle};
use messages::TrackStatus;
use sim::Outcome;

use crate::shots::each_kick;

/// A kicked ball counts as tracked moving from the first cycle whose
/// confirmed estimate is faster than this, m/s (a ball at rest's estimate
/// stays below the tracker's still speed, 0.5 m/s).
const MOVING_MPS: f64 = 1.0;

/// A shot lost only in series, as the table counts it.
struct Lost {
    off: bool,
    turned: bool,
    drive_goal: bool,
}

/// The index, among `cycles`, of the first whose estimate is a confirmed
/// track faster than [`MOVING_MPS`].
fn tracked_moving<'a>(mut cycles: impl Iterator<Item = &'a TracedCycle>) -> Option<usize> {
    cycles.position(|c| {
        let b = &c.output.trace.ball;
        b.status == TrackStatus::Tracking
            && b.velocity
                .is_some_and(|v| v.velocity_mps.norm() > MOVING_MPS)
    })
}

/// Plays every series and every shot alone, and prints the comparison.
pub fn print(
    exp: &Experiment,
    shots: &[sim::Shot],
    series: &SeriesConfig,
    start: &sim::ArcStart,
) -> Result<()> {
    let (mut kicks, mut only_alone, mut later, mut later_lost) = (0, 0, 0, 0);
    let mut lost = Vec::new();
    // Kicks saved alone that the drive bound saves from the pose at the kick:
    // [turned by at most 0.3 rad, more] × [kicks, goals].
    let mut savable = [[0usize; 2]; 2];
    let not_found = each_kick(
        exp,
        shots,
        series,
        start,
        "--against-single",
        |n, record, at| {
            kicks += 1;
            let (alone, cycles) = exp.trace_shot(&shots[n], n as u64)?;
            let goal = record.result.outcome == Outcome::Goal;
            let goal_alone = alone.result.outcome == Outcome::Goal;
            let after = at.after.iter().take_while(|(i, _)| *i == n).map(|(_, c)| c);
            let is_later = match (tracked_moving(after), tracked_moving(cycles.iter())) {
                (Some(s), Some(a)) => s > a,
                (None, Some(_)) => true,
                _ => false,
            };
            later += usize::from(is_later);
            if goal && !goal_alone {
                later_lost += usize::from(is_later);
                lost.push(Lost {
                    off: at.off_m > 0.1,
                    turned: at.turn_rad > 0.3,
                    drive_goal: record.oracle_drive == Some(false),
                });
            }
            only_alone += usize::from(goal_alone && !goal);
            if !goal_alone && record.oracle_drive == Some(true) {
                let row = &mut savable[usize::from(at.turn_rad > 0.3)];
                row[0] += 1;
                row[1] += usize::from(goal);
            }
            Ok(())
        },
    )?;
    println!(
        "{} kicks but each series' first ({not_found} not found: no cycle with the ball at rest at its kick point)",
        kicks + not_found
    );
    println!(
        "goals only in series {}, only alone {only_alone}",
        lost.len()
    );
    println!("goals only in series, by where the keeper stood at the kick:");
    println!(
        "{:<16} {:>17} {:>17}",
        "", "drive bound goal", "drive bound save"
    );
    for (label, off, turned) in [
        ("in place", false, false),
        ("off only", true, false),
        ("turned only", false, true),
        ("off and turned", true, true),
    ] {
        let count = |drive_goal: bool| {
            lost.iter()
                .filter(|l| l.off == off && l.turned == turned && l.drive_goal == drive_goal)
                .count()
        };
        println!("{label:<16} {:>17} {:>17}", count(true), count(false));
    }
    println!(
        "kicked ball tracked moving on a later cycle than alone: {later} of {kicks} kicks, {later_lost} of the goals only in series"
    );
    let [[level, level_goals], [turned, turned_goals]] = savable;
    println!(
        "saved alone and by the drive bound from the pose at the kick: turned by at most 0.3 rad {level_goals} goals of {level} kicks, turned more {turned_goals} of {turned}"
    );
    Ok(())
}
