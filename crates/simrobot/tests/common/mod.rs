//! Shared helpers of the simulated robot's tests.

use field::Field;
use sim::{ArcStart, BodyShape};
use simrobot::Arena;

/// A Scout-sized keeper on the default field, placed for each shot on a 1.2 m
/// arc facing the ball (a placed ball: the arc start is unused).
pub fn arena() -> Arena {
    Arena {
        field: Field::default(),
        footprint: BodyShape::stadium(0.6, 0.42, 13),
        start: ArcStart {
            radius_m: 1.2,
            alpha_star_rad: 0.0,
            ball_gap_m: 0.0,
        },
    }
}
