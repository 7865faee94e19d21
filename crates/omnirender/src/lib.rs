//! A ray-casting renderer of the field as the goalkeeper's omni-directional camera
//! sees it, for test frames. Its conventions are fixed (shared with test sets made
//! elsewhere; see docs/vision.md):
//!
//! - field and goals from [`field::Field`]; goal walls of zero thickness, inner faces
//!   (back wall, both side walls) in the goal colour, outer faces white, the floor
//!   inside the goal green; green carpet to `carpet_margin_m` past the border lines,
//!   grey floor beyond;
//! - other robots are black cylinders (radius 0.25 m, height 0.6 m); boundary poles
//!   as in the field crate (black below `black_height_m`, white above and on top);
//!   the ball an orange sphere;
//! - the camera: a single viewpoint at h_v over the robot centre, a radial
//!   [`MirrorProfile`], the own body inside ρ_body, black outside ρ_max; with
//!   [`Renderer::with_kicker`] the own kicker (bare aluminium) over the
//!   pixels that look at its `field::BlindSector`;
//! - [`Lighting`]: gain, per-channel tint, radial vignetting, slight Gaussian blur,
//!   then seeded Gaussian noise (ChaCha8).
//!
//! [`FrontRenderer`] draws the same scene through the front camera's pinhole
//! (`pinhole::Pinhole`, mounted on the robot; its conventions in its module).
//!
//! Every pixel's viewing ray is precomputed once per camera; a frame costs one pass
//! over the pixels (parallel with rayon).

mod camera;
mod front;
mod palette;
mod scene;
mod sequence;

pub use camera::{CameraModel, MirrorProfile, Miscalibration, ProfileError};
pub use front::FrontRenderer;
pub use palette::{Palette, Surface};
pub use scene::{
    Lighting, OBSTACLE_HEIGHT_M, OBSTACLE_RADIUS_M, Renderer, Scene, SceneError, frame_seed,
};
pub use sequence::{SequenceFrame, SequenceSpec, render_sequence, sequence};
