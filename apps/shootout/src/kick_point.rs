//! `shootout shots --series --kick-point-bound`: what a keeper that knows
//! where the next ball lies, not where it will be kicked, can save with the
//! teleported ball (`experiment::gap_knowledge`).

use std::path::Path;

use anyhow::Result;
use experiment::{Experiment, PoseGrid, SeriesConfig};

use crate::setup::progress;

fn share(saved: usize, threats: usize) -> String {
    format!(
        "{saved} of {threats} ({:.1} %)",
        100.0 * saved as f64 / threats.max(1) as f64
    )
}

fn describe(g: &PoseGrid) -> String {
    format!(
        "x {}..{} m, y {}..{} m, {} m cells, {} headings",
        g.x_m[0], g.x_m[1], g.y_m[0], g.y_m[1], g.step_m, g.headings
    )
}

fn pose(b: &experiment::PoseBound) -> String {
    format!(
        "({:.3}, {:.3}) m heading {:.3} rad",
        b.pose.position.x,
        b.pose.position.y,
        b.pose.heading()
    )
}

/// Computes and prints the bound over the field's nested grids
/// ([`PoseGrid::levels`], the finest with `finest`'s cell side and headings),
/// or with `centres` the estimate at the finest grid's centres; with `plot`,
/// a map of the second grid's bound (with `centres`, the finest's).
///
/// # Errors
/// As [`Experiment::kick_point_bound`]: among them a rolled-back ball or a
/// carried motion (the bound is for a teleported ball and a body stopped at
/// each gap's start and kick).
pub fn print(
    exp: &Experiment,
    shots: &[sim::Shot],
    series: &SeriesConfig,
    (finest_step_m, finest_headings): (f64, usize),
    centres: bool,
    plot: Option<&Path>,
) -> Result<()> {
    let field = exp.field_size_m();
    let mut grids = PoseGrid::levels(field[0], field[1]);
    if let Some(fine) = grids.last_mut() {
        fine.step_m = finest_step_m;
        fine.headings = finest_headings;
    }
    let fine = grids[grids.len() - 1];
    let positions = if centres {
        exp.kick_point_work(fine, series, false)?
    } else {
        grids
            .iter()
            .map(|&g| exp.kick_point_work(g, series, true))
            .sum::<Result<usize, _>>()?
    };
    let bar = progress(positions, "grid positions");
    let (levels, saved, outside) = if centres {
        let b = exp.kick_point_bound(shots, series, fine, false, &|| bar.inc(1))?;
        let saved = b.best.first().map_or(0, |p| p.saved);
        (vec![b], saved, Vec::new())
    } else {
        let n = exp.kick_point_bound_nested(shots, series, &grids, &|| bar.inc(1))?;
        (n.levels, n.saved, n.outside_next)
    };
    bar.finish_and_clear();
    let Some(first) = levels.first() else {
        anyhow::bail!("no grid");
    };
    println!(
        "knowing where the next ball lies, not its aim: {} shots after a gap, {} kick points, {} threats; gap {} s (a body at rest gets {:.3} m along its axis, {:.3} m across it, and turns {:.3} rad in it)",
        first.gap_shots,
        first.kick_points,
        first.threats,
        first.gap_s,
        first.gap_reach_m,
        experiment::gap_support(exp.bounds().drive_limits(), first.gap_s, 0.0)[8],
        first.gap_turn_rad
    );
    let threats = first.threats;
    for (k, b) in levels.iter().enumerate() {
        println!(
            "  grid {}: {}{}",
            k + 1,
            describe(&b.grid),
            if b.covering {
                ", every pose of its cells"
            } else {
                ", at the cells' centres only (an estimate, not a bound between them)"
            }
        );
        if let Some(best) = b.best.first() {
            println!(
                "    best {}: at most {}; standing there through the gap {}",
                pose(best),
                share(best.saved, threats),
                share(b.standing.saved, threats)
            );
        }
        if let Some(Some((x, y, s))) = outside.get(k) {
            println!(
                "    best outside grid {}'s area: ({x:.2}, {y:.2}) m, at most {}",
                k + 2,
                share(*s, threats)
            );
        }
    }
    // Each series' first shot starts on its arc (a single shot's start).
    let start = experiment::arc_start(&exp.config().keeper);
    let (mut first_saved, mut first_threats) = (0, 0);
    for n in (0..shots.len()).step_by(series.shots_per_series.max(1)) {
        let shot = &shots[n];
        if let Some(saved) = exp.drive_bound_knowing_earlier(shot, n, start.for_shot(shot), 0.0)? {
            first_threats += 1;
            first_saved += usize::from(saved);
        }
    }
    let goals = (threats - saved) + (first_threats - first_saved);
    println!(
        "  each series' first shot (on its arc): the drive bound saves {}",
        share(first_saved, first_threats)
    );
    println!(
        "{}: at most {} of the gap shots saved, so at least {goals} goals of {} shots: a save rate of at most {:.2} % even if every shot reached the goal or the keeper",
        if centres {
            "estimate at the centres"
        } else {
            "bound for every pose on the field"
        },
        share(saved, threats),
        shots.len(),
        100.0 * (shots.len() - goals) as f64 / shots.len().max(1) as f64,
    );
    if let Some(path) = plot {
        let shown = levels.get(1).unwrap_or(first);
        let keeper = &exp.config().keeper;
        let half_mouth_m = keeper.field.config().goal.width_m / 2.0;
        crate::plot::kick_point_map(path, shown, half_mouth_m, keeper.arc.radius_m)?;
        println!("map: {}", path.display());
    }
    Ok(())
}
