//! Omni frames as the camera would take them: the true scene rendered by
//! `omnirender` (the 2002 default camera), for the [`SimCamera`](crate::SimCamera)
//! that real vision (`omnipercept`) runs on.

use field::{BlindSector, Field, Point2, Pose2, World};
use image::RgbImage;
use omnirender::{CameraModel, Lighting, Renderer, Scene};

/// The renderer, built on the first frame (its per-pixel rays take a moment).
pub(crate) struct FrameRenderer {
    field: Field,
    renderer: Option<Renderer>,
    lighting: Lighting,
    seed: u64,
    frames: u64,
    /// The kicker, drawn over what it hides (`sim.camera.blind_sector`).
    kicker: Option<BlindSector>,
}

impl FrameRenderer {
    pub(crate) fn new(field: Field, seed: u64, kicker: Option<BlindSector>) -> Self {
        Self {
            field,
            renderer: None,
            lighting: Lighting::default(),
            seed,
            frames: 0,
            kicker,
        }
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
        let (kicker, ball_radius_m) = (self.kicker, self.field.config().ball_radius_m);
        let renderer = self.renderer.get_or_insert_with(|| {
            let r = Renderer::new(CameraModel::default_2002());
            match kicker {
                Some(sector) => r.with_kicker(sector, ball_radius_m),
                None => r,
            }
        });
        let scene = Scene {
            field: self.field,
            robot,
            obstacles,
            ball,
        };
        renderer
            .render(&scene, &self.lighting, self.seed ^ self.frames)
            .ok()
    }
}
