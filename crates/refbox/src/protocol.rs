//! What the referee box's commands mean.
//!
//! The 2015 base-station protocol sends one ASCII character per command; team
//! commands are upper case for the cyan team and lower case for magenta. The
//! RefBox of later years sends `{"command": "START", "targetTeam": "..."}`
//! followed by a NUL byte instead, naming the team by its multicast address.
//! [`crate::Decoder`] reads both from the byte stream.

use messages::{GameEvent, SetPiece, StopCause};
use serde::{Deserialize, Serialize};

/// A team colour as the RefBox assigns it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TeamColour {
    /// Upper-case team commands.
    Cyan,
    /// Lower-case team commands.
    Magenta,
}

/// A half of the game (the commands `1`–`4`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Half {
    /// `1`.
    First,
    /// `2`.
    Second,
    /// `3`: first half of overtime.
    FirstOvertime,
    /// `4`: second half of overtime.
    SecondOvertime,
}

/// A command addressed to one team.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TeamCommand {
    /// A set piece for the team (kick-off `K`, free kick `F`, goal kick `G`,
    /// throw-in `T`, corner `C`, penalty `P`).
    SetPiece(SetPiece),
    /// `A`: a goal awarded to the team.
    GoalAwarded,
    /// `D`: a goal taken back.
    GoalRemoved,
    /// `O`: a robot of the team goes out for repair.
    RepairOut,
    /// `R`: red card.
    RedCard,
    /// `Y`: yellow card.
    YellowCard,
    /// `B`: second yellow card.
    DoubleYellow,
}

/// One referee command, with the team already resolved against ours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// `s`.
    Start,
    /// `S`.
    Stop,
    /// `N`.
    DroppedBall,
    /// `L`.
    Park,
    /// `h`.
    HalfTime,
    /// `e`: end of the regular time (overtime may follow).
    EndGame,
    /// `z`.
    GameOver,
    /// `Z`.
    Reset,
    /// `W`: sent by the RefBox when it accepts the connection.
    Welcome,
    /// `U` on, `u` off.
    TestMode {
        /// Test mode switched on.
        on: bool,
    },
    /// `1`–`4`.
    Half(Half),
    /// A team command; `ours` when it names our team.
    Team {
        /// The command names our team.
        ours: bool,
        /// What it says.
        command: TeamCommand,
    },
}

impl Command {
    /// The command a single byte stands for, `our` being our colour; `None` for
    /// a byte that is no command.
    #[must_use]
    pub fn from_byte(byte: u8, our: TeamColour) -> Option<Self> {
        let common = match byte {
            b's' => Some(Self::Start),
            b'S' => Some(Self::Stop),
            b'N' => Some(Self::DroppedBall),
            b'L' => Some(Self::Park),
            b'h' => Some(Self::HalfTime),
            b'e' => Some(Self::EndGame),
            b'z' => Some(Self::GameOver),
            b'Z' => Some(Self::Reset),
            b'W' => Some(Self::Welcome),
            b'U' => Some(Self::TestMode { on: true }),
            b'u' => Some(Self::TestMode { on: false }),
            b'1' => Some(Self::Half(Half::First)),
            b'2' => Some(Self::Half(Half::Second)),
            b'3' => Some(Self::Half(Half::FirstOvertime)),
            b'4' => Some(Self::Half(Half::SecondOvertime)),
            _ => None,
        };
        if common.is_some() {
            return common;
        }
        let command = team_command(byte.to_ascii_uppercase())?;
        let colour = if byte.is_ascii_uppercase() {
            TeamColour::Cyan
        } else {
            TeamColour::Magenta
        };
        Some(Self::Team {
            ours: colour == our,
            command,
        })
    }

    /// The command the newer RefBox names `name` (`"START"`, `"FREEKICK"`, …);
    /// `ours` tells whether its `targetTeam` is our team (ignored by commands
    /// for both teams).
    #[must_use]
    pub fn from_name(name: &str, ours: bool) -> Option<Self> {
        let team = |command| Some(Self::Team { ours, command });
        match name {
            "START" => Some(Self::Start),
            "STOP" => Some(Self::Stop),
            "DROP_BALL" => Some(Self::DroppedBall),
            "PARK" => Some(Self::Park),
            "HALF_TIME" => Some(Self::HalfTime),
            "END_GAME" | "END_PART" => Some(Self::EndGame),
            "GAMEOVER" => Some(Self::GameOver),
            "RESET" => Some(Self::Reset),
            "WELCOME" => Some(Self::Welcome),
            "TESTMODE_ON" => Some(Self::TestMode { on: true }),
            "TESTMODE_OFF" => Some(Self::TestMode { on: false }),
            "FIRST_HALF" => Some(Self::Half(Half::First)),
            "SECOND_HALF" => Some(Self::Half(Half::Second)),
            "FIRST_HALF_OVERTIME" => Some(Self::Half(Half::FirstOvertime)),
            "SECOND_HALF_OVERTIME" => Some(Self::Half(Half::SecondOvertime)),
            "KICKOFF" => team(TeamCommand::SetPiece(SetPiece::KickOff)),
            "FREEKICK" => team(TeamCommand::SetPiece(SetPiece::FreeKick)),
            "GOALKICK" => team(TeamCommand::SetPiece(SetPiece::GoalKick)),
            "THROWIN" => team(TeamCommand::SetPiece(SetPiece::ThrowIn)),
            "CORNER" => team(TeamCommand::SetPiece(SetPiece::Corner)),
            "PENALTY" => team(TeamCommand::SetPiece(SetPiece::Penalty)),
            "GOAL" => team(TeamCommand::GoalAwarded),
            "SUBGOAL" => team(TeamCommand::GoalRemoved),
            "REPAIR" => team(TeamCommand::RepairOut),
            "RED_CARD" => team(TeamCommand::RedCard),
            "YELLOW_CARD" => team(TeamCommand::YellowCard),
            "DOUBLE_YELLOW" => team(TeamCommand::DoubleYellow),
            _ => None,
        }
    }

    /// What the command means for the control loop: START plays, every command
    /// that interrupts play stops it; the others (welcome, halves, goals, cards,
    /// repairs, test mode) change nothing the keeper does.
    #[must_use]
    pub const fn event(self) -> Option<GameEvent> {
        let cause = match self {
            Self::Start => return Some(GameEvent::Start),
            Self::Stop => StopCause::Stop,
            Self::DroppedBall => StopCause::DroppedBall,
            Self::Park => StopCause::Park,
            Self::HalfTime | Self::EndGame => StopCause::EndOfPart,
            Self::GameOver => StopCause::GameOver,
            Self::Reset => StopCause::Reset,
            Self::Team {
                ours,
                command: TeamCommand::SetPiece(kind),
            } => StopCause::SetPiece { kind, ours },
            Self::Welcome | Self::TestMode { .. } | Self::Half(_) | Self::Team { .. } => {
                return None;
            }
        };
        Some(GameEvent::Stop(cause))
    }
}

/// The team command of an upper-case byte.
const fn team_command(upper: u8) -> Option<TeamCommand> {
    Some(match upper {
        b'K' => TeamCommand::SetPiece(SetPiece::KickOff),
        b'F' => TeamCommand::SetPiece(SetPiece::FreeKick),
        b'G' => TeamCommand::SetPiece(SetPiece::GoalKick),
        b'T' => TeamCommand::SetPiece(SetPiece::ThrowIn),
        b'C' => TeamCommand::SetPiece(SetPiece::Corner),
        b'P' => TeamCommand::SetPiece(SetPiece::Penalty),
        b'A' => TeamCommand::GoalAwarded,
        b'D' => TeamCommand::GoalRemoved,
        b'O' => TeamCommand::RepairOut,
        b'R' => TeamCommand::RedCard,
        b'Y' => TeamCommand::YellowCard,
        b'B' => TeamCommand::DoubleYellow,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_documented_character_is_a_command_and_case_picks_the_team() {
        let commands = b"sSNLhezZWUu1234KFGTCPADORYBkfgtcpadoryb";
        for &b in commands {
            assert!(
                Command::from_byte(b, TeamColour::Cyan).is_some(),
                "{}",
                b as char
            );
        }
        let f = |b, our| Command::from_byte(b, our);
        let free_kick = |ours| Command::Team {
            ours,
            command: TeamCommand::SetPiece(SetPiece::FreeKick),
        };
        assert_eq!(f(b'F', TeamColour::Cyan), Some(free_kick(true)));
        assert_eq!(f(b'F', TeamColour::Magenta), Some(free_kick(false)));
        assert_eq!(f(b'f', TeamColour::Magenta), Some(free_kick(true)));
        assert_eq!(f(b'f', TeamColour::Cyan), Some(free_kick(false)));
        // Upper and lower case of the common commands are different commands.
        assert_eq!(f(b's', TeamColour::Cyan), Some(Command::Start));
        assert_eq!(f(b'S', TeamColour::Cyan), Some(Command::Stop));
        assert_eq!(f(b'z', TeamColour::Cyan), Some(Command::GameOver));
        assert_eq!(f(b'Z', TeamColour::Cyan), Some(Command::Reset));
        for b in [b'x', b'X', b'q', b'?', b'#', b'0', 0xff] {
            assert_eq!(f(b, TeamColour::Cyan), None, "{b}");
        }
    }

    #[test]
    fn only_start_plays_and_set_pieces_stop_play_for_both_teams() {
        assert_eq!(Command::Start.event(), Some(GameEvent::Start));
        assert_eq!(
            Command::Stop.event(),
            Some(GameEvent::Stop(StopCause::Stop))
        );
        let penalty_against = Command::from_byte(b'P', TeamColour::Magenta).unwrap();
        assert_eq!(
            penalty_against.event(),
            Some(GameEvent::Stop(StopCause::SetPiece {
                kind: SetPiece::Penalty,
                ours: false
            }))
        );
        for b in *b"NLhezZKFGTCPkfgtcp" {
            let e = Command::from_byte(b, TeamColour::Cyan).unwrap().event();
            assert!(matches!(e, Some(GameEvent::Stop(_))), "{}", b as char);
        }
        for b in *b"WUu1234ADORYBadoryb" {
            let e = Command::from_byte(b, TeamColour::Cyan).unwrap().event();
            assert_eq!(e, None, "{}", b as char);
        }
    }
}
