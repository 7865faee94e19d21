//! The robot's replies: a state packet (the Scout's sensor mask, as
//! `Ndirect.c`'s `connect_robot` fixes it), the short replies of the GET_*
//! queries, or a NAK.
//!
//! State payload layout, 42 bytes, in the order `Ndirect.c`'s
//! `Process_State_Pkg` reads it (see docs/scout-protocol.md):
//!
//! | offset | bytes | field | unit |
//! |---|---|---|---|
//! | 0 | 16 | sonar ranges, sonar 0 first | inch (255 = no echo) |
//! | 16 | 3 | bumper bits, byte 0 = switches 0–7 | bit set |
//! | 19 | 2 | x | 1/10 inch (Sm16) |
//! | 21 | 2 | y | 1/10 inch |
//! | 23 | 2 | steering angle (heading) | 1/10 degree, 0–3599 |
//! | 25 | 2 | turret angle | 1/10 degree |
//! | 27 | 2 | right wheel speed (`STATE_VEL_RIGHT`) | 1/10 inch/s |
//! | 29 | 2 | left wheel speed (`STATE_VEL_LEFT`) | 1/10 inch/s |
//! | 31 | 2 | turret velocity | 1/10 degree/s |
//! | 33 | 2 | compass | 1/10 degree |
//! | 35 | 1 | motor status | bit set |
//! | 36 | 4 | controller clock | ticks, u32 LE |
//! | 40 | 1 | CPU battery voltage | raw ADC |
//! | 41 | 1 | motor battery voltage | raw ADC |

use super::{CodecError, CommandType, Packet, Sm16, exact};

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
    /// First velocity word: on the Scout the right wheel's speed, 1/10 inch/s
    /// (`Nclient.h`: `STATE_VEL_RIGHT` = `STATE_VEL_TRANS`).
    pub vel_right: Sm16,
    /// Second velocity word: the left wheel's speed, 1/10 inch/s
    /// (`STATE_VEL_LEFT` = `STATE_VEL_STEER`).
    pub vel_left: Sm16,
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
            self.vel_right,
            self.vel_left,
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
            vel_right: word(27),
            vel_left: word(29),
            turret_velocity: word(31),
            compass: word(33),
            motor_status: p[35],
            clock: u32::from_le_bytes([p[36], p[37], p[38], p[39]]),
            voltage_cpu: p[40],
            voltage_motors: p[41],
        })
    }
}

/// GET_SN's payload: the 16 sonar bytes and the clock (`Process_Sonar_Pkg`).
pub const SONAR_REPLY_LEN: usize = 20;
/// GET_RC's payload: x, y, steering, turret (`Process_Configuration_Pkg`).
pub const CONFIGURATION_REPLY_LEN: usize = 8;
/// GET_RV's payload: the three velocity words (`Process_Velocity_Pkg`).
pub const VELOCITY_REPLY_LEN: usize = 6;
/// GET_BP's payload: 3 bumper bytes and the clock (`Process_Bumper_Pkg`).
pub const BUMPER_REPLY_LEN: usize = 7;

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
    /// GET_SN: sonar ranges and the controller clock.
    Sonars {
        /// Ranges, inches; [`SONAR_NO_ECHO`] for no echo.
        sonars_in: [u8; 16],
        /// The controller's clock.
        clock: u32,
    },
    /// GET_RC: the odometry configuration.
    Configuration {
        /// x, 1/10 inch.
        x: Sm16,
        /// y, 1/10 inch.
        y: Sm16,
        /// Heading, 1/10 degree.
        steering: Sm16,
        /// Turret, 1/10 degree.
        turret: Sm16,
    },
    /// GET_RV: the velocity words (on the Scout right wheel, left wheel, turret).
    Velocities([Sm16; 3]),
    /// GET_BP: bumper bits and the controller clock.
    Bumpers {
        /// Bumper switch bits, byte 0 = switches 0–7.
        bumpers: [u8; 3],
        /// The controller's clock.
        clock: u32,
    },
    /// The robot refused a command. Ndirect reads nothing of a NAK's payload;
    /// the emulator sends the refused type byte, the link accepts any payload.
    Nak {
        /// The first payload byte, if any (the emulator: the refused type).
        rejected: Option<u8>,
    },
}

fn clock_at(p: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([p[at], p[at + 1], p[at + 2], p[at + 3]])
}

impl Reply {
    /// The command type this reply answers (`None` for a NAK).
    #[must_use]
    pub const fn answers(&self) -> Option<CommandType> {
        match self {
            Self::State { answers, .. } => Some(*answers),
            Self::Sonars { .. } => Some(CommandType::GetSn),
            Self::Configuration { .. } => Some(CommandType::GetRc),
            Self::Velocities(_) => Some(CommandType::GetRv),
            Self::Bumpers { .. } => Some(CommandType::GetBp),
            Self::Nak { .. } => None,
        }
    }

    /// The reply as a packet.
    #[must_use]
    pub fn to_packet(&self) -> Packet {
        let kind = self.answers().unwrap_or(CommandType::Nak).code();
        let payload = match self {
            Self::State { state, .. } => state.encode(),
            Self::Sonars { sonars_in, clock } => {
                let mut p = sonars_in.to_vec();
                p.extend_from_slice(&clock.to_le_bytes());
                p
            }
            Self::Configuration {
                x,
                y,
                steering,
                turret,
            } => [x, y, steering, turret]
                .iter()
                .flat_map(|w| w.to_le_bytes())
                .collect(),
            Self::Velocities(v) => v.iter().flat_map(|w| w.to_le_bytes()).collect(),
            Self::Bumpers { bumpers, clock } => {
                let mut p = bumpers.to_vec();
                p.extend_from_slice(&clock.to_le_bytes());
                p
            }
            Self::Nak { rejected } => rejected.iter().copied().collect(),
        };
        Packet::new(kind, payload)
    }

    /// The reply in a packet; the layout is chosen by the type byte, as
    /// `Ndirect.c`'s `Process_Robot_Resp` does.
    ///
    /// # Errors
    /// [`CodecError::UnknownType`] or [`CodecError::PayloadLength`].
    pub fn from_packet(packet: &Packet) -> Result<Self, CodecError> {
        let kind = packet.kind;
        let p = packet.payload.as_slice();
        let word = |at: usize| Sm16::from_le_bytes([p[at], p[at + 1]]);
        match CommandType::from_code(kind) {
            None => Err(CodecError::UnknownType(kind)),
            Some(CommandType::Nak) => Ok(Self::Nak {
                rejected: p.first().copied(),
            }),
            Some(CommandType::GetSn) => {
                exact(kind, p, SONAR_REPLY_LEN)?;
                let mut sonars_in = [0u8; 16];
                sonars_in.copy_from_slice(&p[..16]);
                Ok(Self::Sonars {
                    sonars_in,
                    clock: clock_at(p, 16),
                })
            }
            Some(CommandType::GetRc) => {
                exact(kind, p, CONFIGURATION_REPLY_LEN)?;
                Ok(Self::Configuration {
                    x: word(0),
                    y: word(2),
                    steering: word(4),
                    turret: word(6),
                })
            }
            Some(CommandType::GetRv) => {
                exact(kind, p, VELOCITY_REPLY_LEN)?;
                Ok(Self::Velocities([word(0), word(2), word(4)]))
            }
            Some(CommandType::GetBp) => {
                exact(kind, p, BUMPER_REPLY_LEN)?;
                Ok(Self::Bumpers {
                    bumpers: [p[0], p[1], p[2]],
                    clock: clock_at(p, 3),
                })
            }
            Some(answers) => Ok(Self::State {
                answers,
                state: RawState::decode(kind, p)?,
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
                vel_right: w[4], vel_left: w[5], turret_velocity: w[6],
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
    fn short_state_is_an_error_and_any_nak_is_a_nak() {
        assert!(Reply::from_packet(&Packet::new(7, vec![0; 41])).is_err());
        assert!(Reply::from_packet(&Packet::new(200, vec![0; 42])).is_err());
        assert_eq!(
            Reply::from_packet(&Packet::new(8, vec![])),
            Ok(Reply::Nak { rejected: None })
        );
        assert_eq!(
            Reply::from_packet(&Packet::new(8, vec![5, 9])),
            Ok(Reply::Nak { rejected: Some(5) })
        );
    }

    /// The GET_* replies have their own short layouts (`Ndirect.c`'s
    /// `Process_Sonar_Pkg`, `_Configuration_`, `_Velocity_`, `_Bumper_Pkg`).
    #[test]
    fn query_replies_have_their_own_short_layouts() {
        let mut sn = (0..16u8).collect::<Vec<_>>();
        sn.extend([4, 3, 2, 1]);
        assert_eq!(
            Reply::from_packet(&Packet::new(20, sn)),
            Ok(Reply::Sonars {
                sonars_in: std::array::from_fn(|i| i as u8),
                clock: 0x0102_0304,
            })
        );
        let rc =
            Reply::from_packet(&Packet::new(21, vec![1, 0, 2, 0x80, 0x10, 0x0E, 0, 0])).unwrap();
        assert_eq!(
            rc,
            Reply::Configuration {
                x: Sm16::new(1).unwrap(),
                y: Sm16::new(-2).unwrap(),
                steering: Sm16::new(3600).unwrap(),
                turret: Sm16::ZERO,
            }
        );
        assert_eq!(
            Reply::from_packet(&Packet::new(22, vec![10, 0, 10, 0x80, 0, 0])),
            Ok(Reply::Velocities([
                Sm16::new(10).unwrap(),
                Sm16::new(-10).unwrap(),
                Sm16::ZERO
            ]))
        );
        assert_eq!(
            Reply::from_packet(&Packet::new(27, vec![1, 0, 0, 9, 0, 0, 0])),
            Ok(Reply::Bumpers {
                bumpers: [1, 0, 0],
                clock: 9
            })
        );
        for (kind, len) in [(20u8, 20usize), (21, 8), (22, 6), (27, 7)] {
            assert!(Reply::from_packet(&Packet::new(kind, vec![0; 42])).is_err());
            assert!(Reply::from_packet(&Packet::new(kind, vec![0; len + 1])).is_err());
        }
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
