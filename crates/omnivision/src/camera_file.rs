//! One camera's whole calibration in one file: the geometry (as in a set's
//! `calibration.toml`) and, optionally, a `[colours]` table of colour
//! thresholds. `calibrate` writes it; `replay --calibration`, `render-set` and
//! the goalkeeper's omni camera read it.

use crate::calib::{Calibration, CalibrationError};
use crate::colour::ColourThresholds;

/// A camera's geometry and, when the file has a `[colours]` table, its colour
/// thresholds.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraCalibration {
    /// Centre, radial table, rotation, mirroring, annulus.
    pub geometry: Calibration,
    /// Colour thresholds; `None` when the file has no `[colours]` table.
    pub colours: Option<ColourThresholds>,
}

impl CameraCalibration {
    /// Parses and validates a camera file; errors name the line or the setting.
    pub fn from_toml_str(text: &str) -> Result<Self, CalibrationError> {
        let (geometry, colours) = Calibration::parse(text)?;
        if let Some(c) = &colours {
            c.validate().map_err(CalibrationError::Colours)?;
        }
        Ok(Self { geometry, colours })
    }

    /// The file: the geometry, then the `[colours]` table when there is one.
    pub fn to_toml_string(&self) -> Result<String, std::fmt::Error> {
        use std::fmt::Write as _;
        let mut s = self.geometry.to_toml_string()?;
        if let Some(c) = &self.colours {
            writeln!(s)?;
            writeln!(s, "[colours]")?;
            writeln!(s, "black_max_value = {:?}", c.black_max_value)?;
            writeln!(
                s,
                "achromatic_max_saturation = {:?}",
                c.achromatic_max_saturation
            )?;
            writeln!(s, "white_min_value = {:?}", c.white_min_value)?;
            writeln!(s, "min_saturation = {:?}", c.min_saturation)?;
            for (name, h) in [
                ("green", c.green),
                ("blue", c.blue),
                ("yellow", c.yellow),
                ("orange", c.orange),
            ] {
                let floor = |name: &str, f: Option<f64>| {
                    f.map_or(String::new(), |f| format!(", {name} = {f:?}"))
                };
                let floor =
                    floor("min_saturation", h.min_saturation) + &floor("min_value", h.min_value);
                writeln!(
                    s,
                    "{name} = {{ from_deg = {:?}, to_deg = {:?}{floor} }}",
                    h.from_deg, h.to_deg
                )?;
            }
            if let Some(m) = &c.fitted {
                writeln!(s)?;
                writeln!(s, "[colours.fitted]")?;
                for (name, m) in m.named() {
                    writeln!(
                        s,
                        "{name} = {{ rgb = {:?}, spread = {:?}, brightness = {:?} }}",
                        m.rgb, m.spread, m.brightness
                    )?;
                }
            }
        }
        Ok(s)
    }

    /// The colour thresholds to use: the file's, else `fallback`.
    #[must_use]
    pub fn colours_or(&self, fallback: ColourThresholds) -> ColourThresholds {
        self.colours.unwrap_or(fallback)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calib::CalibrationConfig;
    use crate::colour::HueRange;

    fn geometry() -> Calibration {
        Calibration::new(CalibrationConfig {
            width_px: 64,
            height_px: 48,
            centre_u_px: 31.0,
            centre_v_px: 24.25,
            mirrored: false,
            viewpoint_height_m: 0.7,
            body_radius_px: 5.0,
            rim_radius_px: 20.0,
            radial_table: vec![[0.0, 0.0], [5.0, 0.25], [20.0, 6.0]],
            image_rotation_deg: -1.5,
        })
        .unwrap()
    }

    #[test]
    fn round_trips_with_and_without_colours() {
        let colours = ColourThresholds {
            fitted: Some(crate::ColourModels {
                green: Some(crate::ClassModel {
                    rgb: [53.5, 103.25, 26.0],
                    spread: 0.04,
                    brightness: [0.7, 1.3],
                }),
                other: Some(crate::ClassModel {
                    rgb: [110.0, 110.0, 110.0],
                    spread: 0.02,
                    brightness: [0.9, 1.1],
                }),
                ..crate::ColourModels::default()
            }),
            white_min_value: 0.41,
            green: HueRange::new(95.5, 150.0),
            orange: HueRange {
                min_saturation: Some(0.55),
                min_value: Some(0.3),
                ..HueRange::new(350.0, 30.0)
            },
            ..ColourThresholds::default()
        };
        for colours in [None, Some(colours)] {
            let file = CameraCalibration {
                geometry: geometry(),
                colours,
            };
            let text = file.to_toml_string().unwrap();
            assert_eq!(CameraCalibration::from_toml_str(&text).unwrap(), file);
            // The geometry alone reads only a file without colours.
            assert_eq!(
                Calibration::from_toml_str(&text).is_ok(),
                colours.is_none(),
                "{text}"
            );
        }
    }

    #[test]
    fn names_bad_colours_and_bad_rotation() {
        let file = CameraCalibration {
            geometry: geometry(),
            colours: Some(ColourThresholds::default()),
        };
        let text = file.to_toml_string().unwrap();
        let bad = text.replace("min_saturation = 0.4", "min_saturation = 1.4");
        let e = CameraCalibration::from_toml_str(&bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("min_saturation"), "{e}");
        let typo = text.replace("[colours]", "[colors]");
        assert!(CameraCalibration::from_toml_str(&typo).is_err());
        let fitted = format!(
            "{text}\n[colours.fitted]\ngreen = {{ rgb = [50.0, 100.0, 20.0], spread = 0.0, brightness = [0.5, 1.5] }}\n"
        );
        let e = CameraCalibration::from_toml_str(&fitted)
            .unwrap_err()
            .to_string();
        assert!(e.contains("colours.fitted.green.spread"), "{e}");
        let typo = fitted.replace("spread", "sprad");
        assert!(CameraCalibration::from_toml_str(&typo).is_err());
        let turned = text.replace("image_rotation_deg = -1.5", "image_rotation_deg = 400.0");
        let e = CameraCalibration::from_toml_str(&turned)
            .unwrap_err()
            .to_string();
        assert!(e.contains("image_rotation_deg"), "{e}");
    }
}
