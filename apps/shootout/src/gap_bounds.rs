//! `shootout shots --series --gap-bounds`: whether a series kick was savable
//! from where a keeper could have stood when its ball appeared, told the shot
//! then (the teleported ball: it appears at its kick point `gap_s` before the
//! kick).

use anyhow::Result;
use experiment::{Experiment, SeriesConfig};
use field::{Goal, Point2, Pose2};

use crate::shots::each_kick;

/// Where the bound's keeper stands when the next ball appears, before the
/// poses of `--stand-at`.
const STANDS: [&str; 4] = [
    "where ours stood",
    "on its arc for the ball in play (the middle if in the goal)",
    "at the arc's middle",
    "on its arc for the next ball (a single shot's start)",
];

/// A `--stand-at` pose must lie in front of the goal line, within this many
/// metres of the goal's axis and of the line.
const STAND_AT_MAX_M: [f64; 2] = [4.0, 12.0];

/// Saved and threatening kicks of one row.
#[derive(Clone, Copy, Default)]
struct Tally {
    saved: usize,
    threats: usize,
}

impl Tally {
    fn add(&mut self, verdict: Option<bool>) {
        if let Some(saved) = verdict {
            self.threats += 1;
            self.saved += usize::from(saved);
        }
    }

    fn cell(self) -> String {
        format!(
            "{:>4} of {:>4} ({:5.1} %)",
            self.saved,
            self.threats,
            100.0 * self.saved as f64 / self.threats.max(1) as f64
        )
    }
}

/// The arc pose a single shot of a ball at `ball` starts the keeper on.
fn arc_pose(start: &sim::ArcStart, ball: Point2<Goal>) -> Pose2<Goal> {
    start.for_shot(&sim::Shot {
        start: ball,
        aim_x_m: 0.0,
        speed_mps: 1.0,
    })
}

/// Plays every series and prints, per pose, how many of its kicks the drive
/// bound saves.
///
/// # Errors
/// A series with a rolled-back ball (its ball does not appear at the kick
/// point) or whose body carries its motion (the bounds here start at rest),
/// series of one shot, a bound that cannot be evaluated.
pub fn print(
    exp: &Experiment,
    shots: &[sim::Shot],
    series: &SeriesConfig,
    start: &sim::ArcStart,
    stand_at: &[[f64; 3]],
) -> Result<()> {
    for &[x, y, _] in stand_at {
        anyhow::ensure!(
            x.abs() <= STAND_AT_MAX_M[0] && (0.0..=STAND_AT_MAX_M[1]).contains(&y),
            "--stand-at {x},{y}: off the field (goal frame: |x| at most {} m, y from 0 to {} m)",
            STAND_AT_MAX_M[0],
            STAND_AT_MAX_M[1]
        );
    }
    anyhow::ensure!(
        series.ball_return_mps.is_none(),
        "--gap-bounds is for the teleported ball: with --ball-return-mps the ball is in view before it lies at its kick point"
    );
    anyhow::ensure!(
        !series.carry_motion,
        "--gap-bounds starts its keepers at rest, as the series' own bounds do without --carry-motion"
    );
    // A ball far out on the goal's axis: one inside the arc would pull the
    // start in short of it.
    let middle = arc_pose(start, Point2::new(0.0, 5.0));
    let fixed: Vec<Pose2<Goal>> = stand_at
        .iter()
        .map(|&[x, y, h]| Pose2::from_xy_heading(x, y, h))
        .collect();
    // Per pose: told by the kick's own frames (standing there at the kick),
    // told the whole shot when its ball appeared.
    let mut at_kick = Tally::default();
    let mut rows = vec![[Tally::default(); 2]; STANDS.len() + fixed.len()];
    let not_found = each_kick(
        exp,
        shots,
        series,
        start,
        "--gap-bounds",
        |n, record, at| {
            at_kick.add(record.oracle_drive);
            // The first cycle with the next ball in view (the kick's own if the
            // gap had no other), and the last before it.
            let k = at
                .before
                .iter()
                .position(|(i, _)| *i == n)
                .unwrap_or(at.before.len());
            let stood = at.before.get(k).map_or(at.cycle, |(_, c)| c).keeper;
            let in_play = k
                .checked_sub(1)
                .map(|j| at.before[j].1.ball)
                .filter(|b| b.y > 0.0)
                .map_or(middle, |b| arc_pose(start, b));
            let next = start.for_shot(&shots[n]);
            let poses = [stood, in_play, middle, next]
                .into_iter()
                .chain(fixed.iter().copied());
            for (row, pose) in rows.iter_mut().zip(poses) {
                for (tally, earlier_s) in row.iter_mut().zip([0.0, series.gap_s]) {
                    tally.add(exp.drive_bound_knowing_earlier(&shots[n], n, pose, earlier_s)?);
                }
            }
            Ok(())
        },
    )?;
    println!(
        "the drive bound for each kick but a series' first ({not_found} not found: no cycle with the ball at rest at its kick point), a keeper at rest:"
    );
    println!(
        "  {:<60} {}",
        "ours at the kick (the series' own bound)",
        at_kick.cell()
    );
    println!(
        "  {:<60} {:>20} {:>20}",
        "standing where, when the next ball appeared",
        "told by its frames",
        format!("told {} s earlier", series.gap_s)
    );
    let labels = STANDS.iter().map(|l| (*l).to_string()).chain(
        stand_at
            .iter()
            .map(|[x, y, h]| format!("at ({x}, {y}) m heading {h} rad")),
    );
    for ([frames, earlier], label) in rows.iter().zip(labels) {
        println!("  {label:<60} {} {}", frames.cell(), earlier.cell());
    }
    Ok(())
}
