//! Field geometry as a validated, TOML-loadable configuration.

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};

use crate::frames::{Goal, Point2, Transform, Vector2, World};

/// Colour of a goal's inner faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GoalColour {
    /// Blue inner faces.
    Blue,
    /// Yellow inner faces.
    Yellow,
}

impl GoalColour {
    /// The other goal's colour.
    #[must_use]
    pub const fn other(self) -> Self {
        match self {
            Self::Blue => Self::Yellow,
            Self::Yellow => Self::Blue,
        }
    }
}

/// Which of the two goals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GoalSide {
    /// The goal this keeper defends (world x < 0).
    Own,
    /// The goal it attacks (world x > 0).
    Opponent,
}

/// Goal dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalConfig {
    /// Clear width between the posts, metres. Default: 2.0.
    pub width_m: f64,
    /// Depth behind the goal line, metres. Default: 0.4.
    pub depth_m: f64,
    /// Height of the crossbar, metres. Default: 0.9.
    pub height_m: f64,
}

/// The goal area (the rectangle in front of each goal).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalAreaConfig {
    /// Extent into the field from the goal line, metres. Default: 0.5.
    pub depth_m: f64,
    /// Extent along the goal line, metres. Default: 3.0.
    pub width_m: f64,
}

/// Boundary poles standing outside the field.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoleConfig {
    /// Distance of the pole line outside the border lines, metres. Default: 1.0.
    pub distance_outside_m: f64,
    /// Spacing along the pole line, metres. Default: 0.4.
    pub spacing_m: f64,
    /// Pole radius, metres. Default: 0.05.
    pub radius_m: f64,
    /// Pole height, metres. Default: 0.5.
    pub height_m: f64,
    /// Height of the black lower part; above it the pole is white, metres. Default: 0.2.
    pub black_height_m: f64,
}

/// Raw field description as written in a TOML file. Validate it with
/// [`Field::new`]; a [`Field`] can only hold physical values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldConfig {
    /// Length between the goal lines, metres. Default: 10.0.
    pub length_m: f64,
    /// Width between the side lines, metres. Default: 5.0.
    pub width_m: f64,
    /// Goal dimensions (both goals alike).
    pub goal: GoalConfig,
    /// Colour of the goal this keeper defends; the other goal has the other colour.
    /// Default: `blue`.
    pub own_goal_colour: GoalColour,
    /// Width of the border (side and goal) lines, metres. Default: 0.125.
    pub border_line_width_m: f64,
    /// Width of the inner lines (halfway line, circle, goal areas), metres. Default: 0.05.
    pub inner_line_width_m: f64,
    /// Radius of the centre circle, metres. Default: 1.0.
    pub centre_circle_radius_m: f64,
    /// Goal area in front of each goal.
    pub goal_area: GoalAreaConfig,
    /// Boundary poles.
    pub poles: PoleConfig,
    /// How far the green carpet reaches past the border lines, metres. Default: 1.2.
    pub carpet_margin_m: f64,
    /// Ball radius, metres. Default: 0.11.
    pub ball_radius_m: f64,
}

/// The 2002 boundary poles (1 m outside, every 0.4 m); today's preset keeps them.
const POLES_2002: PoleConfig = PoleConfig {
    distance_outside_m: 1.0,
    spacing_m: 0.4,
    radius_m: 0.05,
    height_m: 0.5,
    black_height_m: 0.2,
};

impl FieldConfig {
    /// The 2002 RoboCup Middle Size League field the report played on.
    #[must_use]
    pub const fn msl_2002() -> Self {
        Self {
            length_m: 10.0,
            width_m: 5.0,
            goal: GoalConfig {
                width_m: 2.0,
                depth_m: 0.4,
                height_m: 0.9,
            },
            own_goal_colour: GoalColour::Blue,
            border_line_width_m: 0.125,
            inner_line_width_m: 0.05,
            centre_circle_radius_m: 1.0,
            goal_area: GoalAreaConfig {
                depth_m: 0.5,
                width_m: 3.0,
            },
            poles: POLES_2002,
            carpet_margin_m: 1.2,
            ball_radius_m: 0.11,
        }
    }

    /// Today's Middle Size League field: 22 × 14 m, goal 2.4 m wide, 0.6 m deep,
    /// 1.0 m tall, goal area 0.75 × 3.9 m, centre circle radius 2 m, lines 0.125 m.
    /// Boundary poles are no longer used; they are kept at the 2002 spacing so the
    /// renderer has a consistent scene.
    #[must_use]
    pub const fn msl_modern() -> Self {
        Self {
            length_m: 22.0,
            width_m: 14.0,
            goal: GoalConfig {
                width_m: 2.4,
                depth_m: 0.6,
                height_m: 1.0,
            },
            own_goal_colour: GoalColour::Blue,
            border_line_width_m: 0.125,
            inner_line_width_m: 0.125,
            centre_circle_radius_m: 2.0,
            goal_area: GoalAreaConfig {
                depth_m: 0.75,
                width_m: 3.9,
            },
            poles: POLES_2002,
            carpet_margin_m: 1.5,
            ball_radius_m: 0.11,
        }
    }
}

impl Default for FieldConfig {
    fn default() -> Self {
        Self::msl_2002()
    }
}

/// A field description that is not physical, or a file that does not parse.
#[derive(Debug, thiserror::Error)]
pub enum FieldError {
    /// A size out of its bound (named `field.…`, as in the TOML file).
    #[error(transparent)]
    Bound(#[from] bounds::BoundError),
    /// The TOML text does not parse into a field description.
    #[error("field description does not parse: {0}")]
    Toml(#[from] toml::de::Error),
}

/// A straight segment between two points in frame `F`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment<F: crate::Frame> {
    /// First end.
    pub start: Point2<F>,
    /// Second end.
    pub end: Point2<F>,
}

/// A validated field. Construct with [`Field::new`], [`Field::from_toml_str`] or
/// deserialize it (validation runs on deserialization too).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "FieldConfig", into = "FieldConfig")]
pub struct Field {
    config: FieldConfig,
}

impl TryFrom<FieldConfig> for Field {
    type Error = FieldError;
    fn try_from(config: FieldConfig) -> Result<Self, FieldError> {
        Self::new(config)
    }
}

impl From<Field> for FieldConfig {
    fn from(field: Field) -> Self {
        field.config
    }
}

/// `value` at most `limit`, else `rule` about `name`.
fn at_most(
    name: &'static str,
    value: f64,
    limit: f64,
    rule: &'static str,
) -> Result<(), bounds::BoundError> {
    bounds::require(name, value, value <= limit, rule)
}

impl Field {
    /// Validates a description: every size positive and at most its ceiling
    /// (`bounds::ceiling`: a venue's 100 m for lengths, a robot's 2 m for
    /// the goal's depth and height, lines, poles and ball), goal narrower than
    /// the field, goal area inside the field, poles' black part within their height.
    pub fn new(config: FieldConfig) -> Result<Self, FieldError> {
        let c = &config;
        use bounds::ceiling::{FIELD_M, ROBOT_M};
        // Lengths of the field and its areas: a venue at most; sizes of its
        // parts near the robot's scale (goal depth and height, lines, poles,
        // the ball): a robot's size at most.
        for (name, value, ceiling) in [
            ("field.length_m", c.length_m, FIELD_M),
            ("field.width_m", c.width_m, FIELD_M),
            ("field.goal.width_m", c.goal.width_m, FIELD_M),
            ("field.goal.depth_m", c.goal.depth_m, ROBOT_M),
            ("field.goal.height_m", c.goal.height_m, ROBOT_M),
            ("field.border_line_width_m", c.border_line_width_m, ROBOT_M),
            ("field.inner_line_width_m", c.inner_line_width_m, ROBOT_M),
            (
                "field.centre_circle_radius_m",
                c.centre_circle_radius_m,
                FIELD_M,
            ),
            ("field.goal_area.depth_m", c.goal_area.depth_m, FIELD_M),
            ("field.goal_area.width_m", c.goal_area.width_m, FIELD_M),
            (
                "field.poles.distance_outside_m",
                c.poles.distance_outside_m,
                FIELD_M,
            ),
            ("field.poles.spacing_m", c.poles.spacing_m, FIELD_M),
            ("field.poles.radius_m", c.poles.radius_m, ROBOT_M),
            ("field.poles.height_m", c.poles.height_m, ROBOT_M),
            (
                "field.poles.black_height_m",
                c.poles.black_height_m,
                ROBOT_M,
            ),
            ("field.carpet_margin_m", c.carpet_margin_m, FIELD_M),
            ("field.ball_radius_m", c.ball_radius_m, ROBOT_M),
        ] {
            bounds::positive_at_most(name, value, ceiling)?;
        }
        at_most(
            "field.goal.width_m",
            c.goal.width_m,
            c.width_m,
            "goal is wider than the field",
        )?;
        at_most(
            "field.goal_area.width_m",
            c.goal_area.width_m,
            c.width_m,
            "goal area is wider than the field",
        )?;
        at_most(
            "field.goal.width_m",
            c.goal.width_m,
            c.goal_area.width_m,
            "goal is wider than its goal area",
        )?;
        at_most(
            "field.goal_area.depth_m",
            c.goal_area.depth_m,
            c.length_m / 2.0,
            "goal area reaches past the halfway line",
        )?;
        at_most(
            "field.centre_circle_radius_m",
            c.centre_circle_radius_m,
            c.width_m.min(c.length_m) / 2.0,
            "centre circle leaves the field",
        )?;
        at_most(
            "field.poles.black_height_m",
            c.poles.black_height_m,
            c.poles.height_m,
            "black part is taller than the pole",
        )?;
        at_most(
            "field.ball_radius_m",
            c.ball_radius_m,
            c.goal.height_m / 2.0,
            "ball does not fit under the crossbar",
        )?;
        Ok(Self { config })
    }

    /// Parses and validates a TOML field description.
    pub fn from_toml_str(text: &str) -> Result<Self, FieldError> {
        let config: FieldConfig = toml::from_str(text)?;
        Self::new(config)
    }

    /// The validated description.
    #[must_use]
    pub const fn config(&self) -> &FieldConfig {
        &self.config
    }

    /// Half the length, metres (world x of the opponent goal line).
    #[must_use]
    pub fn half_length_m(&self) -> f64 {
        self.config.length_m / 2.0
    }

    /// Half the width, metres (world y of the left side line).
    #[must_use]
    pub fn half_width_m(&self) -> f64 {
        self.config.width_m / 2.0
    }

    /// Centre of a goal mouth on its goal line.
    #[must_use]
    pub fn goal_centre(&self, side: GoalSide) -> Point2<World> {
        match side {
            GoalSide::Own => Point2::new(-self.half_length_m(), 0.0),
            GoalSide::Opponent => Point2::new(self.half_length_m(), 0.0),
        }
    }

    /// The two posts of a goal (inner edge of the mouth), ordered by world y ascending.
    #[must_use]
    pub fn posts(&self, side: GoalSide) -> [Point2<World>; 2] {
        let c = self.goal_centre(side);
        let half = self.config.goal.width_m / 2.0;
        [Point2::new(c.x, -half), Point2::new(c.x, half)]
    }

    /// The goal mouth as a segment on the goal line, post to post.
    #[must_use]
    pub fn goal_mouth(&self, side: GoalSide) -> Segment<World> {
        let [start, end] = self.posts(side);
        Segment { start, end }
    }

    /// True when `p` lies on the field (inside or on the border lines' outer edge).
    #[must_use]
    pub fn contains(&self, p: Point2<World>) -> bool {
        self.within_margin(p, 0.0)
    }

    /// True when `p` lies on the field or at most `margin_m` outside it.
    #[must_use]
    pub fn within_margin(&self, p: Point2<World>, margin_m: f64) -> bool {
        p.x.abs() <= self.half_length_m() + margin_m && p.y.abs() <= self.half_width_m() + margin_m
    }

    /// The transform from the world frame to the own-goal frame.
    #[must_use]
    pub fn world_to_goal(&self) -> Transform<World, Goal> {
        // goal = R(+π/2)·(world − c), c = own goal centre: (x, y) ↦ (−y, x + L/2).
        Transform::new(Vector2::new(0.0, self.half_length_m()), FRAC_PI_2)
    }

    /// The transform from the own-goal frame to the world frame.
    #[must_use]
    pub fn goal_to_world(&self) -> Transform<Goal, World> {
        self.world_to_goal().inverse()
    }

    /// Positions of the boundary poles, walking the pole rectangle
    /// counter-clockwise from its corner at (−x, −y), one every `spacing_m`.
    #[must_use]
    pub fn boundary_poles(&self) -> Vec<Point2<World>> {
        let p = &self.config.poles;
        let hx = self.half_length_m() + p.distance_outside_m;
        let hy = self.half_width_m() + p.distance_outside_m;
        let corners = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy)];
        let perimeter = 4.0 * (hx + hy);
        // Whole number of gaps closest to the requested spacing, so the walk closes.
        let count = (perimeter / p.spacing_m).round().max(4.0) as usize;
        let step = perimeter / count as f64;
        (0..count)
            .map(|i| {
                let mut s = i as f64 * step;
                for w in corners.windows(2) {
                    let (a, b): ((f64, f64), (f64, f64)) = (w[0], w[1]);
                    let len = (b.0 - a.0).abs() + (b.1 - a.1).abs();
                    if s <= len {
                        let t = s / len;
                        return Point2::new(a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                    }
                    s -= len;
                }
                Point2::new(corners[0].0, corners[0].1)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn defaults_are_valid_and_presets_differ() {
        let old = Field::new(FieldConfig::msl_2002()).unwrap();
        let new = Field::new(FieldConfig::msl_modern()).unwrap();
        assert_abs_diff_eq!(old.posts(GoalSide::Own)[1].y, 1.0);
        assert_abs_diff_eq!(new.posts(GoalSide::Opponent)[0].y, -1.2);
        assert_abs_diff_eq!(new.goal_centre(GoalSide::Own).x, -11.0);
    }

    #[test]
    fn goal_frame_axes() {
        let f = Field::default();
        let t = f.world_to_goal();
        let centre = t.point(f.goal_centre(GoalSide::Own));
        assert_abs_diff_eq!(centre.x, 0.0, epsilon = 1e-12);
        assert_abs_diff_eq!(centre.y, 0.0, epsilon = 1e-12);
        // World +x is goal +y; world −y is goal +x.
        let v = t.vector(Vector2::new(1.0, 0.0));
        assert_abs_diff_eq!(v.y, 1.0, epsilon = 1e-12);
        let w = t.vector(Vector2::new(0.0, -1.0));
        assert_abs_diff_eq!(w.x, 1.0, epsilon = 1e-12);
    }

    #[test]
    fn rejects_non_physical_values_naming_them() {
        let mut c = FieldConfig::msl_2002();
        c.goal.width_m = 6.0;
        let e = Field::new(c).unwrap_err().to_string();
        assert!(
            e.contains("goal.width_m") && e.contains("wider than the field"),
            "{e}"
        );
        let mut c = FieldConfig::msl_2002();
        c.length_m = f64::NAN;
        assert!(Field::new(c).unwrap_err().to_string().contains("length_m"));
        let mut c = FieldConfig::msl_2002();
        c.ball_radius_m = -0.1;
        assert!(
            Field::new(c)
                .unwrap_err()
                .to_string()
                .contains("ball_radius_m")
        );
    }

    #[test]
    fn toml_round_trip_and_unknown_fields() {
        let f = Field::new(FieldConfig::msl_modern()).unwrap();
        let text = toml::to_string(&f).unwrap();
        assert_eq!(Field::from_toml_str(&text).unwrap(), f);
        let bad = text.replace("length_m", "lenght_m");
        assert!(matches!(
            Field::from_toml_str(&bad),
            Err(FieldError::Toml(_))
        ));
        let nonphysical = text.replace("width_m = 14.0", "width_m = -14.0");
        assert!(matches!(
            Field::from_toml_str(&nonphysical),
            Err(FieldError::Bound(bounds::BoundError {
                name: "field.width_m",
                ..
            }))
        ));
    }

    #[test]
    fn containment() {
        let f = Field::default();
        assert!(f.contains(Point2::new(4.9, 2.4)));
        assert!(!f.contains(Point2::new(5.1, 0.0)));
        assert!(f.within_margin(Point2::new(5.4, 0.0), 0.5));
    }

    #[test]
    fn poles_lie_on_their_rectangle_evenly() {
        let f = Field::default();
        let poles = f.boundary_poles();
        assert_eq!(poles.len(), 95); // perimeter 38 m / 0.4 m
        for p in &poles {
            let on_x = (p.x.abs() - 6.0).abs() < 1e-9 && p.y.abs() <= 3.5 + 1e-9;
            let on_y = (p.y.abs() - 3.5).abs() < 1e-9 && p.x.abs() <= 6.0 + 1e-9;
            assert!(on_x || on_y, "{p:?}");
        }
        for w in poles.windows(2) {
            assert!(w[0].distance(w[1]) <= 0.4 + 1e-9);
        }
    }
}
