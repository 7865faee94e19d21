//! The simulated Scout behind the emulator: what the robot does with each
//! command, pure and stepped by the caller. It follows Nomadic's `Ndirect.c`
//! and `Nclient.h` (see docs/scout-protocol.md): payload sizes other than
//! Ndirect's are NAKed, the GET_* queries get their short replies, the state's
//! velocity words are the wheel speeds, headings are reported in 0–3599.

use kinematics::{DiffDrive, Twist, WheelSpeeds};
use std::time::Duration;

use field::{Pose2, World};
use hardware::{HardwareError, SonarRange, sonar_bearing_rad};

use crate::WheelOrder;
use crate::codec::command::{HEADING_TICKS, SONAR_ORDER_END, SONAR_ORDER_SLOTS};
use crate::codec::state::SONAR_NO_ECHO;
use crate::codec::{Command, CommandType, Packet, RawState, Reply, Sm16};
use crate::units::{
    NCLIENT_TRACK_WIDTH_M, TENTH_DEGREE_RAD, TENTH_INCH_M, quantize, sonar_byte, vm_wheels,
};

/// The simulated robot and its surroundings.
#[derive(Clone, Debug, PartialEq)]
pub struct EmulatorConfig {
    /// Distance between the wheels, metres.
    pub track_width_m: f64,
    /// How this robot reads VM's arguments.
    pub wheel_order: WheelOrder,
    /// The robot drives in an empty box `[−x, x] × [−y, y]` (metres) whose walls
    /// the sonars see.
    pub arena_half_extent_m: [f64; 2],
    /// Distance of the sonar faces from the robot's centre, metres.
    pub sonar_ring_radius_m: f64,
    /// Wheel acceleration until an AC command sets another, m/s².
    pub wheel_accel_mps2: f64,
    /// Pose at power-up (also the odometry origin).
    pub initial_pose: Pose2<World>,
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        Self {
            track_width_m: NCLIENT_TRACK_WIDTH_M,
            wheel_order: WheelOrder::RightLeft,
            arena_half_extent_m: [2.0, 1.5],
            sonar_ring_radius_m: 0.2,
            wheel_accel_mps2: 4.0,
            initial_pose: Pose2::default(),
        }
    }
}

/// Motor status bit: motors powered (not limp).
pub const MOTORS_ON: u8 = 0x01;
/// Motor status bit: a wheel is turning.
pub const MOVING: u8 = 0x02;

/// The simulated Scout. Its odometry is perfect: the pose it reports is the
/// pose it integrates.
#[derive(Clone, Debug)]
pub struct SimScout {
    config: EmulatorConfig,
    geometry: DiffDrive,
    pose: Pose2<World>,
    commanded: WheelSpeeds,
    wheels: WheelSpeeds,
    limp: bool,
    accel_mps2: f64,
    timeout: Option<Duration>,
    since_command: Duration,
    watchdog_tripped: bool,
    watchdog_stops: u32,
    clock: Duration,
    bumpers: u32,
    last_vm: Option<[Sm16; 3]>,
    vm_log: Vec<[Sm16; 3]>,
    sonars_on: [bool; SONAR_ORDER_SLOTS],
    received: [u32; 256],
    naks_sent: u32,
}

/// Most VM arguments kept in [`SimScout::vm_log`].
const VM_LOG_MAX: usize = 100_000;

impl SimScout {
    /// A robot at rest at its initial pose.
    ///
    /// # Errors
    /// For a bad track width or a non-positive acceleration.
    pub fn new(config: EmulatorConfig) -> Result<Self, HardwareError> {
        let geometry = DiffDrive::new(config.track_width_m)?;
        let accel =
            HardwareError::check_finite("wheel acceleration (m/s²)", config.wheel_accel_mps2)?;
        if accel <= 0.0 {
            return Err(HardwareError::OutOfRange {
                quantity: "wheel acceleration (m/s²)",
                value: accel,
                min: f64::MIN_POSITIVE,
                max: f64::MAX,
            });
        }
        Ok(Self {
            pose: config.initial_pose,
            geometry,
            commanded: WheelSpeeds::ZERO,
            wheels: WheelSpeeds::ZERO,
            limp: false,
            accel_mps2: accel,
            timeout: None,
            since_command: Duration::ZERO,
            watchdog_tripped: false,
            watchdog_stops: 0,
            clock: Duration::ZERO,
            bumpers: 0,
            last_vm: None,
            vm_log: Vec::new(),
            sonars_on: [false; SONAR_ORDER_SLOTS],
            received: [0; 256],
            naks_sent: 0,
            config,
        })
    }

    /// Handles one well-framed packet and returns the robot's reply: a state
    /// packet, a query's short reply, or a NAK for a malformed or unsupported
    /// command.
    pub fn handle(&mut self, packet: &Packet) -> Reply {
        self.received[usize::from(packet.kind)] += 1;
        let cmd = match Command::from_packet(packet) {
            Ok(cmd) if self.apply(&cmd) => cmd,
            Ok(_) | Err(_) => return self.nak(packet.kind),
        };
        self.since_command = Duration::ZERO;
        self.watchdog_tripped = false;
        let state = self.raw_state();
        match cmd {
            Command::GetSn => Reply::Sonars {
                sonars_in: state.sonars_in,
                clock: state.clock,
            },
            Command::GetRc => Reply::Configuration {
                x: state.x,
                y: state.y,
                steering: state.steering,
                turret: state.turret,
            },
            Command::GetRv => {
                Reply::Velocities([state.vel_right, state.vel_left, state.turret_velocity])
            }
            Command::GetBp => Reply::Bumpers {
                bumpers: state.bumpers,
                clock: state.clock,
            },
            other => Reply::State {
                answers: other.kind(),
                state,
            },
        }
    }

    /// Receives `packet` and refuses it unseen (an injected fault).
    pub fn refuse(&mut self, packet: &Packet) -> Reply {
        self.received[usize::from(packet.kind)] += 1;
        self.nak(packet.kind)
    }

    /// A NAK for packet type `kind` (counted); its one payload byte is the
    /// refused type (a guess: Ndirect reads no NAK payload).
    fn nak(&mut self, kind: u8) -> Reply {
        self.naks_sent += 1;
        Reply::Nak {
            rejected: Some(kind),
        }
    }

    /// Executes a decoded command; false when the robot refuses it.
    fn apply(&mut self, cmd: &Command) -> bool {
        match cmd {
            Command::Vm(args) => {
                self.commanded = vm_wheels(*args, self.config.wheel_order);
                self.limp = false;
                self.last_vm = Some(*args);
                if self.vm_log.len() < VM_LOG_MAX {
                    self.vm_log.push(*args);
                }
            }
            Command::Ac([a, b, _]) => {
                let ticks = a.get().unsigned_abs().max(b.get().unsigned_abs());
                if ticks == 0 {
                    return false;
                }
                self.accel_mps2 = f64::from(ticks) * TENTH_INCH_M;
            }
            Command::St => {
                self.commanded = WheelSpeeds::ZERO;
                self.limp = false;
            }
            Command::Lp => {
                self.commanded = WheelSpeeds::ZERO;
                self.limp = true;
            }
            Command::Dp { x, y } => {
                self.pose = Pose2::from_xy_heading(
                    f64::from(x.get()) * TENTH_INCH_M,
                    f64::from(y.get()) * TENTH_INCH_M,
                    self.pose.heading(),
                );
            }
            Command::Da { steering, .. } => {
                // The Scout reports 0–3599 and the Scout programs send only
                // that; a strict robot refuses the rest (a guess).
                if !(0..HEADING_TICKS).contains(&steering.get()) {
                    return false;
                }
                self.pose = Pose2::new(
                    self.pose.position,
                    f64::from(steering.get()) * TENTH_DEGREE_RAD,
                );
            }
            Command::Zr => self.pose = Pose2::default(),
            Command::ConfTm { timeout_s } => {
                self.timeout = (*timeout_s > 0).then(|| Duration::from_secs(u64::from(*timeout_s)));
            }
            Command::ConfSn { rate_4ms, order } => {
                self.sonars_on = [false; SONAR_ORDER_SLOTS];
                if *rate_4ms > 0 {
                    for &i in order.iter().take_while(|&&i| i != SONAR_ORDER_END) {
                        self.sonars_on[usize::from(i)] = true;
                    }
                }
            }
            // Position moves are not modelled: refuse rather than pretend.
            Command::Pr(_) => return false,
            Command::Sp(_)
            | Command::Ws { .. }
            | Command::Gs
            | Command::GetSn
            | Command::GetRc
            | Command::GetRv
            | Command::GetBp => {}
        }
        true
    }

    /// Advances the robot by `dt`: the command watchdog, the wheel ramps, and the
    /// exact unicycle motion of the wheel speeds over the step.
    pub fn step(&mut self, dt: Duration) {
        self.clock += dt;
        self.since_command += dt;
        if let Some(t) = self.timeout
            && self.since_command >= t
            && !self.watchdog_tripped
        {
            self.watchdog_tripped = true;
            if self.commanded != WheelSpeeds::ZERO || self.wheels != WheelSpeeds::ZERO {
                self.watchdog_stops += 1;
            }
            self.commanded = WheelSpeeds::ZERO;
        }
        let h = dt.as_secs_f64();
        if self.limp {
            self.wheels = WheelSpeeds::ZERO;
        } else {
            let max_dv = self.accel_mps2 * h;
            let ramp = |now: f64, target: f64| now + (target - now).clamp(-max_dv, max_dv);
            self.wheels = WheelSpeeds {
                left_mps: ramp(self.wheels.left_mps, self.commanded.left_mps),
                right_mps: ramp(self.wheels.right_mps, self.commanded.right_mps),
            };
        }
        let v = self.geometry.twist(self.wheels).unwrap_or(Twist::ZERO);
        let (u, w) = (v.linear_mps, v.angular_radps);
        let th = self.pose.heading();
        let (dx, dy) = if w.abs() < 1e-9 {
            (u * h * th.cos(), u * h * th.sin())
        } else {
            let r = u / w;
            (
                r * ((th + w * h).sin() - th.sin()),
                -r * ((th + w * h).cos() - th.cos()),
            )
        };
        self.pose = Pose2::from_xy_heading(
            self.pose.position.x + dx,
            self.pose.position.y + dy,
            th + w * h,
        );
    }

    /// Range from sonar `index`'s face to the arena wall along its axis.
    #[must_use]
    pub fn sonar(&self, index: usize) -> SonarRange {
        let dir = self.pose.heading() + sonar_bearing_rad(index);
        let (c, s) = (dir.cos(), dir.sin());
        let r = self.config.sonar_ring_radius_m;
        let o = [self.pose.position.x + r * c, self.pose.position.y + r * s];
        let d = [c, s];
        let mut t = f64::INFINITY;
        for axis in 0..2 {
            let bound = self.config.arena_half_extent_m[axis];
            if d[axis].abs() > 1e-12 {
                let wall = bound.copysign(d[axis]);
                t = t.min((wall - o[axis]) / d[axis]);
            }
        }
        if t.is_finite() {
            SonarRange::Echo(t.max(0.0))
        } else {
            SonarRange::NoEcho
        }
    }

    /// The state packet the robot would send now.
    #[must_use]
    pub fn raw_state(&self) -> RawState {
        let q = |v: f64, unit: f64| {
            quantize(v, unit).unwrap_or_else(|| {
                let limit = i64::from(Sm16::MAX);
                Sm16::new(if v < 0.0 { -limit } else { limit }).unwrap_or(Sm16::ZERO)
            })
        };
        let heading = Sm16::new(
            ((self.pose.heading() / TENTH_DEGREE_RAD).round() as i64)
                .rem_euclid(i64::from(HEADING_TICKS)),
        )
        .unwrap_or(Sm16::ZERO);
        let (first, second) = match self.config.wheel_order {
            WheelOrder::RightLeft => (self.wheels.right_mps, self.wheels.left_mps),
            WheelOrder::LeftRight => (self.wheels.left_mps, self.wheels.right_mps),
        };
        let mut status = 0;
        if !self.limp {
            status |= MOTORS_ON;
        }
        if self.wheels != WheelSpeeds::ZERO {
            status |= MOVING;
        }
        let b = self.bumpers.to_le_bytes();
        RawState {
            // Sonars not switched on by CONF_SN report no echo.
            sonars_in: std::array::from_fn(|i| {
                if self.sonars_on[i] {
                    sonar_byte(self.sonar(i))
                } else {
                    SONAR_NO_ECHO
                }
            }),
            bumpers: [b[0], b[1], b[2]],
            x: q(self.pose.position.x, TENTH_INCH_M),
            y: q(self.pose.position.y, TENTH_INCH_M),
            steering: heading,
            turret: Sm16::ZERO,
            vel_right: q(first, TENTH_INCH_M),
            vel_left: q(second, TENTH_INCH_M),
            turret_velocity: Sm16::ZERO,
            compass: heading,
            motor_status: status,
            // Milliseconds, wrapping like a free-running counter.
            clock: (self.clock.as_millis() % (1u128 << 32)) as u32,
            voltage_cpu: 130,
            voltage_motors: 125,
        }
    }

    /// Presses bumper switches (bit set, lower 24 bits used).
    pub fn set_bumpers(&mut self, pressed: u32) {
        self.bumpers = pressed & 0x00FF_FFFF;
    }

    /// Puts the robot at `pose` (its odometry, being perfect, follows): for
    /// tests that need a known pose, e.g. the sonar geometry.
    pub fn place(&mut self, pose: Pose2<World>) {
        self.pose = pose;
    }

    /// The integrated (true and odometry) pose.
    #[must_use]
    pub const fn pose(&self) -> Pose2<World> {
        self.pose
    }

    /// Actual wheel speeds.
    #[must_use]
    pub const fn wheels(&self) -> WheelSpeeds {
        self.wheels
    }

    /// Wheel speeds the robot is ramping to.
    #[must_use]
    pub const fn commanded(&self) -> WheelSpeeds {
        self.commanded
    }

    /// True when both wheels are at rest and asked to stay so.
    #[must_use]
    pub fn is_stopped(&self) -> bool {
        self.wheels == WheelSpeeds::ZERO && self.commanded == WheelSpeeds::ZERO
    }

    /// Motors unpowered (after LP).
    #[must_use]
    pub const fn is_limp(&self) -> bool {
        self.limp
    }

    /// The arguments of the last VM received.
    #[must_use]
    pub const fn last_vm(&self) -> Option<[Sm16; 3]> {
        self.last_vm
    }

    /// The arguments of every VM received, in order (the first 100 000).
    #[must_use]
    pub fn vm_log(&self) -> &[[Sm16; 3]] {
        &self.vm_log
    }

    /// Sonars switched on by the last CONF_SN.
    #[must_use]
    pub const fn sonars_on(&self) -> [bool; SONAR_ORDER_SLOTS] {
        self.sonars_on
    }

    /// Packets of type `kind` received (valid or not).
    #[must_use]
    pub fn received(&self, kind: CommandType) -> u32 {
        self.received[usize::from(kind.code())]
    }

    /// NAKs sent.
    #[must_use]
    pub const fn naks_sent(&self) -> u32 {
        self.naks_sent
    }

    /// Times the CONF_TM watchdog stopped moving wheels.
    #[must_use]
    pub const fn watchdog_stops(&self) -> u32 {
        self.watchdog_stops
    }

    /// The CONF_TM timeout in force.
    #[must_use]
    pub const fn command_timeout(&self) -> Option<Duration> {
        self.timeout
    }

    /// Acceleration limit in force, m/s².
    #[must_use]
    pub const fn wheel_accel_mps2(&self) -> f64 {
        self.accel_mps2
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use std::f64::consts::PI;

    fn vm(right: i64, left: i64) -> Packet {
        Command::Vm([
            Sm16::new(right).unwrap(),
            Sm16::new(left).unwrap(),
            Sm16::ZERO,
        ])
        .to_packet()
    }

    fn run(robot: &mut SimScout, seconds: f64) {
        let steps = (seconds / 0.001).round() as usize;
        for _ in 0..steps {
            robot.step(Duration::from_millis(1));
        }
    }

    #[test]
    fn drives_a_quarter_circle_exactly() {
        let mut r = SimScout::new(EmulatorConfig {
            wheel_accel_mps2: 1e6,
            ..EmulatorConfig::default()
        })
        .unwrap();
        // Right 0.254 m/s, left 0: ω = 0.254/b, radius b/2.
        assert!(matches!(r.handle(&vm(100, 0)), Reply::State { .. }));
        let b = NCLIENT_TRACK_WIDTH_M;
        let w = 0.254 / b;
        run(&mut r, (PI / 2.0) / w);
        let p = r.pose();
        assert_abs_diff_eq!(p.heading(), PI / 2.0, epsilon = 2e-3);
        assert_abs_diff_eq!(p.position.x, b / 2.0, epsilon = 1e-3);
        assert_abs_diff_eq!(p.position.y, b / 2.0, epsilon = 1e-3);
        let Reply::State { state, .. } = r.handle(&Command::Gs.to_packet()) else {
            panic!("no state")
        };
        assert_eq!(state.vel_right.get(), 100, "the right wheel's speed");
        assert_eq!(state.vel_left.get(), 0);
        assert_eq!(state.steering.get(), 900);
    }

    #[test]
    fn watchdog_stops_the_wheels_after_the_timeout() {
        let mut r = SimScout::new(EmulatorConfig::default()).unwrap();
        r.handle(&Command::ConfTm { timeout_s: 1 }.to_packet());
        r.handle(&vm(100, 100));
        run(&mut r, 0.99);
        assert!(
            r.wheels().left_mps > 0.2,
            "still driving before the timeout"
        );
        run(&mut r, 0.02);
        assert_eq!(r.commanded(), WheelSpeeds::ZERO);
        run(&mut r, 0.2);
        assert!(r.is_stopped());
        assert_eq!(r.watchdog_stops(), 1);
    }

    #[test]
    fn malformed_and_unsupported_commands_get_a_nak() {
        let mut r = SimScout::new(EmulatorConfig::default()).unwrap();
        let nak = |k| Reply::Nak { rejected: Some(k) };
        assert_eq!(r.handle(&Packet::new(5, vec![1, 2, 3])), nak(5));
        assert_eq!(r.handle(&Packet::new(99, vec![])), nak(99));
        assert_eq!(r.handle(&Command::Pr([Sm16::ZERO; 3]).to_packet()), nak(3));
        // CONF_TM as a 16-bit word, the mistake this crate once made.
        assert_eq!(r.handle(&Packet::new(18, vec![1, 0])), nak(18));
        let da = Command::Da {
            steering: Sm16::new(-900).unwrap(),
            turret: Sm16::ZERO,
        };
        assert_eq!(r.handle(&da.to_packet()), nak(30));
        assert_eq!(r.naks_sent(), 5);
        assert!(r.last_vm().is_none());
        assert_eq!(r.command_timeout(), None);
    }

    #[test]
    fn queries_get_short_replies_and_conf_tm_zero_disables() {
        let mut r = SimScout::new(EmulatorConfig::default()).unwrap();
        r.handle(&Command::ConfTm { timeout_s: 3 }.to_packet());
        assert_eq!(r.command_timeout(), Some(Duration::from_secs(3)));
        r.handle(&Command::ConfTm { timeout_s: 0 }.to_packet());
        assert_eq!(r.command_timeout(), None);
        for (cmd, len) in [
            (Command::GetSn, 20),
            (Command::GetRc, 8),
            (Command::GetRv, 6),
            (Command::GetBp, 7),
            (Command::Gs, 42),
        ] {
            let reply = r.handle(&cmd.to_packet());
            assert_eq!(reply.answers(), Some(cmd.kind()));
            assert_eq!(reply.to_packet().payload.len(), len);
        }
    }

    #[test]
    fn sonars_report_no_echo_until_switched_on() {
        let mut r = SimScout::new(EmulatorConfig::default()).unwrap();
        assert!(r.raw_state().sonars_in.iter().all(|&b| b == SONAR_NO_ECHO));
        let mut order = [SONAR_ORDER_END; SONAR_ORDER_SLOTS];
        order[0] = 4;
        r.handle(
            &Command::ConfSn {
                rate_4ms: 15,
                order,
            }
            .to_packet(),
        );
        let s = r.raw_state().sonars_in;
        assert_ne!(s[4], SONAR_NO_ECHO);
        assert_eq!(s[0], SONAR_NO_ECHO);
    }

    #[test]
    fn sonars_see_the_arena_walls() {
        let mut r = SimScout::new(EmulatorConfig::default()).unwrap();
        r.place(Pose2::from_xy_heading(0.5, 0.0, 0.0));
        let echo = |s| match s {
            SonarRange::Echo(m) => m,
            SonarRange::NoEcho => f64::NAN,
        };
        assert_abs_diff_eq!(echo(r.sonar(0)), 2.0 - 0.5 - 0.2, epsilon = 1e-9);
        assert_abs_diff_eq!(echo(r.sonar(4)), 1.5 - 0.2, epsilon = 1e-9);
        assert_abs_diff_eq!(echo(r.sonar(8)), 2.0 + 0.5 - 0.2, epsilon = 1e-9);
        // 45°: the ray from (0.5 + 0.2 cos 45°, 0.2 sin 45°) meets y = 1.5 first.
        assert_abs_diff_eq!(
            echo(r.sonar(2)),
            (1.5 - 0.2 * (PI / 4.0).sin()) / (PI / 4.0).sin(),
            epsilon = 1e-9
        );
    }
}
