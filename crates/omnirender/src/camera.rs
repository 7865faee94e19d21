//! The simulated camera: mirror profile and image layout.

use omnivision::{Calibration, CalibrationConfig, CalibrationError};
use serde::{Deserialize, Serialize};

/// The mirror's radial profile: image radius ρ of a floor point at distance D.
/// Both forms rise from ρ(0) = 0 towards the rim radius as D → ∞.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MirrorProfile {
    /// ρ = ρ_max·(1 − e^(−D/scale)).
    Exponential {
        /// Length scale, metres. Required.
        scale_m: f64,
    },
    /// ρ = ρ_max·D/(D + half), reaching half the rim radius at D = half.
    Rational {
        /// Distance imaged at half the rim radius, metres. Required.
        half_distance_m: f64,
    },
}

/// A profile whose parameter is not positive and finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("mirror profile parameter {0} must be positive and finite")]
pub struct ProfileError(pub f64);

impl MirrorProfile {
    fn parameter(&self) -> f64 {
        match *self {
            Self::Exponential { scale_m } => scale_m,
            Self::Rational { half_distance_m } => half_distance_m,
        }
    }

    /// ρ of a floor point at distance D, for a rim of `rim_px`.
    #[must_use]
    pub fn radius_at(&self, distance_m: f64, rim_px: f64) -> f64 {
        match *self {
            Self::Exponential { scale_m } => rim_px * (1.0 - (-distance_m / scale_m).exp()),
            Self::Rational { half_distance_m } => {
                rim_px * distance_m / (distance_m + half_distance_m)
            }
        }
    }

    /// D imaged at radius ρ; infinite at and beyond the rim.
    #[must_use]
    pub fn distance_at(&self, rho_px: f64, rim_px: f64) -> f64 {
        if rho_px >= rim_px {
            return f64::INFINITY;
        }
        let f = rho_px / rim_px;
        // `+ 0.0` turns the −0.0 of ρ = 0 into 0.0.
        match *self {
            Self::Exponential { scale_m } => -scale_m * (1.0 - f).ln() + 0.0,
            Self::Rational { half_distance_m } => half_distance_m * f / (1.0 - f),
        }
    }
}

/// The simulated camera. Its [`CameraModel::calibration`] is what a localizer is
/// given: a radial table sampled from the profile, so the localizer never sees the
/// closed form.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraModel {
    /// Image width, pixels. Required.
    pub width_px: u32,
    /// Image height, pixels. Required.
    pub height_px: u32,
    /// Optical centre, column. Required.
    pub centre_u_px: f64,
    /// Optical centre, row. Required.
    pub centre_v_px: f64,
    /// Mirrored left-right. Required.
    pub mirrored: bool,
    /// Single viewpoint height, metres. Required.
    pub viewpoint_height_m: f64,
    /// Mirror rim radius, pixels. Required.
    pub rim_radius_px: f64,
    /// Radius of the own body, pixels. Required.
    pub body_radius_px: f64,
    /// Radial profile. Required.
    pub profile: MirrorProfile,
}

impl CameraModel {
    /// The camera of the shipped frames: 640 × 480, centre ((W−1)/2, (H−1)/2),
    /// mirrored, h_v = 0.7 m, ρ_max = 235 px, ρ = 235·(1 − e^(−D/1.8)),
    /// ρ_body = ρ(0.25 m).
    #[must_use]
    pub fn default_2002() -> Self {
        Self::with_profile(MirrorProfile::Exponential { scale_m: 1.8 })
    }

    /// The default camera with another mirror profile (ρ_body = ρ(0.25 m) again).
    #[must_use]
    pub fn with_profile(profile: MirrorProfile) -> Self {
        let rim = 235.0;
        Self {
            width_px: 640,
            height_px: 480,
            centre_u_px: 319.5,
            centre_v_px: 239.5,
            mirrored: true,
            viewpoint_height_m: 0.7,
            rim_radius_px: rim,
            body_radius_px: profile.radius_at(0.25, rim),
            profile,
        }
    }

    /// The calibration of this camera: its geometry and a radial table sampled every
    /// pixel of radius up to one pixel inside the rim.
    pub fn calibration(&self) -> Result<Calibration, CalibrationError> {
        if !(self.profile.parameter().is_finite() && self.profile.parameter() > 0.0) {
            return Err(CalibrationError::Invalid {
                name: "profile",
                value: self.profile.parameter(),
                reason: "must be positive and finite",
            });
        }
        let last = (self.rim_radius_px - 1.0).floor().max(1.0) as u32;
        let radial_table = (0..=last)
            .map(|r| {
                let rho = f64::from(r);
                [rho, self.profile.distance_at(rho, self.rim_radius_px)]
            })
            .collect();
        Calibration::new(CalibrationConfig {
            width_px: self.width_px,
            height_px: self.height_px,
            centre_u_px: self.centre_u_px,
            centre_v_px: self.centre_v_px,
            mirrored: self.mirrored,
            viewpoint_height_m: self.viewpoint_height_m,
            body_radius_px: self.body_radius_px,
            rim_radius_px: self.rim_radius_px,
            radial_table,
            image_rotation_deg: 0.0,
        })
    }
}

/// How a camera's stated calibration departs from the truth, as a rough
/// measurement at a venue leaves it: the mirror's centre is elsewhere and the
/// floor distances are stated too long or too short.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Miscalibration {
    /// The true optical centre minus the stated one, pixels (u, v). Default: `[0.0,0.0]`.
    pub centre_offset_px: [f64; 2],
    /// Stated floor distance over the true one at every image radius. Default: 1.0.
    pub table_scale: f64,
}

impl Miscalibration {
    /// The stated calibration is the truth.
    pub const EXACT: Self = Self {
        centre_offset_px: [0.0, 0.0],
        table_scale: 1.0,
    };
}

impl Default for Miscalibration {
    fn default() -> Self {
        Self::EXACT
    }
}

impl CameraModel {
    /// What a calibration measured with `error` states for this (true) camera:
    /// the centre moved by −`centre_offset_px`, every table distance times
    /// `table_scale`, the body and rim radii as they are.
    pub fn stated_calibration(
        &self,
        error: &Miscalibration,
    ) -> Result<Calibration, CalibrationError> {
        let exact = self.calibration()?;
        let [du, dv] = error.centre_offset_px;
        let k = error.table_scale;
        if !(k.is_finite() && k > 0.0) {
            return Err(CalibrationError::Invalid {
                name: "table_scale",
                value: k,
                reason: "must be positive and finite",
            });
        }
        let mut config = exact.config().clone();
        config.centre_u_px -= du;
        config.centre_v_px -= dv;
        for e in &mut config.radial_table {
            e[1] *= k;
        }
        Calibration::new(config)
    }

    /// This camera with its optical centre moved by `offset_px` (u, v).
    #[must_use]
    pub fn with_centre_moved(mut self, offset_px: [f64; 2]) -> Self {
        self.centre_u_px += offset_px[0];
        self.centre_v_px += offset_px[1];
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn profiles_invert_and_calibration_follows_them() {
        for p in [
            MirrorProfile::Exponential { scale_m: 1.8 },
            MirrorProfile::Rational {
                half_distance_m: 1.5,
            },
        ] {
            for d in [0.0, 0.3, 1.0, 4.0, 9.0] {
                assert_abs_diff_eq!(
                    p.distance_at(p.radius_at(d, 235.0), 235.0),
                    d,
                    epsilon = 1e-9
                );
            }
            let cam = CameraModel::with_profile(p);
            let cal = cam.calibration().unwrap();
            // Interpolated table within 1 mm of the profile at 2 m.
            let rho = p.radius_at(2.0, 235.0);
            assert_abs_diff_eq!(cal.distance_at_radius(rho).unwrap(), 2.0, epsilon = 1e-3);
        }
        let cam = CameraModel::default_2002();
        assert_abs_diff_eq!(cam.body_radius_px, 235.0 * (1.0 - (-0.25f64 / 1.8).exp()));
        let bad = CameraModel::with_profile(MirrorProfile::Rational {
            half_distance_m: -1.0,
        });
        assert!(bad.calibration().is_err());
    }

    #[test]
    fn a_stated_calibration_departs_from_the_truth_as_asked() {
        let truth = CameraModel::default_2002().with_centre_moved([4.0, -3.0]);
        let error = Miscalibration {
            centre_offset_px: [4.0, -3.0],
            table_scale: 1.05,
        };
        let exact = truth.calibration().unwrap();
        let stated = truth.stated_calibration(&error).unwrap();
        assert_abs_diff_eq!(stated.centre().u, 319.5);
        assert_abs_diff_eq!(stated.centre().v, 239.5);
        let (a, b) = (
            exact.distance_at_radius(120.0).unwrap(),
            stated.distance_at_radius(120.0).unwrap(),
        );
        assert_abs_diff_eq!(b / a, 1.05, epsilon = 1e-12);
        assert_eq!(
            truth.stated_calibration(&Miscalibration::EXACT).unwrap(),
            exact
        );
        let nan = Miscalibration {
            table_scale: f64::NAN,
            ..error
        };
        assert!(truth.stated_calibration(&nan).is_err());
    }
}
