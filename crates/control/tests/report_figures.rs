//! The report's control simulations (Figs. 4.6, 4.7, 4.15) reproduced in the goal
//! frame at 10 Hz. Start headings and the ball of Figs. 4.6/4.7 are not given in the
//! report; the choices here are documented in docs/control.md.

use control::closed_loop::{BallMotion, Law, Tolerance, Trajectory, run};
use control::{
    ArcLaw, ArcLawConfig, FinalApproach, FinalApproachConfig, Interception, InterceptionConfig,
    LineLaw, LineLawConfig,
};
use field::{Goal, Point2, Pose2};

fn run_with(law: Law, start: Pose2<Goal>, ball: (f64, f64), final_approach: bool) -> Trajectory {
    let finish = FinalApproach::new(FinalApproachConfig::default()).unwrap();
    let ball = BallMotion::still(Point2::new(ball.0, ball.1));
    run(
        &law,
        final_approach.then_some(&finish),
        start,
        ball,
        10.0,
        10.0,
        Tolerance::default(),
    )
    .unwrap()
}

/// The arc law with the ball of the report's Fig. 4.12, (3, 1).
fn arc_run(start: (f64, f64, f64), final_approach: bool) -> Trajectory {
    let law = Law::Arc(ArcLaw::new(ArcLawConfig::default(), control::KickerSide::Left).unwrap());
    run_with(
        law,
        Pose2::from_xy_heading(start.0, start.1, start.2),
        (3.0, 1.0),
        final_approach,
    )
}

/// The line law with the ball of Fig. 4.15, (2, 1), starting along the line.
fn line_run(start: (f64, f64), final_approach: bool) -> Trajectory {
    let law = Law::Line(
        LineLaw::new(LineLawConfig::default(), control::KickerSide::Left).unwrap(),
        Interception::new(InterceptionConfig::default()).unwrap(),
    );
    run_with(
        law,
        Pose2::from_xy_heading(start.0, start.1, 0.0),
        (2.0, 1.0),
        final_approach,
    )
}

/// Fig. 4.6: from beside the left post the report's law reaches the arc and stops
/// on the ball's bearing (report: about 4 s).
#[test]
fn fig_4_6_reaches_arc_and_stops_on_ball_line() {
    let t = arc_run((-1.4, 0.2, std::f64::consts::FRAC_PI_2), false);
    let settled = t.settling_time_s.expect("settles");
    assert!(settled < 8.0, "settled after {settled} s");
    let last = t.last().unwrap();
    assert!(last.e1_m.abs() < 0.02 && (last.psi_rad - last.theta_rad).abs() < 1f64.to_radians());
    // It drives along the arc: never further than 0.3 m from it after the first second.
    assert!(
        t.samples
            .iter()
            .filter(|s| s.t_s > 1.0)
            .all(|s| s.e1_m.abs() < 0.3)
    );
}

/// Fig. 4.7: from (−1, 4) the report's law converges towards the arc and stops at
/// the ball's bearing a few centimetres off it; the final approach finishes the job.
#[test]
fn fig_4_7_converges_to_arc_from_afar() {
    let pure = arc_run((-1.0, 4.0, 0.0), false);
    let last = pure.last().unwrap();
    assert!(last.e1_m.abs() < 0.06, "{last:?}");
    assert!((last.psi_rad - last.theta_rad).abs() < 1f64.to_radians());
    let finished = arc_run((-1.0, 4.0, 0.0), true);
    assert!(finished.settling_time_s.is_some_and(|t| t < 10.0));
}

/// Fig. 4.15: the line law from four starts, ball at (2, 1) shot at the goal centre.
/// Three starts reach the line; from (0, 1.5) the keeper reaches the interception
/// point before the line and stops above it, as the report observed.
#[test]
fn fig_4_15_line_law_from_four_starts() {
    for start in [(-1.5, 0.3), (-1.5, 1.5), (-1.5, 3.0)] {
        let t = line_run(start, false);
        assert!(
            t.settling_time_s.is_some_and(|s| s < 9.0),
            "{start:?}: {:?}",
            t.last()
        );
        let last = t.last().unwrap();
        assert!(
            (last.x_m - 1.0).abs() < 0.02,
            "stops where the shot crosses the line"
        );
    }
    let stalled = line_run((0.0, 1.5), false);
    let last = stalled.last().unwrap();
    assert!(last.e1_m < -0.1, "stops above the line: {last:?}");
    assert!(
        line_run((0.0, 1.5), true)
            .settling_time_s
            .is_some_and(|s| s < 6.0)
    );
}
