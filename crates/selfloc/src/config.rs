//! Localizer parameters.

use serde::{Deserialize, Serialize};

/// Tuning of the localizer. Defaults suit a 640 × 480 frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LocalizerConfig {
    /// Polar columns around the centre (the Hough accumulator's angle bins). Default: 720.
    pub angle_bins: usize,
    /// Votes (contour cells) a histogram column needs to count as a line. Default: 8.
    pub min_line_votes: u32,
    /// Goal-colour cells a column needs to belong to the goal. Default: 3.
    pub min_goal_cells: u32,
    /// Black cells that make a column an occluder (a robot in front of the goal). Default: 6.
    pub min_occluder_cells: u32,
    /// Largest unexplained gap, in columns, joined inside one goal. Default: 2.
    pub max_gap_columns: usize,
    /// White cells in a radial run that make a goal's outer wall (not a line). Default: 12.
    pub min_outer_wall_cells: usize,
    /// Post positions from the two columns next to a post may differ by this much,
    /// metres; beyond it the post has no range (its bearing still counts). Default: 0.5.
    pub max_endpoint_spread_m: f64,
    /// With one post, the first and last foot points must lie this far apart,
    /// metres (more than the goal's depth). Default: 0.6.
    pub min_foot_extent_one_post_m: f64,
    /// Bearing noise assumed for a post, radians. Default: 0.005.
    pub bearing_sigma_rad: f64,
    /// Radial noise assumed for a foot point, pixels. Default: 0.6.
    pub foot_sigma_px: f64,
    /// Foot points needed for a posture from two posts. Default: 10.
    pub min_foot_points: usize,
    /// Foot points needed for a posture from one post (the other hidden). Default: 20.
    pub min_foot_points_one_post: usize,
    /// Largest RMS of the inlying foot points' outline distances, each divided by
    /// its radial uncertainty. Default: 2.5.
    pub max_rms_normalized: f64,
    /// The same limit when only one own post is visible. Default: 2.0.
    pub max_rms_normalized_one_post: f64,
    /// Largest post bearing residual, radians. Default: 0.03.
    pub max_bearing_residual_rad: f64,
    /// Smallest angle between the two posts' bearings, radians: a goal seen
    /// edge-on gives no usable geometry. Default: 0.14.
    pub min_post_separation_rad: f64,
    /// A posture whose position standard deviation (from its covariance) exceeds
    /// this along either axis is rejected, metres. Default: 0.1.
    pub max_position_sigma_m: f64,
    /// A posture this far outside the field is rejected, metres. Default: 0.5.
    pub max_outside_field_m: f64,
    /// A posture this far from a trusted odometry pose is rejected, metres. Default: 1.0.
    pub odometry_gate_m: f64,
    /// Fit white field-line points as well when the own goal alone gives no
    /// posture (posts hidden, too few foot points, too uncertain). Default: true.
    pub use_field_lines: bool,
    /// Line points farther than this are not extracted, metres. Default: 4.0.
    pub max_line_distance_m: f64,
    /// A white run longer than this along a column is not a line crossing, metres. Default: 0.5.
    pub max_line_width_m: f64,
    /// Radial noise assumed for a line point, pixels. Default: 1.0.
    pub line_sigma_px: f64,
    /// Line points that must fit the field's lines for a line-assisted posture. Default: 20.
    pub min_line_points: usize,
    /// Smallest share of the line points that must fit (the rest are outliers). Default: 0.6.
    pub min_line_inlier_share: f64,
    /// Largest normalized RMS of the inlying line points. Default: 2.5.
    pub max_rms_normalized_lines: f64,
    /// The posture's mirror image across the long axis, refined from the same
    /// observations, and every other candidate that converged to a distinct
    /// posture must cost at least this much more (in units of the winner's
    /// residual variance: a log-likelihood-ratio margin), or the frame is refused. Default: 25.0.
    pub min_mirror_margin: f64,
}

impl Default for LocalizerConfig {
    fn default() -> Self {
        Self {
            angle_bins: 720,
            min_line_votes: 8,
            min_goal_cells: 3,
            min_occluder_cells: 6,
            max_gap_columns: 2,
            min_outer_wall_cells: 12,
            max_endpoint_spread_m: 0.5,
            bearing_sigma_rad: 0.005,
            foot_sigma_px: 0.6,
            min_foot_points: 10,
            min_foot_points_one_post: 20,
            min_foot_extent_one_post_m: 0.6,
            max_rms_normalized: 2.5,
            max_rms_normalized_one_post: 2.0,
            max_bearing_residual_rad: 0.03,
            max_position_sigma_m: 0.1,
            min_post_separation_rad: 0.14,
            max_outside_field_m: 0.5,
            odometry_gate_m: 1.0,
            use_field_lines: true,
            max_line_distance_m: 4.0,
            max_line_width_m: 0.5,
            line_sigma_px: 1.0,
            min_line_points: 20,
            min_line_inlier_share: 0.6,
            max_rms_normalized_lines: 2.5,
            min_mirror_margin: 25.0,
        }
    }
}

/// A configuration value out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("localizer {name} = {value}: {reason}")]
pub struct ConfigError {
    /// Setting.
    pub name: &'static str,
    /// Value.
    pub value: f64,
    /// What is wrong.
    pub reason: &'static str,
}

impl LocalizerConfig {
    /// Checks ranges: at least 36 bins, positive finite sigmas and limits.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(36..=4096).contains(&self.angle_bins) {
            return Err(ConfigError {
                name: "angle_bins",
                value: self.angle_bins as f64,
                reason: "must lie in [36, 4096]",
            });
        }
        let positive = [
            ("max_endpoint_spread_m", self.max_endpoint_spread_m),
            (
                "min_foot_extent_one_post_m",
                self.min_foot_extent_one_post_m,
            ),
            ("bearing_sigma_rad", self.bearing_sigma_rad),
            ("foot_sigma_px", self.foot_sigma_px),
            ("max_rms_normalized", self.max_rms_normalized),
            (
                "max_rms_normalized_one_post",
                self.max_rms_normalized_one_post,
            ),
            ("max_bearing_residual_rad", self.max_bearing_residual_rad),
            ("max_position_sigma_m", self.max_position_sigma_m),
            ("min_post_separation_rad", self.min_post_separation_rad),
            ("max_outside_field_m", self.max_outside_field_m),
            ("odometry_gate_m", self.odometry_gate_m),
            ("max_line_distance_m", self.max_line_distance_m),
            ("max_line_width_m", self.max_line_width_m),
            ("line_sigma_px", self.line_sigma_px),
            ("min_line_inlier_share", self.min_line_inlier_share),
            ("max_rms_normalized_lines", self.max_rms_normalized_lines),
        ];
        if !(self.min_mirror_margin.is_finite() && self.min_mirror_margin >= 0.0) {
            return Err(ConfigError {
                name: "min_mirror_margin",
                value: self.min_mirror_margin,
                reason: "must be non-negative and finite",
            });
        }
        positive_finite(&positive)?;
        at_least_one(&[
            ("min_line_votes", self.min_line_votes),
            ("min_goal_cells", self.min_goal_cells),
        ])
    }
}

/// The first of `values` that is not positive and finite, as an error.
pub(crate) fn positive_finite(values: &[(&'static str, f64)]) -> Result<(), ConfigError> {
    match values.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
        Some(&(name, value)) => Err(ConfigError {
            name,
            value,
            reason: "must be positive and finite",
        }),
        None => Ok(()),
    }
}

/// The first of the `counts` that is 0, as an error.
pub(crate) fn at_least_one(counts: &[(&'static str, u32)]) -> Result<(), ConfigError> {
    match counts.iter().find(|(_, n)| *n == 0) {
        Some(&(name, _)) => Err(ConfigError {
            name,
            value: 0.0,
            reason: "must be at least 1",
        }),
        None => Ok(()),
    }
}
