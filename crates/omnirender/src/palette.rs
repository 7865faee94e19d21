//! What each pixel shows ([`Surface`], the renderer's own class of a pixel)
//! and the colours surfaces are drawn in ([`Palette`]).

use omnivision::ColourClass;
use serde::{Deserialize, Serialize};

/// The surface a pixel's ray meets first: the renderer's ground truth of what
/// the pixel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Surface {
    /// Beyond the mirror rim.
    OutsideMirror = 0,
    /// The camera's own robot, inside the body radius.
    OwnBody = 1,
    /// Green carpet (the floor inside the goals too).
    Carpet = 2,
    /// A white line on the carpet.
    Line = 3,
    /// An inner face of the blue goal.
    BlueGoal = 4,
    /// An inner face of the yellow goal.
    YellowGoal = 5,
    /// A goal's white outer face.
    GoalOuter = 6,
    /// The ball.
    Ball = 7,
    /// Another robot.
    Robot = 8,
    /// A boundary pole's black lower part.
    PoleBase = 9,
    /// A boundary pole's white upper part or top.
    PoleTop = 10,
    /// The grey floor beyond the carpet.
    GreyFloor = 11,
    /// The own kicker in front of the mirror.
    Kicker = 12,
}

impl Surface {
    /// Every surface, by its number.
    pub const ALL: [Self; 13] = [
        Self::OutsideMirror,
        Self::OwnBody,
        Self::Carpet,
        Self::Line,
        Self::BlueGoal,
        Self::YellowGoal,
        Self::GoalOuter,
        Self::Ball,
        Self::Robot,
        Self::PoleBase,
        Self::PoleTop,
        Self::GreyFloor,
        Self::Kicker,
    ];

    /// The surface numbered `n` (as written in a label image).
    #[must_use]
    pub fn from_u8(n: u8) -> Option<Self> {
        Self::ALL.get(usize::from(n)).copied()
    }

    /// The colour class a perfect colour table gives this surface (`Unknown`
    /// for the own body and beyond the rim: outside the annulus, never
    /// classified).
    #[must_use]
    pub const fn class(self) -> ColourClass {
        match self {
            Self::Carpet => ColourClass::Green,
            Self::Line | Self::GoalOuter | Self::PoleTop => ColourClass::White,
            Self::BlueGoal => ColourClass::Blue,
            Self::YellowGoal => ColourClass::Yellow,
            Self::Ball => ColourClass::Orange,
            Self::Robot | Self::PoleBase => ColourClass::Black,
            Self::OutsideMirror | Self::OwnBody | Self::GreyFloor | Self::Kicker => {
                ColourClass::Unknown
            }
        }
    }

    /// The inner face of a goal of `colour`.
    #[must_use]
    pub const fn goal(colour: field::GoalColour) -> Self {
        match colour {
            field::GoalColour::Blue => Self::BlueGoal,
            field::GoalColour::Yellow => Self::YellowGoal,
        }
    }
}

/// The base colours (RGB) surfaces are drawn in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Palette {
    /// Carpet. Default: `[40,130,40]`.
    pub carpet: [u8; 3],
    /// Lines, goal outer faces, pole tops. Default: `[230,230,230]`.
    pub white: [u8; 3],
    /// Blue goal inner faces. Default: `[20,60,190]`.
    pub blue: [u8; 3],
    /// Yellow goal inner faces. Default: `[230,200,20]`.
    pub yellow: [u8; 3],
    /// Ball. Default: `[255,110,0]`.
    pub orange: [u8; 3],
    /// Robots and pole bases. Default: `[20,20,20]`.
    pub black: [u8; 3],
    /// The camera's own robot body. Default: `[50,50,50]`.
    pub own_body: [u8; 3],
    /// The own kicker in front of the mirror (bare aluminium: no colour class).
    /// Default: `[160,160,165]`.
    pub kicker: [u8; 3],
    /// Outside the mirror. Default: `[0,0,0]`.
    pub outside_mirror: [u8; 3],
    /// Floor beyond the carpet. Default: `[110,110,110]`.
    pub grey_floor: [u8; 3],
}

impl Palette {
    /// The colours of every committed and nominal set (docs/vision.md).
    pub const NOMINAL: Self = Self {
        carpet: [40, 130, 40],
        white: [230, 230, 230],
        blue: [20, 60, 190],
        yellow: [230, 200, 20],
        orange: [255, 110, 0],
        black: [20, 20, 20],
        own_body: [50, 50, 50],
        kicker: [160, 160, 165],
        outside_mirror: [0, 0, 0],
        grey_floor: [110, 110, 110],
    };

    /// The colour `surface` is drawn in.
    #[must_use]
    pub const fn colour(&self, surface: Surface) -> [u8; 3] {
        match surface {
            Surface::OutsideMirror => self.outside_mirror,
            Surface::OwnBody => self.own_body,
            Surface::Kicker => self.kicker,
            Surface::Carpet => self.carpet,
            Surface::Line | Surface::GoalOuter | Surface::PoleTop => self.white,
            Surface::BlueGoal => self.blue,
            Surface::YellowGoal => self.yellow,
            Surface::Ball => self.orange,
            Surface::Robot | Surface::PoleBase => self.black,
            Surface::GreyFloor => self.grey_floor,
        }
    }
}

impl Default for Palette {
    fn default() -> Self {
        Self::NOMINAL
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surfaces_number_themselves_and_classify_as_the_nominal_table_does() {
        let table = omnivision::ColourTable::default();
        for (i, s) in Surface::ALL.iter().enumerate() {
            assert_eq!(Surface::from_u8(i as u8), Some(*s));
            let [r, g, b] = Palette::NOMINAL.colour(*s);
            // The own body and the black beyond the rim are never classified
            // (outside the annulus), nor the kicker (the vision masks it).
            if !matches!(
                s,
                Surface::OwnBody | Surface::OutsideMirror | Surface::Kicker
            ) {
                assert_eq!(table.class(r, g, b), s.class(), "{s:?}");
            }
        }
        assert_eq!(Surface::from_u8(13), None);
    }
}
