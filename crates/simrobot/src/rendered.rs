//! Frames as the cameras would take them: the true scene rendered by
//! `omnirender` — the omni camera (the 2002 default camera) for the
//! [`SimCamera`](crate::SimCamera) that real vision (`omnipercept`) runs on,
//! the front camera (`sim.camera.front`'s pinhole) for the
//! [`SimFrontCamera`](crate::SimFrontCamera).

use field::{BlindSector, Field, Point2, Pose2, World};
use image::RgbImage;
use omnirender::{CameraModel, FrontRenderer, Lighting, Renderer, Scene};
use pinhole::Pinhole;

/// Salt of the front camera's noise seeds (its frames' noise never shares
/// the omni frames' draws).
const FRONT_SALT: u64 = 0xf407_c4e7_a000_0001;

/// The renderers, each built on its first frame (their per-pixel rays take a moment).
pub(crate) struct FrameRenderer {
    field: Field,
    renderer: Option<Renderer>,
    lighting: Lighting,
    seed: u64,
    frames: u64,
    /// The kicker, drawn over what it hides (`sim.camera.blind_sector`).
    kicker: Option<BlindSector>,
    /// The front camera and its renderer, once built.
    front: Option<(Pinhole, Option<FrontRenderer>)>,
    front_frames: u64,
}

impl FrameRenderer {
    pub(crate) fn new(
        field: Field,
        seed: u64,
        kicker: Option<BlindSector>,
        front: Option<Pinhole>,
    ) -> Self {
        Self {
            field,
            renderer: None,
            lighting: Lighting::default(),
            seed,
            frames: 0,
            kicker,
            front: front.map(|p| (p, None)),
            front_frames: 0,
        }
    }

    const fn scene(
        &self,
        robot: Pose2<World>,
        obstacles: Vec<Point2<World>>,
        ball: Option<Point2<World>>,
    ) -> Scene {
        Scene {
            field: self.field,
            robot,
            obstacles,
            ball,
        }
    }

    /// Whether there is a front camera to render for.
    pub(crate) const fn has_front(&self) -> bool {
        self.front.is_some()
    }

    /// What the front camera of the robot at `robot` sees (as [`Self::render`]);
    /// `None` without a front camera or when the scene cannot be rendered.
    pub(crate) fn render_front(
        &mut self,
        robot: Pose2<World>,
        obstacles: Vec<Point2<World>>,
        ball: Option<Point2<World>>,
    ) -> Option<RgbImage> {
        let scene = self.scene(robot, obstacles, ball);
        let (camera, renderer) = self.front.as_mut()?;
        self.front_frames += 1;
        let renderer = renderer.get_or_insert_with(|| FrontRenderer::new(*camera));
        renderer
            .render_frame(
                &scene,
                &self.lighting,
                self.seed ^ FRONT_SALT,
                self.front_frames,
            )
            .ok()
    }

    /// What the robot at `robot` sees, with other robots at `obstacles` and the
    /// ball at `ball`; `None` if the scene cannot be rendered (the camera inside
    /// a body, a non-finite pose).
    pub(crate) fn render(
        &mut self,
        robot: Pose2<World>,
        obstacles: Vec<Point2<World>>,
        ball: Option<Point2<World>>,
    ) -> Option<RgbImage> {
        self.frames += 1;
        let scene = self.scene(robot, obstacles, ball);
        let (kicker, ball_radius_m) = (self.kicker, self.field.config().ball_radius_m);
        let renderer = self.renderer.get_or_insert_with(|| {
            let r = Renderer::new(CameraModel::default_2002());
            match kicker {
                Some(sector) => r.with_kicker(sector, ball_radius_m),
                None => r,
            }
        });
        renderer
            .render_frame(&scene, &self.lighting, self.seed, self.frames)
            .ok()
    }
}
