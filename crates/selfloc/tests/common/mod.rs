//! What the localizer's tests and benches set up alike: the default localizer
//! and tracker of a rendered camera, and a lighting a little off the renderer's
//! defaults. Benches include it by `#[path]`.
#![allow(dead_code)] // each test binary uses part of it

use field::Field;
use omnirender::{CameraModel, Lighting};
use omnivision::ColourTable;
use selfloc::{Localizer, LocalizerConfig, PoseTrackerConfig, Tracker};

/// The localizer with the default colours and settings for `camera` on `field`.
pub fn localizer(camera: &CameraModel, field: Field) -> Localizer {
    Localizer::new(
        camera.calibration().expect("the camera calibrates"),
        field,
        ColourTable::default(),
        LocalizerConfig::default(),
    )
    .expect("the default settings are valid")
}

/// The tracker over [`localizer`], default settings.
pub fn tracker(camera: &CameraModel, field: Field) -> Tracker {
    Tracker::new(localizer(camera, field), PoseTrackerConfig::default())
        .expect("the default settings are valid")
}

/// A camera a little off the renderer's defaults, warm: gain 0.85, tint
/// (1.05, 1, 0.95), vignetting 0.2, blur σ 0.5 px, noise σ 3.
pub fn warm_lighting() -> Lighting {
    Lighting {
        gain: 0.85,
        tint: [1.05, 1.0, 0.95],
        ..dim_lighting()
    }
}

/// Gain 0.9, vignetting 0.2, blur σ 0.5 px, noise σ 3.
pub fn dim_lighting() -> Lighting {
    Lighting {
        gain: 0.9,
        vignetting: 0.2,
        blur_sigma_px: 0.5,
        noise_sigma: 3.0,
        ..Lighting::default()
    }
}
