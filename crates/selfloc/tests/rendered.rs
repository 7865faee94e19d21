//! The localizer on frames from the renderer: accuracy at chosen poses, the cases
//! the report got wrong, typed failures and the gates.

mod common;

use field::{Field, Goal, Point2, Pose2, World, angle_difference};
use omnirender::{CameraModel, MirrorProfile, Renderer, Scene};
use omnivision::{ColourTable, RgbView};
use selfloc::{LocalizeError, Localizer, LocalizerConfig, OdometryPose, Stage};

struct Rig {
    renderer: Renderer,
    localizer: Localizer,
    field: Field,
}

impl Rig {
    fn new(camera: CameraModel) -> Self {
        Self::with_config(camera, LocalizerConfig::default())
    }

    fn with_config(camera: CameraModel, config: LocalizerConfig) -> Self {
        let field = Field::default();
        Self {
            renderer: Renderer::new(camera),
            localizer: Localizer::new(
                camera.calibration().unwrap(),
                field,
                ColourTable::default(),
                config,
            )
            .unwrap(),
            field,
        }
    }

    fn truth(&self, x: f64, y: f64, heading: f64) -> Pose2<World> {
        self.field
            .goal_to_world()
            .pose(Pose2::<Goal>::from_xy_heading(x, y, heading))
    }

    fn run(
        &mut self,
        truth: Pose2<World>,
        obstacles_goal: &[(f64, f64)],
        odometry: Option<OdometryPose>,
    ) -> Result<selfloc::Localization, LocalizeError> {
        let g2w = self.field.goal_to_world();
        let scene = Scene {
            field: self.field,
            robot: truth,
            obstacles: obstacles_goal
                .iter()
                .map(|&(x, y)| g2w.point(Point2::new(x, y)))
                .collect(),
            ball: None,
        };
        let img = self
            .renderer
            .render(&scene, &common::warm_lighting(), 11)
            .unwrap();
        self.localizer.localize(RgbView::from(&img), odometry)
    }

    fn assert_close(&mut self, x: f64, y: f64, heading: f64, tol_m: f64, tol_rad: f64) {
        let truth = self.truth(x, y, heading);
        let got = self
            .run(truth, &[], None)
            .unwrap_or_else(|e| panic!("({x}, {y}, {heading}): {e}"));
        let e = got.pose.position.distance(truth.position);
        let h = angle_difference(got.pose.heading(), truth.heading()).abs();
        assert!(
            e < tol_m && h < tol_rad,
            "({x}, {y}, {heading}): off by {e:.3} m, {h:.4} rad"
        );
        assert!(got.covariance[(0, 0)] > 0.0 && got.covariance[(2, 2)] > 0.0);
        assert_eq!(got.features.own_post_bearings, 2);
    }
}

#[test]
fn accurate_in_front_of_the_goal_and_on_the_goal_line_both_ways() {
    let mut rig = Rig::new(CameraModel::default_2002());
    rig.assert_close(0.3, 1.2, 0.5, 0.03, 0.01);
    rig.assert_close(-0.8, 2.5, -2.0, 0.06, 0.02);
    // On the goal line the report could not tell 0° from 180°.
    rig.assert_close(0.2, 0.05, 0.0, 0.03, 0.02);
    rig.assert_close(0.2, 0.05, std::f64::consts::PI, 0.03, 0.02);
}

#[test]
fn beside_the_post_the_back_corner_is_not_taken_for_the_post() {
    let mut rig = Rig::new(CameraModel::default_2002());
    rig.assert_close(1.6, 0.3, 1.0, 0.05, 0.02);
    rig.assert_close(-2.2, 0.5, -0.5, 0.05, 0.02);
}

#[test]
fn another_mirror_profile_works_through_its_calibration_alone() {
    let mut rig = Rig::new(CameraModel::with_profile(MirrorProfile::Rational {
        half_distance_m: 1.5,
    }));
    rig.assert_close(0.4, 1.5, 2.5, 0.05, 0.02);
    rig.assert_close(2.0, 2.0, -0.3, 0.08, 0.02);
}

#[test]
fn occluders_either_leave_a_correct_pose_or_a_typed_failure() {
    let mut rig = Rig::new(CameraModel::default_2002());
    let truth = rig.truth(0.0, 2.0, 1.0);
    // One robot in the middle, one hiding the left post, one far to the side;
    // then one robot at each of 16 places around the keeper (goal frame, 0.9
    // and 1.6 m away at every 45°).
    let mut cases: Vec<Vec<(f64, f64)>> = vec![
        vec![(0.0, 1.0)],
        vec![(-0.9, 1.2)],
        vec![(0.0, 1.0), (-0.9, 1.2), (1.5, 2.5)],
    ];
    for d in [0.9, 1.6] {
        for k in 0..8 {
            let a = f64::from(k) * std::f64::consts::FRAC_PI_4;
            cases.push(vec![(d * a.cos(), 2.0 + d * a.sin())]);
        }
    }
    let mut posed = 0;
    for obstacles in &cases {
        match rig.run(truth, obstacles, None) {
            Ok(l) => {
                assert!(
                    l.pose.position.distance(truth.position) < 0.2,
                    "{obstacles:?}"
                );
                posed += 1;
            }
            Err(e) => assert!(e.stage() >= Stage::Posts, "{obstacles:?}: {e}"),
        }
    }
    // A refusal would be typed, but none is measured here: all 19 are posed
    // (a localizer that refused every occluded frame at the posts passed this
    // test before it counted them).
    assert_eq!(posed, cases.len(), "occluded frames posed");
}

#[test]
fn typed_failures_and_gates() {
    let mut rig = Rig::new(CameraModel::default_2002());
    // Wrong size.
    let small = image::RgbImage::new(320, 240);
    assert!(matches!(
        rig.localizer.localize(RgbView::from(&small), None),
        Err(LocalizeError::FrameSize(omnivision::SizeMismatch {
            got: omnivision::ImageSize { width: 320, .. },
            ..
        }))
    ));
    // No goal in view: a plain green frame.
    let green = image::RgbImage::from_pixel(640, 480, image::Rgb([40, 130, 40]));
    assert_eq!(
        rig.localizer.localize(RgbView::from(&green), None),
        Err(LocalizeError::NoContour)
    );
    // On the goal line beside the goal no goal colour is visible either.
    let beside = rig.truth(2.0, 0.0, 0.3);
    assert_eq!(
        rig.run(beside, &[], None).unwrap_err().stage(),
        Stage::Contour
    );
    // 0.6 m beyond the side line: a pose is found but lies outside the field.
    let outside = rig.truth(-3.1, 1.2, 0.5);
    assert!(
        matches!(
            rig.run(outside, &[], None),
            Err(LocalizeError::OutsideField { .. })
        ),
        "{:?}",
        rig.run(outside, &[], None)
    );
    // Trusted odometry 2 m away rejects the pose; untrusted does not.
    let truth = rig.truth(0.0, 1.0, 0.0);
    let far = Pose2::new(truth.position + field::Vector2::new(2.0, 0.0), 0.0);
    let trusted = OdometryPose {
        pose: far,
        trusted: true,
    };
    assert!(matches!(
        rig.run(truth, &[], Some(trusted)),
        Err(LocalizeError::OdometryDisagrees { .. })
    ));
    assert!(
        rig.run(
            truth,
            &[],
            Some(OdometryPose {
                trusted: false,
                ..trusted
            })
        )
        .is_ok()
    );
}

#[test]
fn field_lines_stand_in_when_robots_hide_both_posts() {
    let mut rig = Rig::new(CameraModel::default_2002());
    let truth = rig.truth(0.2, 2.0, 1.0);
    let robots = [(-0.45, 1.0), (0.55, 1.0)];
    let got = rig
        .run(truth, &robots, None)
        .unwrap_or_else(|e| panic!("with field lines: {e}"));
    assert!(got.features.field_line_points >= 30, "{:?}", got.features);
    assert!(got.features.own_post_bearings < 2, "{:?}", got.features);
    let e = got.pose.position.distance(truth.position);
    let h = angle_difference(got.pose.heading(), truth.heading()).abs();
    assert!(e < 0.05 && h < 0.02, "off by {e:.3} m, {h:.4} rad");
    // The own goal alone gives no posture here.
    let config = LocalizerConfig {
        use_field_lines: false,
        ..LocalizerConfig::default()
    };
    rig.localizer = Localizer::new(
        CameraModel::default_2002().calibration().unwrap(),
        rig.field,
        ColourTable::default(),
        config,
    )
    .unwrap();
    assert!(rig.run(truth, &robots, None).is_err());
}

/// The mirror-image case: beside the goal, close to the goal line, both posts seen
/// nearly in line and only a few foot points. The posture mirrored across the
/// field's long axis (heading off by ~170°) fits these observations as well as
/// the true one; with the other mirror profile the search even prefers it. With
/// the mirror test switched off the localizer gives it (so the case is real);
/// with the default margin it is right, and two nearby postures are declined as
/// ambiguous — never wrong.
#[test]
fn a_posture_whose_mirror_image_fits_as_well_is_refused() {
    let rational = CameraModel::with_profile(MirrorProfile::Rational {
        half_distance_m: 1.5,
    });
    let cases = [(2.06, 0.15, 0.0), (2.0, 0.15, 2.0), (-2.0, 0.15, -2.0)];
    let off = LocalizerConfig {
        min_mirror_margin: 0.0,
        ..LocalizerConfig::default()
    };
    let mut unchecked = Rig::with_config(rational, off);
    let mut checked = Rig::new(rational);
    let mut declined = 0;
    for (x, y, h) in cases {
        let truth = unchecked.truth(x, y, h);
        let wrong = unchecked.run(truth, &[], None).unwrap();
        let mirrored = Point2::<World>::new(truth.position.x, -truth.position.y);
        assert!(
            wrong.pose.position.distance(truth.position) > 3.0
                && wrong.pose.position.distance(mirrored) < 0.3,
            "({x}, {y}, {h}): without the mirror test the mirror image is given"
        );
        let outcome = checked.run(truth, &[], None);
        declined += usize::from(outcome.is_err());
        match outcome {
            Ok(l) => assert!(
                l.pose.position.distance(truth.position) < 0.2
                    && angle_difference(l.pose.heading(), truth.heading()).abs() < 0.17,
                "({x}, {y}, {h}): {:?}",
                l.pose
            ),
            // Declined as ambiguous, and said so — also when the field-line
            // fallback ran after the goal-only stages and failed too.
            Err(e) => assert!(
                matches!(e, LocalizeError::MirrorAmbiguous { .. }),
                "({x}, {y}, {h}): {e}"
            ),
        }
    }
    assert_eq!(
        declined, 0,
        "these three are solved since the tracker's work"
    );
    // Two postures the same rig declines (found by scanning the goal-line
    // strip): the refusal must say it was the mirror test, although the
    // field-line fallback runs after the goal-only stages and fails too; without
    // the test a posture is given.
    for (x, y, h) in [(-1.75, 0.1, -3.0), (2.65, 0.4, 0.2)] {
        let truth = checked.truth(x, y, h);
        let e = checked.run(truth, &[], None).unwrap_err();
        assert!(
            matches!(e, LocalizeError::MirrorAmbiguous { .. }),
            "({x}, {y}, {h}): {e}"
        );
        assert!(unchecked.run(truth, &[], None).is_ok(), "({x}, {y}, {h})");
    }
}
