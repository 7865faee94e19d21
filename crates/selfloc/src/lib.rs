//! Self-localization of the goalkeeper from one omni-camera frame, by the goal posts.
//!
//! The report's pipeline (chapter 5), stage by stage, each with its own typed
//! failure ("rather no posture than a wrong one", Table 5.1):
//!
//! 1. **Contour** ([`Stage::Contour`]): the frame is sampled on a polar grid around
//!    the optical centre and classified through the colour table; the contour is
//!    the set of goal-colour cells whose angular neighbour differs.
//! 2. **Lines** ([`Stage::Lines`]): a Hough transform restricted to lines through
//!    the image centre (the only ones the report keeps: vertical edges image as
//!    radial lines). Its accumulator is one angle per polar column, so it is an
//!    angular histogram of the contour. Columns with enough votes are lines.
//! 3. **Posts** ([`Stage::Posts`]): the goal's angular extent (goal-colour columns,
//!    joined across gaps that an occluding robot explains) bounded by two lines,
//!    with at least one empty histogram bin between them; the counter-clockwise
//!    order of the two fixes which post is which, and so 0° versus 180°. A post
//!    hidden by a robot is left out; one post is enough if enough of the goal's
//!    foot is seen.
//! 4. **Post positions** (no failure of its own): the goal's foot (first goal
//!    cell above floor cells) next to each post, through the radial table, or the
//!    foot of the white outer wall just outside it when seen from beside the goal;
//!    two feet beside a post that disagree leave it without a range.
//! 5. **Posture** ([`Stage::Posture`]): candidate poses from two ranges (law of
//!    cosines), from each single range with both bearings, and from the arc on
//!    which both bearings are seen; each refined by
//!    Gauss–Newton on the post bearings and on every unoccluded foot point of the
//!    goal against the goal's U-shaped outline. The foot points, not the near
//!    post's range, decide; so the back corner is never taken for a post.
//! 6. **Validation** ([`Stage::Validation`]): at most 0.5 m outside the field, a
//!    small enough covariance, and within a gate of a trusted odometry pose.
//!
//! Every posture must beat, by `min_mirror_margin`, its mirror image across the
//! long axis and every other candidate that converged elsewhere, or the frame is
//! refused as ambiguous.
//!
//! When the own goal alone gives no posture (posts hidden by robots, too few foot
//! points, too uncertain, no goal colour at all), or only one post on few foot
//! points, the white field lines are added (the report's "more features"): short
//! white runs between green along each column are fitted to the field's line
//! model together with the goal's feet and post bearings; with no post range,
//! candidate poses come from the lines' orientation and 1-D position votes and
//! scans, and must put the own goal where its colour is seen, or with the own
//! goal hidden the opponent goal where its colour is seen
//! ([`LocalizerConfig::use_field_lines`]).
//!
//! The [`Tracker`] follows the pose from frame to frame (odometry prediction,
//! correction by the posts, the goal's feet and the field lines' distance map),
//! and uses the localizer to start, to check and to recover.
//!
//! The [`Localizer`] owns every buffer; after construction a frame allocates
//! nothing. Frames are borrowed ([`omnivision::RgbView`]).

mod config;
mod distance_map;
mod error;
mod field_lines;
mod localizer;
mod polar;
mod posts;
mod segments;
mod solve;
mod track;

pub use config::{ConfigError, LocalizerConfig};
pub use error::{LocalizeError, Stage};
pub use field_lines::FieldLines;
pub use localizer::{Features, Localization, Localizer, Odometry, Trace};
pub use posts::{Line, PostObservation};
pub use solve::GoalModel;
pub use track::{OdometryStep, TrackEstimate, TrackEvent, TrackStatus, Tracker, TrackerConfig};
