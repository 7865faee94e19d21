//! Typed failures, one per stage.

use field::{Point2, World};

/// The stages of the pipeline, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stage {
    /// The frame itself (size).
    Frame,
    /// Goal segmentation and contour extraction.
    Contour,
    /// Line detection (the centre-constrained Hough transform).
    Lines,
    /// Goal-post detection.
    Posts,
    /// Posture determination.
    Posture,
    /// Posture validation.
    Validation,
}

impl Stage {
    /// A short lower-case name for reports.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Frame => "frame",
            Self::Contour => "contour",
            Self::Lines => "lines",
            Self::Posts => "posts",
            Self::Posture => "posture",
            Self::Validation => "validation",
        }
    }
}

/// Why no posture was given for a frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LocalizeError {
    /// The frame does not have the calibrated size.
    #[error(transparent)]
    FrameSize(#[from] omnivision::SizeMismatch),
    /// No goal-colour contour in the frame.
    #[error("no goal contour in the frame")]
    NoContour,
    /// The Hough transform found fewer than two lines.
    #[error("{found} line(s) through the centre, two are needed")]
    TooFewLines {
        /// Lines found.
        found: usize,
    },
    /// Fewer than two goal posts.
    #[error("goal posts not found: {0}")]
    TooFewPosts(&'static str),
    /// No geometric solution fits the observations.
    #[error("no posture fits: {0}")]
    NoSolution(&'static str),
    /// A posture fits, but its mirror image across the field's long axis fits
    /// nearly as well: the frame is ambiguous (refused, never guessed).
    #[error(
        "refused: the posture's mirror image across the long axis fits nearly as well (margin {margin:.1} < {min_margin})"
    )]
    MirrorAmbiguous {
        /// The winner's margin over its twin (see `min_mirror_margin`).
        margin: f64,
        /// The margin required.
        min_margin: f64,
    },
    /// A posture fits, but another candidate converged to a distinct posture
    /// that fits nearly as well (e.g. the goal's foot taken for a side wall or
    /// for the back wall): the frame is ambiguous.
    #[error("refused: another posture fits nearly as well (margin {margin:.1} < {min_margin})")]
    RivalAmbiguous {
        /// The winner's margin over the best distinct rival.
        margin: f64,
        /// The margin required (`min_mirror_margin`).
        min_margin: f64,
    },
    /// The posture lies too far outside the field.
    #[error("posture ({:.2}, {:.2}) lies more than {margin_m} m outside the field", position.x, position.y)]
    OutsideField {
        /// The rejected position.
        position: Point2<World>,
        /// Allowed margin, metres.
        margin_m: f64,
    },
    /// The posture's own uncertainty is too large to be of use.
    #[error("posture too uncertain: position σ {sigma_m:.2} m")]
    Uncertain {
        /// Largest position standard deviation, metres.
        sigma_m: f64,
    },
    /// The posture disagrees with trusted odometry.
    #[error("posture {distance_m:.2} m from trusted odometry (gate {gate_m} m)")]
    OdometryDisagrees {
        /// Distance, metres.
        distance_m: f64,
        /// Gate, metres.
        gate_m: f64,
    },
}

impl LocalizeError {
    /// The stage that failed.
    #[must_use]
    pub const fn stage(&self) -> Stage {
        match self {
            Self::FrameSize(_) => Stage::Frame,
            Self::NoContour => Stage::Contour,
            Self::TooFewLines { .. } => Stage::Lines,
            Self::TooFewPosts(_) => Stage::Posts,
            Self::NoSolution(_) | Self::MirrorAmbiguous { .. } | Self::RivalAmbiguous { .. } => {
                Stage::Posture
            }
            Self::OutsideField { .. } | Self::Uncertain { .. } | Self::OdometryDisagrees { .. } => {
                Stage::Validation
            }
        }
    }
}
