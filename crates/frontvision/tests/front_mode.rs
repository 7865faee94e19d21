//! `WithFrontCamera`: which camera's ball a frame carries, by mode, and what a
//! failing or late front camera does (fakes for both cameras).

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::Duration;

use field::{Field, Point2, Pose2};
use frontvision::{FrontBallDetector, MAX_SKEW, WithFrontCamera};
use hardware::{Camera, CameraFrame, CameraId, HardwareError, Timestamp};
use image::RgbImage;
use messages::{BallSeen, OpponentsSeen, VisionFrame, VisionMode};
use omnirender::{FrontRenderer, Lighting, Scene};
use omnivision::ColourThresholds;
use perception::Vision;
use pinhole::{Pinhole, PinholeConfig};

fn camera() -> Pinhole {
    Pinhole::new(PinholeConfig::philips_740k()).unwrap()
}

const OMNI_BALL: Point2<field::Robot> = Point2::new(3.0, -1.0);
const FRONT_BALL: Point2<field::Robot> = Point2::new(0.1, 0.55);

/// Omni frames every 33 ms, each with a ball at `OMNI_BALL`.
struct FakeOmni {
    n: u64,
}

impl Vision for FakeOmni {
    fn next_frame(
        &mut self,
        mode: VisionMode,
        _timeout: Duration,
    ) -> Result<VisionFrame, HardwareError> {
        self.n += 1;
        Ok(VisionFrame {
            sequence: self.n,
            captured_at: Timestamp::from_duration(Duration::from_millis(33 * self.n)),
            mode,
            ball: Some(BallSeen {
                position: OMNI_BALL,
                velocity_mps: None,
            }),
            localization: None,
            tracked: None,
            opponents: OpponentsSeen::default(),
            free_sector: None,
        })
    }
}

/// Front frames scripted one by one: an image and its capture, or a failure.
struct FakeFront {
    script: VecDeque<Result<(Arc<RgbImage>, Timestamp), HardwareError>>,
    calls: usize,
}

impl Camera for FakeFront {
    fn id(&self) -> CameraId {
        CameraId::Front
    }

    fn next_frame(&mut self, _timeout: Duration) -> Result<CameraFrame, HardwareError> {
        self.calls += 1;
        let (image, captured_at) =
            self.script
                .pop_front()
                .unwrap_or(Err(HardwareError::Timeout {
                    operation: "fake front frame",
                    after: Duration::ZERO,
                }))?;
        Ok(CameraFrame {
            camera: CameraId::Front,
            image,
            captured_at,
            sequence: self.calls as u64,
        })
    }
}

fn front_frame(ball: bool) -> Arc<RgbImage> {
    let robot = Pose2::from_xy_heading(-3.0, 0.5, 0.4);
    let scene = Scene {
        field: Field::default(),
        robot,
        obstacles: vec![],
        ball: ball.then(|| robot.robot_to_frame().point(FRONT_BALL)),
    };
    Arc::new(
        FrontRenderer::new(camera())
            .render(&scene, &Lighting::default(), 0)
            .unwrap(),
    )
}

fn at_ms(ms: u64) -> Timestamp {
    Timestamp::from_duration(Duration::from_millis(ms))
}

#[test]
fn front_mode_carries_the_front_cameras_ball_and_other_modes_the_omni_ones() {
    let with_ball = front_frame(true);
    let front = FakeFront {
        script: VecDeque::from([
            Ok((Arc::clone(&with_ball), at_ms(33))),
            Ok((front_frame(false), at_ms(66))),
            // Captured a whole frame period after the omni frame: not its.
            Ok((Arc::clone(&with_ball), at_ms(100).saturating_add(MAX_SKEW))),
            Err(HardwareError::Disconnected {
                reason: "unplugged".into(),
            }),
            Ok((Arc::clone(&with_ball), at_ms(165))),
        ]),
        calls: 0,
    };
    let detector = FrontBallDetector::new(camera(), ColourThresholds::default(), 0.11).unwrap();
    let mut vision = WithFrontCamera::new(Box::new(FakeOmni { n: 0 }), front, detector);
    let t = Duration::from_millis(100);
    let ball = |f: VisionFrame| f.ball.map(|b| b.position);
    // Front mode: the front camera's ball, at the omni frame's capture.
    let f = vision.next_frame(VisionMode::Front, t).unwrap();
    assert_eq!(f.captured_at, at_ms(33));
    let p = ball(f).unwrap();
    assert!(p.distance(FRONT_BALL) < 0.01, "{p:?}");
    // The front camera sees none: no ball, though the omni camera has one.
    assert_eq!(ball(vision.next_frame(VisionMode::Front, t).unwrap()), None);
    // Too far from the omni frame's capture; then the camera fails: no ball, no error.
    assert_eq!(ball(vision.next_frame(VisionMode::Front, t).unwrap()), None);
    assert_eq!(ball(vision.next_frame(VisionMode::Front, t).unwrap()), None);
    // Back: the front ball again.
    let p = ball(vision.next_frame(VisionMode::Front, t).unwrap()).unwrap();
    assert!(p.distance(FRONT_BALL) < 0.01, "{p:?}");
    // Up and self: the omni camera's ball, the front camera never asked.
    for mode in [VisionMode::Up, VisionMode::SelfLocalization] {
        assert_eq!(ball(vision.next_frame(mode, t).unwrap()), Some(OMNI_BALL));
    }
}

#[test]
fn a_sighting_carries_the_frames_capture_time() {
    let mut detector = FrontBallDetector::new(camera(), ColourThresholds::default(), 0.11).unwrap();
    let frame = CameraFrame {
        camera: CameraId::Front,
        image: front_frame(true),
        captured_at: at_ms(1234),
        sequence: 7,
    };
    let s = detector.sight(&frame);
    assert_eq!((s.captured_at, s.sequence), (at_ms(1234), 7));
    assert!(s.ball.unwrap().position.distance(FRONT_BALL) < 0.01);
}
