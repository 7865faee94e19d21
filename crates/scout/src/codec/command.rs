//! The host's commands and their type codes.
//!
//! Motion commands carry three axes (translation, steering, turret in the
//! synchro-drive heritage of the protocol). On the Scout, a differential drive,
//! VM's first two axes are the two wheel speeds in 1/10 inch/s; which wheel comes
//! first is a per-robot setting ([`crate::WheelOrder`]), applied by the link.

use super::{CodecError, Packet, Sm16, exact};

/// The type byte of each packet the protocol defines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum CommandType {
    /// Set accelerations (three axes).
    Ac = 1,
    /// Set speed limits (three axes).
    Sp = 2,
    /// Position-relative move (three axes).
    Pr = 3,
    /// Velocity mode (three axes; on the Scout the wheel speeds).
    Vm = 5,
    /// Get state.
    Gs = 7,
    /// Negative acknowledgement (robot to host).
    Nak = 8,
    /// Stop (brake to zero speed).
    St = 9,
    /// Limp (motors unpowered).
    Lp = 10,
    /// Define position (x, y) of the odometry.
    Dp = 12,
    /// Zero the robot (re-home steering and turret).
    Zr = 13,
    /// Configure the sonars (firing rate and order).
    ConfSn = 15,
    /// Configure the robot's own command timeout.
    ConfTm = 18,
    /// Get the sonar readings.
    GetSn = 20,
    /// Get the robot configuration (x, y, steering, turret).
    GetRc = 21,
    /// Get the robot velocities.
    GetRv = 22,
    /// Get the bumpers.
    GetBp = 27,
    /// Define the steering and turret angles of the odometry.
    Da = 30,
    /// Wait until the axes have stopped, with a timeout.
    Ws = 31,
}

impl CommandType {
    /// The type byte.
    #[must_use]
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The protocol's short name, e.g. `"VM"`.
    #[must_use]
    pub const fn mnemonic(self) -> &'static str {
        match self {
            Self::Ac => "AC",
            Self::Sp => "SP",
            Self::Pr => "PR",
            Self::Vm => "VM",
            Self::Gs => "GS",
            Self::Nak => "NAK",
            Self::St => "ST",
            Self::Lp => "LP",
            Self::Dp => "DP",
            Self::Zr => "ZR",
            Self::ConfSn => "CONF_SN",
            Self::ConfTm => "CONF_TM",
            Self::GetSn => "GET_SN",
            Self::GetRc => "GET_RC",
            Self::GetRv => "GET_RV",
            Self::GetBp => "GET_BP",
            Self::Da => "DA",
            Self::Ws => "WS",
        }
    }

    /// The type for a byte, if the protocol defines one.
    #[must_use]
    pub const fn from_code(code: u8) -> Option<Self> {
        Some(match code {
            1 => Self::Ac,
            2 => Self::Sp,
            3 => Self::Pr,
            5 => Self::Vm,
            7 => Self::Gs,
            8 => Self::Nak,
            9 => Self::St,
            10 => Self::Lp,
            12 => Self::Dp,
            13 => Self::Zr,
            15 => Self::ConfSn,
            18 => Self::ConfTm,
            20 => Self::GetSn,
            21 => Self::GetRc,
            22 => Self::GetRv,
            27 => Self::GetBp,
            30 => Self::Da,
            31 => Self::Ws,
            _ => return None,
        })
    }
}

/// Number of slots in a CONF_SN firing order.
pub const SONAR_ORDER_SLOTS: usize = 16;
/// Ends a CONF_SN firing order (Ndirect's `conf_sn`: "terminate the order list by a 255").
pub const SONAR_ORDER_END: u8 = 0xFF;
/// Headings (DA's steering argument, the state packet's steering word) run
/// over `0..HEADING_TICKS` tenths of a degree.
pub const HEADING_TICKS: i16 = 3600;

/// A host-to-robot command with its arguments in the robot's units.
///
/// Payload layouts follow Nomadic's `Ndirect.c` (see docs/scout-protocol.md).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Command {
    /// Accelerations per axis (1/10 inch/s² or 1/10 degree/s²); Ndirect sends
    /// magnitudes only.
    Ac([Sm16; 3]),
    /// Speed limits per axis (1/10 inch/s or 1/10 degree/s), magnitudes.
    Sp([Sm16; 3]),
    /// Relative move per axis (1/10 inch or 1/10 degree).
    Pr([Sm16; 3]),
    /// Velocities per axis; on the Scout the wheel speeds, 1/10 inch/s.
    Vm([Sm16; 3]),
    /// Get state.
    Gs,
    /// Stop.
    St,
    /// Limp.
    Lp,
    /// Define the odometry position, 1/10 inch.
    Dp {
        /// x, 1/10 inch.
        x: Sm16,
        /// y, 1/10 inch.
        y: Sm16,
    },
    /// Zero the robot.
    Zr,
    /// Configure the sonars: one byte of firing rate, sixteen of order.
    ConfSn {
        /// Time between firings, in units of 4 ms (0 switches the sonars off).
        rate_4ms: u8,
        /// Sonar indices in firing order; the list ends at the first
        /// [`SONAR_ORDER_END`].
        order: [u8; SONAR_ORDER_SLOTS],
    },
    /// The robot stops by itself when no command arrived for this long: one
    /// unsigned byte.
    ConfTm {
        /// Timeout, whole seconds; 0 disables the robot's timeout.
        timeout_s: u8,
    },
    /// Get sonars.
    GetSn,
    /// Get configuration.
    GetRc,
    /// Get velocities.
    GetRv,
    /// Get bumpers.
    GetBp,
    /// Define the odometry angles, 1/10 degree.
    Da {
        /// Steering angle (the Scout's heading), 1/10 degree, `0..3600`.
        steering: Sm16,
        /// Turret angle, 1/10 degree.
        turret: Sm16,
    },
    /// Wait for the flagged axes to stop, at most `timeout_s`: four single bytes.
    Ws {
        /// Per axis (translation, steering, turret): wait for it.
        axes: [bool; 3],
        /// Timeout, whole seconds.
        timeout_s: u8,
    },
}

fn words(values: &[Sm16]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn read_words<const N: usize>(kind: u8, payload: &[u8]) -> Result<[Sm16; N], CodecError> {
    let p = exact(kind, payload, 2 * N)?;
    let mut out = [Sm16::ZERO; N];
    for (slot, pair) in out.iter_mut().zip(p.chunks_exact(2)) {
        *slot = Sm16::from_le_bytes([pair[0], pair[1]]);
    }
    Ok(out)
}

fn flag(kind: u8, byte: u8) -> Result<bool, CodecError> {
    match byte {
        0 => Ok(false),
        1 => Ok(true),
        other => Err(CodecError::InvalidField {
            kind,
            field: "WS axis flag",
            value: i64::from(other),
        }),
    }
}

impl Command {
    /// The packet type.
    #[must_use]
    pub const fn kind(&self) -> CommandType {
        match self {
            Self::Ac(_) => CommandType::Ac,
            Self::Sp(_) => CommandType::Sp,
            Self::Pr(_) => CommandType::Pr,
            Self::Vm(_) => CommandType::Vm,
            Self::Gs => CommandType::Gs,
            Self::St => CommandType::St,
            Self::Lp => CommandType::Lp,
            Self::Dp { .. } => CommandType::Dp,
            Self::Zr => CommandType::Zr,
            Self::ConfSn { .. } => CommandType::ConfSn,
            Self::ConfTm { .. } => CommandType::ConfTm,
            Self::GetSn => CommandType::GetSn,
            Self::GetRc => CommandType::GetRc,
            Self::GetRv => CommandType::GetRv,
            Self::GetBp => CommandType::GetBp,
            Self::Da { .. } => CommandType::Da,
            Self::Ws { .. } => CommandType::Ws,
        }
    }

    /// Whether a link may resend it after a lost reply: only the queries, which
    /// change nothing on the robot. Ndirect resends nothing (`RE_XMIT` 0); a
    /// motion command is never resent, since a newer one may already be due.
    #[must_use]
    pub const fn is_query(&self) -> bool {
        matches!(
            self,
            Self::Gs | Self::GetSn | Self::GetRc | Self::GetRv | Self::GetBp
        )
    }

    /// The command as a packet.
    #[must_use]
    pub fn to_packet(&self) -> Packet {
        let payload = match self {
            Self::Ac(a) | Self::Sp(a) | Self::Pr(a) | Self::Vm(a) => words(a),
            Self::Gs
            | Self::St
            | Self::Lp
            | Self::Zr
            | Self::GetSn
            | Self::GetRc
            | Self::GetRv
            | Self::GetBp => Vec::new(),
            Self::Dp { x, y } => words(&[*x, *y]),
            Self::ConfSn { rate_4ms, order } => {
                let mut p = vec![*rate_4ms];
                p.extend_from_slice(order);
                p
            }
            Self::ConfTm { timeout_s } => vec![*timeout_s],
            Self::Da { steering, turret } => words(&[*steering, *turret]),
            Self::Ws { axes, timeout_s } => vec![
                u8::from(axes[0]),
                u8::from(axes[1]),
                u8::from(axes[2]),
                *timeout_s,
            ],
        };
        Packet::new(self.kind().code(), payload)
    }

    /// The command in a packet, checking the payload against its type. Sizes
    /// are Ndirect's, so anything else is refused, as a Scout would.
    ///
    /// # Errors
    /// [`CodecError::UnknownType`], [`CodecError::PayloadLength`] or
    /// [`CodecError::InvalidField`] for a malformed command (the robot NAKs it).
    pub fn from_packet(packet: &Packet) -> Result<Self, CodecError> {
        let kind = packet.kind;
        let p = packet.payload.as_slice();
        let ty = CommandType::from_code(kind).ok_or(CodecError::UnknownType(kind))?;
        let cmd = match ty {
            CommandType::Ac => Self::Ac(read_words(kind, p)?),
            CommandType::Sp => Self::Sp(read_words(kind, p)?),
            CommandType::Pr => Self::Pr(read_words(kind, p)?),
            CommandType::Vm => Self::Vm(read_words(kind, p)?),
            CommandType::Gs => no_args(kind, p, Self::Gs)?,
            CommandType::Nak => return Err(CodecError::UnknownType(kind)),
            CommandType::St => no_args(kind, p, Self::St)?,
            CommandType::Lp => no_args(kind, p, Self::Lp)?,
            CommandType::Dp => {
                let [x, y] = read_words(kind, p)?;
                Self::Dp { x, y }
            }
            CommandType::Zr => no_args(kind, p, Self::Zr)?,
            CommandType::ConfSn => {
                let p = exact(kind, p, 1 + SONAR_ORDER_SLOTS)?;
                let mut order = [SONAR_ORDER_END; SONAR_ORDER_SLOTS];
                order.copy_from_slice(&p[1..]);
                let listed = order.iter().take_while(|&&i| i != SONAR_ORDER_END);
                if let Some(&bad) = listed
                    .clone()
                    .find(|&&i| usize::from(i) >= SONAR_ORDER_SLOTS)
                {
                    return Err(CodecError::InvalidField {
                        kind,
                        field: "sonar index",
                        value: i64::from(bad),
                    });
                }
                Self::ConfSn {
                    rate_4ms: p[0],
                    order,
                }
            }
            CommandType::ConfTm => {
                let p = exact(kind, p, 1)?;
                Self::ConfTm { timeout_s: p[0] }
            }
            CommandType::GetSn => no_args(kind, p, Self::GetSn)?,
            CommandType::GetRc => no_args(kind, p, Self::GetRc)?,
            CommandType::GetRv => no_args(kind, p, Self::GetRv)?,
            CommandType::GetBp => no_args(kind, p, Self::GetBp)?,
            CommandType::Da => {
                let [steering, turret] = read_words(kind, p)?;
                Self::Da { steering, turret }
            }
            CommandType::Ws => {
                let p = exact(kind, p, 4)?;
                Self::Ws {
                    axes: [flag(kind, p[0])?, flag(kind, p[1])?, flag(kind, p[2])?],
                    timeout_s: p[3],
                }
            }
        };
        Ok(cmd)
    }
}

fn no_args(kind: u8, payload: &[u8], cmd: Command) -> Result<Command, CodecError> {
    exact(kind, payload, 0).map(|_| cmd)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sm() -> impl Strategy<Value = Sm16> {
        (-32767i64..=32767).prop_map(|v| Sm16::new(v).unwrap())
    }

    fn command() -> impl Strategy<Value = Command> {
        let axes = || proptest::array::uniform3(sm());
        prop_oneof![
            axes().prop_map(Command::Ac),
            axes().prop_map(Command::Sp),
            axes().prop_map(Command::Pr),
            axes().prop_map(Command::Vm),
            Just(Command::Gs),
            Just(Command::St),
            Just(Command::Lp),
            (sm(), sm()).prop_map(|(x, y)| Command::Dp { x, y }),
            Just(Command::Zr),
            (
                any::<u8>(),
                proptest::array::uniform16(prop_oneof![0u8..16, Just(SONAR_ORDER_END)])
            )
                .prop_map(|(rate_4ms, order)| Command::ConfSn { rate_4ms, order }),
            any::<u8>().prop_map(|timeout_s| Command::ConfTm { timeout_s }),
            Just(Command::GetSn),
            Just(Command::GetRc),
            Just(Command::GetRv),
            Just(Command::GetBp),
            (sm(), sm()).prop_map(|(steering, turret)| Command::Da { steering, turret }),
            (proptest::array::uniform3(any::<bool>()), any::<u8>())
                .prop_map(|(axes, timeout_s)| Command::Ws { axes, timeout_s }),
        ]
    }

    #[test]
    fn type_codes_match_the_protocol() {
        let codes: Vec<u8> = [
            CommandType::Ac,
            CommandType::Sp,
            CommandType::Pr,
            CommandType::Vm,
            CommandType::Gs,
            CommandType::Nak,
            CommandType::St,
            CommandType::Lp,
            CommandType::Dp,
            CommandType::Zr,
            CommandType::ConfSn,
            CommandType::ConfTm,
            CommandType::GetSn,
            CommandType::GetRc,
            CommandType::GetRv,
            CommandType::GetBp,
            CommandType::Da,
            CommandType::Ws,
        ]
        .iter()
        .map(|t| t.code())
        .collect();
        assert_eq!(
            codes,
            [
                1, 2, 3, 5, 7, 8, 9, 10, 12, 13, 15, 18, 20, 21, 22, 27, 30, 31
            ]
        );
        for c in 0..=255u8 {
            if let Some(t) = CommandType::from_code(c) {
                assert_eq!(t.code(), c);
            }
        }
    }

    #[test]
    fn vm_wire_bytes() {
        let vm = Command::Vm([
            Sm16::new(100).unwrap(),
            Sm16::new(-100).unwrap(),
            Sm16::ZERO,
        ]);
        let wire = vm.to_packet().encode().unwrap();
        assert_eq!(
            wire[..10],
            [0x01, 0x08, 0x00, 0x05, 0x64, 0x00, 0x64, 0x80, 0x00, 0x00]
        );
    }

    #[test]
    fn malformed_commands_are_errors() {
        assert_eq!(
            Command::from_packet(&Packet::new(4, vec![])),
            Err(CodecError::UnknownType(4))
        );
        assert!(matches!(
            Command::from_packet(&Packet::new(5, vec![0; 5])),
            Err(CodecError::PayloadLength {
                kind: 5,
                got: 5,
                expected: 6
            })
        ));
        assert!(Command::from_packet(&Packet::new(7, vec![1])).is_err());
        assert!(
            Command::from_packet(&Packet::new(18, vec![1, 0])).is_err(),
            "CONF_TM as a 16-bit word"
        );
        let mut sn = vec![15];
        sn.extend([16u8; 16]);
        assert!(
            Command::from_packet(&Packet::new(15, sn)).is_err(),
            "sonar index 16"
        );
        let mut sn = vec![15, 0];
        sn.extend([16u8; 16]);
        assert!(
            Command::from_packet(&Packet::new(15, sn)).is_err(),
            "CONF_SN with a 16-bit rate"
        );
        assert!(
            Command::from_packet(&Packet::new(31, vec![2, 0, 0, 1])).is_err(),
            "WS flag 2"
        );
        assert!(
            Command::from_packet(&Packet::new(31, vec![1, 0, 0, 0, 0, 0, 5, 0])).is_err(),
            "WS as 16-bit words"
        );
    }

    /// The length field of every command is the one `Ndirect.c` writes
    /// (`stuff_length_type`/`stuff_*_int` calls: type + payload + checksum).
    #[test]
    fn length_fields_are_ndirects() {
        let z = Sm16::ZERO;
        let order = [SONAR_ORDER_END; SONAR_ORDER_SLOTS];
        let cases = [
            (Command::Ac([z; 3]), 8),
            (Command::Sp([z; 3]), 8),
            (Command::Pr([z; 3]), 8),
            (Command::Vm([z; 3]), 8),
            (Command::Gs, 2),
            (Command::St, 2),
            (Command::Lp, 2),
            (Command::Dp { x: z, y: z }, 6),
            (Command::Zr, 2),
            (
                Command::ConfSn {
                    rate_4ms: 15,
                    order,
                },
                19,
            ),
            (Command::ConfTm { timeout_s: 1 }, 3),
            (Command::GetSn, 2),
            (Command::GetRc, 2),
            (Command::GetRv, 2),
            (Command::GetBp, 2),
            (
                Command::Da {
                    steering: z,
                    turret: z,
                },
                6,
            ),
            (
                Command::Ws {
                    axes: [true, true, false],
                    timeout_s: 5,
                },
                6,
            ),
        ];
        for (cmd, length) in cases {
            let wire = cmd.to_packet().encode().unwrap();
            assert_eq!(
                u16::from_le_bytes([wire[1], wire[2]]),
                length,
                "{}",
                cmd.kind().mnemonic()
            );
        }
    }

    #[test]
    fn single_byte_arguments_on_the_wire() {
        let wire = Command::ConfTm { timeout_s: 1 }
            .to_packet()
            .encode()
            .unwrap();
        // 0x01 + 0x03 + 0x00 + 0x12 + 0x01 = 0x17
        assert_eq!(wire, [0x01, 0x03, 0x00, 0x12, 0x01, 0x17, 0x5C]);
        let ws = Command::Ws {
            axes: [true, false, true],
            timeout_s: 9,
        };
        assert_eq!(ws.to_packet().payload, [1, 0, 1, 9]);
        let mut order = [SONAR_ORDER_END; SONAR_ORDER_SLOTS];
        order[0] = 3;
        let sn = Command::ConfSn {
            rate_4ms: 15,
            order,
        }
        .to_packet()
        .payload;
        assert_eq!(sn.len(), 17);
        assert_eq!(sn[..3], [15, 3, 0xFF]);
    }

    proptest! {
        #[test]
        fn commands_round_trip(cmd in command()) {
            let bytes = cmd.to_packet().encode().unwrap();
            let mut d = crate::codec::Decoder::new();
            d.push(&bytes);
            let packet = d.next_packet().unwrap();
            prop_assert_eq!(Command::from_packet(&packet).unwrap(), cmd);
        }

        #[test]
        fn arbitrary_packets_never_panic(kind in any::<u8>(), payload in proptest::collection::vec(any::<u8>(), 0..40)) {
            let _ = Command::from_packet(&Packet::new(kind, payload));
        }
    }
}
