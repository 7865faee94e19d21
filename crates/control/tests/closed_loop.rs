//! Closed-loop convergence at 10 Hz with exact integration and u_max saturation.

use control::closed_loop::{BallMotion, Law, Tolerance, run};
use control::{
    ArcLaw, ArcLawConfig, FinalApproach, FinalApproachConfig, Interception, InterceptionConfig,
    LineLaw, LineLawConfig,
};
use field::{Goal, Point2, Pose2};
use proptest::prelude::*;
use std::f64::consts::PI;

fn arc() -> Law {
    Law::Arc(ArcLaw::new(ArcLawConfig::default(), control::KickerSide::Left).unwrap())
}

fn finish() -> FinalApproach {
    FinalApproach::new(FinalApproachConfig::default()).unwrap()
}

fn line() -> Law {
    Law::Line(
        LineLaw::new(LineLawConfig::default(), control::KickerSide::Left).unwrap(),
        Interception::new(InterceptionConfig::default()).unwrap(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// From anywhere within 0.5 m of the arc, any heading, any ball in front of the
    /// goal: |r − d| < 2 cm and |ψ − θ| < 1° within 10 s, never a NaN.
    #[test]
    fn arc_converges(dr in -0.5f64..0.5, theta in 0.2f64..2.94, phi in -PI..PI,
                     bx in -4.0f64..4.0, by in 0.5f64..5.0) {
        let r = 1.2 + dr;
        let start = Pose2::<Goal>::from_xy_heading(r * theta.cos(), r * theta.sin(), phi);
        let traj = run(&arc(), Some(&finish()), start, BallMotion::still(Point2::new(bx, by)), 10.0, 10.0, Tolerance::default()).unwrap();
        prop_assert!(traj.samples.iter().all(|s| s.x_m.is_finite() && s.u_mps.is_finite() && s.omega_radps.is_finite()));
        let settled = traj.settling_time_s;
        prop_assert!(settled.is_some_and(|t| t <= 10.0), "not settled: last {:?}", traj.last());
    }

    /// From anywhere within 0.5 m of the line y = 0.5, any heading, any ball in front:
    /// |y − d| < 2 cm and |ψ − θ| < 1° within 10 s.
    #[test]
    fn line_converges(x in -1.2f64..1.2, dy in -0.45f64..0.5, phi in -PI..PI,
                      bx in -4.0f64..4.0, by in 1.0f64..5.0) {
        // Balls whose target lies past the clamp cannot satisfy the bearing criterion.
        prop_assume!((bx * 0.5 / by).abs() < 1.25);
        let start = Pose2::<Goal>::from_xy_heading(x, 0.5 + dy, phi);
        let traj = run(&line(), Some(&finish()), start, BallMotion::still(Point2::new(bx, by)), 10.0, 10.0, Tolerance::default()).unwrap();
        prop_assert!(traj.samples.iter().all(|s| s.x_m.is_finite() && s.u_mps.is_finite()));
        prop_assert!(traj.settling_time_s.is_some_and(|t| t <= 10.0), "not settled: last {:?}", traj.last());
    }
}

/// The documented stall: on the ball's bearing but 0.3 m inside the arc, heading
/// along it, the pure arc law commands u = 0 and stays off the arc; the final
/// approach (posture law) brings the keeper onto it.
#[test]
fn pure_arc_law_stalls_off_the_arc_and_final_approach_finishes() {
    let psi: f64 = 1.2;
    let r: f64 = 0.9;
    let start = Pose2::<Goal>::from_xy_heading(
        r * psi.cos(),
        r * psi.sin(),
        psi - std::f64::consts::FRAC_PI_2,
    );
    let ball = BallMotion::still(Point2::new(3.0 * psi.cos(), 3.0 * psi.sin()));
    let pure = run(&arc(), None, start, ball, 10.0, 10.0, Tolerance::default()).unwrap();
    let last = pure.last().unwrap();
    assert!(
        (last.e1_m - 0.3).abs() < 1e-9,
        "pure law did not move: {last:?}"
    );
    assert_eq!(pure.settling_time_s, None);
    let finished = run(
        &arc(),
        Some(&finish()),
        start,
        ball,
        10.0,
        10.0,
        Tolerance::default(),
    )
    .unwrap();
    assert!(
        finished.settling_time_s.is_some_and(|t| t < 10.0),
        "{:?}",
        finished.last()
    );
}
