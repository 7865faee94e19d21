//! The fixed base colours (RGB) of the rendered scene.

/// Base colours of everything the renderer draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Palette;

impl Palette {
    /// Carpet.
    pub const GREEN: [u8; 3] = [40, 130, 40];
    /// Lines, goal outer faces, pole tops.
    pub const WHITE: [u8; 3] = [230, 230, 230];
    /// Blue goal inner faces.
    pub const BLUE: [u8; 3] = [20, 60, 190];
    /// Yellow goal inner faces.
    pub const YELLOW: [u8; 3] = [230, 200, 20];
    /// Ball.
    pub const ORANGE: [u8; 3] = [255, 110, 0];
    /// Robots and pole bases.
    pub const BLACK: [u8; 3] = [20, 20, 20];
    /// The camera's own robot body.
    pub const OWN_BODY: [u8; 3] = [50, 50, 50];
    /// The own kicker in front of the mirror (bare aluminium: no colour class).
    pub const KICKER: [u8; 3] = [160, 160, 165];
    /// Outside the mirror.
    pub const OUTSIDE_MIRROR: [u8; 3] = [0, 0, 0];
    /// Floor beyond the carpet.
    pub const GREY_FLOOR: [u8; 3] = [110, 110, 110];

    /// The inner-face colour of a goal.
    #[must_use]
    pub const fn goal(colour: field::GoalColour) -> [u8; 3] {
        match colour {
            field::GoalColour::Blue => Self::BLUE,
            field::GoalColour::Yellow => Self::YELLOW,
        }
    }
}
