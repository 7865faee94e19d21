//! The step allocates nothing: counted with an instrumented global allocator
//! (this test binary only, without the test harness: nothing else runs).

use std::alloc::System;

use behaviour::{Goalkeeper, GoalkeeperConfig, Preset};
use field::{Point2, Pose2};
use messages::{
    BallDetection, CycleInput, LocalizationFix, LocalizationReport, PoseEstimate, PoseSource,
};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn input<'a>(k: usize, opponents: &'a [Point2<field::World>]) -> CycleInput<'a> {
    let t = k as f64 * 0.1;
    // A shot from the halfway line, a ghost every 7th frame, a miss every 5th,
    // the ball out of sight for 1.3 s before the next shot, and a localization
    // answer now and then: every task gets its turn.
    let ball = match k % 35 {
        n if n >= 22 => None,
        n if n % 7 == 6 => Some(BallDetection::at(Point2::new(-1.0, -2.0), t)),
        n if n % 5 == 4 => None,
        n => Some(BallDetection::at(Point2::new(-0.1 * n as f64, 0.3), t)),
    };
    CycleInput {
        time_s: t,
        ball,
        keeper: PoseEstimate {
            pose: Pose2::from_xy_heading(-4.0 + 0.01 * (k % 10) as f64, 0.1, -1.5),
            source: PoseSource::Odometry,
            age_s: 40.0,
            suspect: k.is_multiple_of(50),
        },
        keeper_twist: None,
        floor_still: None,
        localization: k.is_multiple_of(13).then_some(LocalizationFix {
            captured_s: t,
            report: LocalizationReport::Pose(Pose2::from_xy_heading(-4.0, 0.1, -1.5)),
        }),
        teammates: &[],
        team_balls: &[],
        opponents,
        free_sector: None,
    }
}

fn main() {
    let opponents = [Point2::new(-2.0, 0.5), Point2::new(-3.0, -1.0)];
    for preset in Preset::ALL {
        let mut gk = Goalkeeper::new(GoalkeeperConfig::preset(preset)).expect("valid preset");
        for k in 0..40 {
            gk.step(&input(k, &opponents));
        }
        let region = Region::new(GLOBAL);
        let mut behaviours = 0u32;
        for k in 40..400 {
            let out = gk.step(&input(k, &opponents));
            behaviours |= 1 << (out.trace.behaviour as u32);
        }
        let stats = region.change();
        assert_eq!(
            (stats.allocations, stats.reallocations),
            (0, 0),
            "{preset:?}: {stats:?}"
        );
        assert!(
            behaviours.count_ones() >= 2,
            "{preset:?} exercised only {behaviours:b}"
        );
        println!(
            "{preset:?}: 360 steps over {} behaviours, 0 allocations",
            behaviours.count_ones()
        );
    }
}
