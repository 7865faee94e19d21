//! The kick-point bound (`experiment::gap_knowledge`): its covering oracle
//! bounds every start of a cell, and its counts keep the order a bound must.

use behaviour::{GoalkeeperConfig, Preset};
use experiment::{
    DriveLimits, DriveOracle, Experiment, ExperimentConfig, PoseGrid, SeriesConfig, ShotQuery,
    StartSpread, gap_reach, gap_support,
};
use field::{Goal, Point2, Pose2};
use proptest::prelude::*;
use sim::{BodyShape, GridConfig, ScoutDynamics, Shot};

fn limits() -> DriveLimits {
    DriveLimits::scout(&ScoutDynamics::default(), 0.01)
}

const SPREAD: StartSpread = StartSpread {
    position_m: 0.04,
    heading_rad: 0.1,
};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Whatever start within the spread of a pose the plain oracle can save
    /// a shot from, the covering oracle asked about the pose saves it too.
    #[test]
    fn the_covering_oracle_bounds_every_start_in_its_spread(
        x in -1.0f64..1.0, y in 0.25f64..1.5, h in -3.2f64..3.2,
        dr in 0.0f64..1.0, da in 0.0f64..6.3, dh in -1.0f64..1.0,
        sx in -2.0f64..2.0, sy in 2.0f64..8.0, aim in -1.2f64..1.2, speed in 1.0f64..10.0,
        knows_s in 0.0f64..0.6,
    ) {
        let body = BodyShape::stadium(0.6, 0.41, 13);
        let plain = DriveOracle::new(&body, limits(), 10.0).unwrap();
        let covering = DriveOracle::covering(&body, limits(), 10.0, SPREAD).unwrap();
        let centre = Pose2::<Goal>::from_xy_heading(x, y, h);
        let off = Point2::new(
            x + SPREAD.position_m * dr * da.cos(),
            y + SPREAD.position_m * dr * da.sin(),
        );
        let start = Pose2::new(off, h + SPREAD.heading_rad * dh);
        let shot = Shot { start: Point2::new(sx, sy), aim_x_m: aim, speed_mps: speed };
        let q = ShotQuery::new(&shot, 0.11, 0.3, knows_s);
        if plain.can_save(&q, start) == Some(true) {
            prop_assert_eq!(covering.can_save(&q, centre), Some(true));
        }
    }
}

#[test]
fn a_covering_oracle_saves_some_shots_the_plain_one_does_not() {
    // Otherwise the property above could hold by the covering oracle saving
    // everything, or by nothing differing.
    let body = BodyShape::stadium(0.6, 0.41, 13);
    let plain = DriveOracle::new(&body, limits(), 10.0).unwrap();
    let covering = DriveOracle::covering(&body, limits(), 10.0, SPREAD).unwrap();
    let start = Pose2::<Goal>::from_xy_heading(0.0, 0.4, 0.0);
    let (mut plain_saves, mut covering_saves, mut threats) = (0, 0, 0);
    for shot in GridConfig::default().shots().unwrap() {
        let q = ShotQuery::new(&shot, 0.11, 0.3, 0.3);
        let (p, c) = (plain.can_save(&q, start), covering.can_save(&q, start));
        threats += usize::from(p.is_some());
        plain_saves += usize::from(p == Some(true));
        covering_saves += usize::from(c == Some(true));
    }
    assert!(plain_saves > threats / 2, "{plain_saves} of {threats}");
    assert!(
        covering_saves > plain_saves,
        "{covering_saves} against {plain_saves}"
    );
    assert!(covering_saves < threats, "{covering_saves} of {threats}");
}

#[test]
fn a_bad_spread_is_an_error() {
    let body = BodyShape::stadium(0.6, 0.41, 13);
    for spread in [
        StartSpread {
            position_m: -0.1,
            heading_rad: 0.0,
        },
        StartSpread {
            position_m: 0.0,
            heading_rad: f64::NAN,
        },
    ] {
        assert!(DriveOracle::covering(&body, limits(), 10.0, spread).is_err());
    }
}

#[test]
fn the_gap_reach_counts_every_plant_step_at_its_top_speed() {
    let l = limits();
    let (m, rad) = gap_reach(l, 0.5);
    // ½ a t² from rest, over-counted by at most one step at the end speed.
    let exact = 0.5 * l.max_accel_mps2 * 0.25;
    assert!(
        m >= exact && m <= exact + l.max_accel_mps2 * 0.5 * l.step_s,
        "{m}"
    );
    let turn = 0.5 * l.max_turn_accel_radps2 * 0.25;
    assert!(rad >= turn.min(l.max_turn_radps * 0.5) - 1e-12, "{rad}");
    assert_eq!(gap_reach(l, 0.0), (0.0, 0.0));
}

#[test]
fn the_gap_support_reaches_along_the_axis_and_little_across_it() {
    let l = limits();
    let (along, _) = gap_reach(l, 0.5);
    let s = gap_support(l, 0.5, 0.0);
    // Direction 0 is ahead, 8 across (a quarter of 32), 16 behind.
    assert!((s[0] - along).abs() < 1e-12 && (s[16] - along).abs() < 1e-12);
    assert!(s[8] > 0.0 && s[8] < 0.5 * along, "{}", s[8]);
    assert!(s.iter().all(|&d| d <= along + 1e-12));
    // A start already turned reaches farther across, never farther along.
    let turned = gap_support(l, 0.5, 0.3);
    assert!(turned[8] > s[8]);
    assert!((turned[0] - along).abs() < 1e-12);
}

fn ours() -> Experiment {
    Experiment::new(ExperimentConfig::scout_model(GoalkeeperConfig::preset(
        Preset::Ours,
    )))
    .unwrap()
}

/// Every seventh shot of the grid.
fn shots() -> Vec<Shot> {
    GridConfig::default()
        .shots()
        .unwrap()
        .into_iter()
        .step_by(7)
        .collect()
}

/// Three cells in front of the goal, eight headings.
const GRID: PoseGrid = PoseGrid {
    x_m: [-0.15, 0.15],
    y_m: [0.3, 0.4],
    step_m: 0.1,
    headings: 8,
};

fn series(gap_s: f64) -> SeriesConfig {
    SeriesConfig {
        gap_s,
        shots_per_series: 5,
        ..SeriesConfig::default()
    }
}

#[test]
fn the_gap_helps_and_the_covering_bound_is_above_the_centres() {
    let (e, shots) = (ours(), shots());
    let bound = |gap_s, covering| {
        e.kick_point_bound(&shots, &series(gap_s), GRID, covering, &|| {})
            .unwrap()
    };
    // No gap: a keeper can only stand where it is, so each cell's bound is
    // its own count.
    let still = bound(0.0, false);
    assert_eq!(still.gap_shots, shots.len() - shots.len().div_ceil(5));
    assert!(still.threats > 0);
    let best = still.best[0];
    assert_eq!(best.saved, still.standing.saved);
    assert!(
        best.saved > still.threats / 2,
        "{} of {}",
        best.saved,
        still.threats
    );
    // A gap lets it choose where to stand by the kick point: never worse,
    // here better.
    let gap = bound(0.5, false);
    assert!(gap.best[0].saved > best.saved);
    assert!(gap.best[0].saved >= gap.standing.saved);
    assert!(gap.best[0].saved <= gap.threats);
    // Covering every pose of a cell bounds at least what its centre does.
    let covering = bound(0.5, true);
    assert!(covering.best[0].saved >= gap.best[0].saved);
    for ((xc, yc, c), (xg, yg, g)) in covering.map.iter().zip(&gap.map) {
        assert_eq!((xc, yc), (xg, yg));
        assert!(c >= g);
    }
    assert_eq!(covering.map.len(), 3);
}

#[test]
fn nested_grids_bound_the_coarse_area_with_the_finer_cells_where_they_lie() {
    let (e, shots) = (ours(), shots());
    let fine = PoseGrid {
        x_m: [-0.05, 0.05],
        y_m: [0.3, 0.4],
        step_m: 0.05,
        headings: 8,
    };
    let n = e
        .kick_point_bound_nested(&shots, &series(0.5), &[GRID, fine], &|| {})
        .unwrap();
    // The middle coarse cell lies inside the fine grid's area; the two
    // outer ones do not.
    let outside = n.outside_next[0].unwrap();
    assert!(outside.0.abs() > 0.09, "{outside:?}");
    let fine_best = n.levels[1].best[0].saved;
    assert_eq!(n.saved, fine_best.max(outside.2));
    assert!(n.saved <= n.levels[0].best[0].saved);
}

#[test]
fn a_rolled_back_ball_a_carried_motion_and_a_bad_grid_are_errors() {
    let (e, shots) = (ours(), shots());
    for s in [
        SeriesConfig {
            ball_return_mps: Some(3.0),
            ..series(0.5)
        },
        SeriesConfig {
            carry_motion: true,
            ..series(0.5)
        },
        SeriesConfig {
            gap_s: 1e300,
            ..series(0.5)
        },
    ] {
        assert!(e.kick_point_bound(&shots, &s, GRID, false, &|| {}).is_err());
    }
    for g in [
        PoseGrid {
            step_m: 0.0,
            ..GRID
        },
        PoseGrid {
            headings: 0,
            ..GRID
        },
        PoseGrid {
            x_m: [0.2, -0.2],
            ..GRID
        },
        PoseGrid {
            y_m: [-1.0, 0.4],
            ..GRID
        },
        PoseGrid {
            x_m: [-10.0, 10.0],
            y_m: [0.0, 20.0],
            step_m: 0.01,
            headings: 360,
        },
    ] {
        assert!(
            e.kick_point_bound(&shots, &series(0.5), g, false, &|| {})
                .is_err(),
            "{g:?}"
        );
    }
}
