//! The robot's replies: a state packet (default Scout sensor mask) or a NAK.
//!
//! State payload layout, 42 bytes, as this implementation sends and expects it
//! (see docs/scout-protocol.md for what is assumed):
//!
//! | offset | bytes | field | unit |
//! |---|---|---|---|
//! | 0 | 16 | sonar ranges, sonar 0 first | inch (255 = no echo) |
//! | 16 | 3 | bumper bits, byte 0 = switches 0–7 | bit set |
//! | 19 | 2 | x | 1/10 inch (Sm16) |
//! | 21 | 2 | y | 1/10 inch |
//! | 23 | 2 | steering angle (heading) | 1/10 degree |
//! | 25 | 2 | turret angle | 1/10 degree |
//! | 27 | 2 | translational velocity | 1/10 inch/s |
//! | 29 | 2 | steering velocity | 1/10 degree/s |
//! | 31 | 2 | turret velocity | 1/10 degree/s |
//! | 33 | 2 | compass | 1/10 degree |
//! | 35 | 1 | motor status | bit set |
//! | 36 | 4 | controller clock | ticks, u32 LE |
//! | 40 | 1 | CPU battery voltage | raw ADC |
//! | 41 | 1 | motor battery voltage | raw ADC |

use super::{CodecError, CommandType, Packet, Sm16};

/// Payload length of a state packet under the Scout's default sensor mask.
pub const STATE_LEN: usize = 42;
/// A sonar byte meaning "no echo in range".
pub const SONAR_NO_ECHO: u8 = 0xFF;

/// One state packet in the robot's units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RawState {
    /// Sonar ranges, inches; [`SONAR_NO_ECHO`] for no echo.
    pub sonars_in: [u8; 16],
    /// Bumper switch bits.
    pub bumpers: [u8; 3],
    /// Odometry x, 1/10 inch.
    pub x: Sm16,
    /// Odometry y, 1/10 inch.
    pub y: Sm16,
    /// Steering angle (the Scout's heading), 1/10 degree, counter-clockwise.
    pub steering: Sm16,
    /// Turret angle, 1/10 degree.
    pub turret: Sm16,
    /// Translational velocity, 1/10 inch/s.
    pub translational_velocity: Sm16,
    /// Steering (turn) velocity, 1/10 degree/s, counter-clockwise.
    pub steering_velocity: Sm16,
    /// Turret velocity, 1/10 degree/s.
    pub turret_velocity: Sm16,
    /// Compass, 1/10 degree.
    pub compass: Sm16,
    /// Motor status bits.
    pub motor_status: u8,
    /// The controller's clock, in its ticks.
    pub clock: u32,
    /// CPU battery voltage, raw.
    pub voltage_cpu: u8,
    /// Motor battery voltage, raw.
    pub voltage_motors: u8,
}

impl RawState {
    /// The 42 payload bytes.
    #[must_use]
    pub fn encode(&self) -> Vec<u8> {
        let mut p = Vec::with_capacity(STATE_LEN);
        p.extend_from_slice(&self.sonars_in);
        p.extend_from_slice(&self.bumpers);
        for w in [
            self.x,
            self.y,
            self.steering,
            self.turret,
            self.translational_velocity,
            self.steering_velocity,
            self.turret_velocity,
            self.compass,
        ] {
            p.extend_from_slice(&w.to_le_bytes());
        }
        p.push(self.motor_status);
        p.extend_from_slice(&self.clock.to_le_bytes());
        p.push(self.voltage_cpu);
        p.push(self.voltage_motors);
        p
    }

    /// Decodes a state payload.
    ///
    /// # Errors
    /// [`CodecError::PayloadLength`] unless it is exactly [`STATE_LEN`] bytes.
    pub fn decode(kind: u8, p: &[u8]) -> Result<Self, CodecError> {
        let Ok(p) = <&[u8; STATE_LEN]>::try_from(p) else {
            return Err(CodecError::PayloadLength {
                kind,
                got: p.len(),
                expected: STATE_LEN,
            });
        };
        let word = |at: usize| Sm16::from_le_bytes([p[at], p[at + 1]]);
        let mut sonars_in = [0u8; 16];
        sonars_in.copy_from_slice(&p[..16]);
        Ok(Self {
            sonars_in,
            bumpers: [p[16], p[17], p[18]],
            x: word(19),
            y: word(21),
            steering: word(23),
            turret: word(25),
            translational_velocity: word(27),
            steering_velocity: word(29),
            turret_velocity: word(31),
            compass: word(33),
            motor_status: p[35],
            clock: u32::from_le_bytes([p[36], p[37], p[38], p[39]]),
            voltage_cpu: p[40],
            voltage_motors: p[41],
        })
    }
}

/// What the robot sends back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reply {
    /// The command of type `answers` was executed; here is the state.
    State {
        /// The command answered (the reply's type byte).
        answers: CommandType,
        /// The robot's state after the command.
        state: RawState,
    },
    /// The robot refused a command; `rejected` is the type byte it refused.
    Nak {
        /// Type byte of the refused packet (0 when it could not tell).
        rejected: u8,
    },
}

impl Reply {
    /// The reply as a packet.
    #[must_use]
    pub fn to_packet(&self) -> Packet {
        match self {
            Self::State { answers, state } => Packet::new(answers.code(), state.encode()),
            Self::Nak { rejected } => Packet::new(CommandType::Nak.code(), vec![*rejected]),
        }
    }

    /// The reply in a packet.
    ///
    /// # Errors
    /// [`CodecError::UnknownType`] or [`CodecError::PayloadLength`].
    pub fn from_packet(packet: &Packet) -> Result<Self, CodecError> {
        let kind = packet.kind;
        match CommandType::from_code(kind) {
            None => Err(CodecError::UnknownType(kind)),
            Some(CommandType::Nak) => match packet.payload.as_slice() {
                [rejected] => Ok(Self::Nak {
                    rejected: *rejected,
                }),
                other => Err(CodecError::PayloadLength {
                    kind,
                    got: other.len(),
                    expected: 1,
                }),
            },
            Some(answers) => Ok(Self::State {
                answers,
                state: RawState::decode(kind, &packet.payload)?,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sm() -> impl Strategy<Value = Sm16> {
        (-32767i64..=32767).prop_map(|v| Sm16::new(v).unwrap())
    }

    prop_compose! {
        fn raw_state()(sonars_in in proptest::array::uniform16(any::<u8>()),
                       bumpers in proptest::array::uniform3(any::<u8>()),
                       w in proptest::array::uniform8(sm()),
                       motor_status in any::<u8>(), clock in any::<u32>(),
                       voltage_cpu in any::<u8>(), voltage_motors in any::<u8>()) -> RawState {
            RawState {
                sonars_in, bumpers, x: w[0], y: w[1], steering: w[2], turret: w[3],
                translational_velocity: w[4], steering_velocity: w[5], turret_velocity: w[6],
                compass: w[7], motor_status, clock, voltage_cpu, voltage_motors,
            }
        }
    }

    #[test]
    fn layout_offsets() {
        let s = RawState {
            x: Sm16::new(-2).unwrap(),
            steering: Sm16::new(900).unwrap(),
            clock: 0x0403_0201,
            voltage_motors: 77,
            ..RawState::default()
        };
        let p = s.encode();
        assert_eq!(p.len(), STATE_LEN);
        assert_eq!(p[19..21], [0x02, 0x80]);
        assert_eq!(p[23..25], 900u16.to_le_bytes());
        assert_eq!(p[36..40], [1, 2, 3, 4]);
        assert_eq!(p[41], 77);
    }

    #[test]
    fn short_state_and_bad_nak_are_errors() {
        assert!(Reply::from_packet(&Packet::new(7, vec![0; 41])).is_err());
        assert!(Reply::from_packet(&Packet::new(8, vec![])).is_err());
        assert!(Reply::from_packet(&Packet::new(200, vec![0; 42])).is_err());
        assert_eq!(
            Reply::from_packet(&Packet::new(8, vec![5])),
            Ok(Reply::Nak { rejected: 5 })
        );
    }

    proptest! {
        #[test]
        fn state_round_trips(s in raw_state(), answers in prop_oneof![Just(CommandType::Gs), Just(CommandType::Vm)]) {
            let r = Reply::State { answers, state: s };
            prop_assert_eq!(Reply::from_packet(&r.to_packet()).unwrap(), r);
        }

        #[test]
        fn arbitrary_replies_never_panic(kind in any::<u8>(), payload in proptest::collection::vec(any::<u8>(), 0..60)) {
            let _ = Reply::from_packet(&Packet::new(kind, payload));
        }
    }
}
