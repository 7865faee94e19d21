//! The host side of the serial link, as Nomadic's `Ndirect.c` runs it: one
//! request, one reply (waited for up to `reply_timeout_ms`, 1 s), never a
//! resent motion command; at every connect the sonars are switched on
//! (CONF_SN) and the robot's own timeout set (CONF_TM), so the Scout stops by
//! itself if the link dies. Failed connects are retried no faster than
//! `reconnect_interval_ms`. A port that stays open but silent (nothing heard
//! for `silent_reopen_ms`: a wedged USB-serial adapter, a controller that
//! restarted) is closed, and so reopened at that same bounded rate.

use kinematics::{AccelerationLimits, DiffDrive, WheelSpeeds};
use std::io::{ErrorKind, Read, Write};
use std::sync::Arc;
use std::time::{Duration, Instant};

use field::{Pose2, World};
use hardware::{
    Clock, DriveBase, HardwareError, OdometrySample, RangeSample, RangeSensors, Timestamp,
};
use serialport::{DataBits, FlowControl, Parity, SerialPort, StopBits};

use crate::codec::{Command, Decoder, Reply, Sm16};
use crate::units::{TENTH_INCH_M, heading_ticks, quantize_arg, vm_command};
use crate::{ConfigError, ScoutConfig, ScoutState};

/// The Scout's serial speed.
pub const BAUD_RATE: u32 = 38_400;

/// Opens the serial port, again after every loss of the link.
pub trait Connector: Send {
    /// A freshly opened port, configured for the Scout.
    ///
    /// # Errors
    /// The OS error when the port cannot be opened.
    fn connect(&mut self) -> Result<Box<dyn SerialPort>, serialport::Error>;
}

/// Opens a serial device by path at 38 400 baud, 8N1, no flow control.
#[derive(Clone, Debug)]
pub struct SerialConnector {
    path: String,
}

impl SerialConnector {
    /// A connector for the device (or a symlink to it) at `path`.
    #[must_use]
    pub fn new(path: impl Into<String>) -> Self {
        Self { path: path.into() }
    }
}

impl Connector for SerialConnector {
    fn connect(&mut self) -> Result<Box<dyn SerialPort>, serialport::Error> {
        serialport::new(self.path.as_str(), BAUD_RATE)
            .data_bits(DataBits::Eight)
            .parity(Parity::None)
            .stop_bits(StopBits::One)
            .flow_control(FlowControl::None)
            .timeout(Duration::from_millis(10))
            .open()
    }
}

/// Counters for the log and for tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Attempts to open the port and configure the robot.
    pub connect_attempts: u64,
    /// Successful connects (the first one included).
    pub connects: u64,
    /// Links lost (I/O errors, hang-ups).
    pub disconnects: u64,
    /// Commands answered with a state packet.
    pub replies: u64,
    /// Query resends after a timeout, NAK or lost link.
    pub resends: u64,
    /// NAKs received.
    pub naks: u64,
    /// Replies that did not arrive in time.
    pub timeouts: u64,
    /// Packets received that did not answer the command in flight.
    pub stray_packets: u64,
    /// Bytes skipped by the decoder as garbage.
    pub skipped_bytes: u64,
    /// Open ports closed because nothing was heard on them for
    /// `silent_reopen_ms` (each is then reopened as after a lost link).
    pub silent_closes: u64,
}

/// Why one exchange failed.
enum Failure {
    Timeout,
    Nak,
    Io(std::io::Error),
}

/// A Scout on a serial link, implementing [`DriveBase`] and [`RangeSensors`].
///
/// Not thread-safe by itself: the app runs it in the one thread that may block
/// on the serial port. Every call is bounded in time: one reply wait for a
/// motion or configuration command, `1 + query_retries` for a query, plus at
/// most one connect (two reply waits) when the link is down.
pub struct ScoutLink<C: Connector = SerialConnector> {
    connector: C,
    port: Option<Box<dyn SerialPort>>,
    decoder: Decoder,
    config: ScoutConfig,
    geometry: DiffDrive,
    clock: Arc<dyn Clock>,
    last: Option<(ScoutState, Timestamp)>,
    last_attempt: Option<Instant>,
    last_failure: String,
    /// When something was last heard on the open port (or it was opened).
    last_heard: Instant,
    /// A silent line closed and not heard again yet: since when, and the
    /// reopen attempts made meanwhile (logged once when it ends).
    silent: Option<(Instant, u64)>,
    stats: LinkStats,
}

fn io_reason(e: &dyn std::fmt::Display) -> HardwareError {
    HardwareError::Disconnected {
        reason: e.to_string(),
    }
}

impl ScoutLink<SerialConnector> {
    /// A link to the serial device at `path` (38 400 baud 8N1), connecting on
    /// first use.
    ///
    /// # Errors
    /// A [`ConfigError`] for an invalid config.
    pub fn serial(
        path: impl Into<String>,
        config: ScoutConfig,
        clock: Arc<dyn Clock>,
    ) -> Result<Self, ConfigError> {
        Self::new(SerialConnector::new(path), config, clock)
    }
}

impl<C: Connector> ScoutLink<C> {
    /// A link that connects on first use (or on [`Self::connect`]).
    ///
    /// # Errors
    /// A [`ConfigError`] for an invalid config.
    pub fn new(
        connector: C,
        config: ScoutConfig,
        clock: Arc<dyn Clock>,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        let geometry = config.geometry().map_err(|_| ConfigError {
            field: "track_width_m",
            value: config.track_width_m.to_string(),
            why: "must be in (0, 10] m",
        })?;
        Ok(Self {
            connector,
            port: None,
            decoder: Decoder::new(),
            config,
            geometry,
            clock,
            last: None,
            last_attempt: None,
            last_failure: String::new(),
            last_heard: Instant::now(),
            silent: None,
            stats: LinkStats::default(),
        })
    }

    /// The settings in use.
    #[must_use]
    pub const fn config(&self) -> &ScoutConfig {
        &self.config
    }

    /// Counters so far.
    #[must_use]
    pub fn stats(&self) -> LinkStats {
        LinkStats {
            skipped_bytes: self.decoder.skipped_bytes(),
            ..self.stats
        }
    }

    /// True while a port is open.
    #[must_use]
    pub fn is_connected(&self) -> bool {
        self.port.is_some()
    }

    /// Connects now if not connected: opens the port, switches the sonars on
    /// (CONF_SN) and sets the robot's timeout (CONF_TM). At most one attempt
    /// per `reconnect_interval_ms`; in between it fails at once with the last
    /// attempt's reason.
    ///
    /// # Errors
    /// [`HardwareError::Disconnected`] when the port cannot be opened, the
    /// robot refuses or does not answer its configuration, or the last attempt
    /// was too recent.
    pub fn connect(&mut self) -> Result<(), HardwareError> {
        if self.port.is_some() {
            return Ok(());
        }
        let now = Instant::now();
        if let Some(at) = self.last_attempt
            && now.duration_since(at) < self.config.reconnect_interval()
        {
            return Err(HardwareError::Disconnected {
                reason: format!(
                    "{} (next attempt within {} ms)",
                    self.last_failure, self.config.reconnect_interval_ms
                ),
            });
        }
        self.last_attempt = Some(now);
        self.stats.connect_attempts += 1;
        if let Some((_, reopens)) = &mut self.silent {
            *reopens += 1;
        }
        let port = match self.connector.connect() {
            Ok(port) => port,
            Err(e) => return Err(self.connect_failed(io_reason(&e))),
        };
        self.port = Some(port);
        self.last_heard = Instant::now();
        self.decoder.clear();
        // The robot must know its timeout before it gets any motion command.
        let conf_tm = Command::ConfTm {
            timeout_s: self.config.robot_timeout_s,
        };
        for cmd in [self.config.conf_sn(), conf_tm] {
            if let Err(e) = self.exchange_once(&cmd) {
                self.port = None;
                let why = HardwareError::Disconnected {
                    reason: format!("connecting: {} failed: {e}", cmd.kind().mnemonic()),
                };
                return Err(self.connect_failed(why));
            }
        }
        self.stats.connects += 1;
        Ok(())
    }

    fn connect_failed(&mut self, e: HardwareError) -> HardwareError {
        self.last_failure = e.to_string();
        e
    }

    /// Drops the port; the next call reconnects.
    pub fn disconnect(&mut self) {
        self.port = None;
    }

    /// Sends `cmd` and returns the robot's reply. A query is resent up to
    /// `query_retries` times; any other command is sent once. A lost link is
    /// reopened (rate-limited) before the command is sent.
    ///
    /// # Errors
    /// [`HardwareError::Disconnected`], [`HardwareError::Timeout`] or
    /// [`HardwareError::Rejected`] (NAK).
    pub fn send(&mut self, cmd: &Command) -> Result<Reply, HardwareError> {
        let attempts = if cmd.is_query() {
            1 + self.config.query_retries
        } else {
            1
        };
        let mut last = None;
        for attempt in 0..attempts {
            if attempt > 0 {
                self.stats.resends += 1;
            }
            self.connect()?;
            match self.exchange_once(cmd) {
                Ok(reply) => return Ok(reply),
                Err(e) => last = Some(e),
            }
        }
        Err(last.unwrap_or(HardwareError::Timeout {
            operation: cmd.kind().mnemonic(),
            after: Duration::ZERO,
        }))
    }

    /// The latest state: the last state packet if younger than
    /// `state_max_age_ms`, else a fresh GS.
    ///
    /// # Errors
    /// As [`Self::send`].
    pub fn state(&mut self) -> Result<(ScoutState, Timestamp), HardwareError> {
        let max_age = Duration::from_millis(self.config.state_max_age_ms);
        if let Some((s, at)) = self.last
            && self.config.state_max_age_ms > 0
            && self.clock.now().saturating_since(at) <= max_age
        {
            return Ok((s, at));
        }
        self.send(&Command::Gs)?;
        self.last.ok_or(HardwareError::Disconnected {
            reason: "no state received".into(),
        })
    }

    /// How long Ndirect waits for the reply to `cmd`: the normal wait, WS's own
    /// timeout on top, two minutes for ZR.
    fn reply_wait(&self, cmd: &Command) -> Duration {
        match cmd {
            Command::Ws { timeout_s, .. } => {
                self.config.reply_timeout() + Duration::from_secs(u64::from(*timeout_s))
            }
            Command::Zr => Duration::from_secs(120),
            _ => self.config.reply_timeout(),
        }
    }

    /// One exchange, its failure counted and typed.
    fn exchange_once(&mut self, cmd: &Command) -> Result<Reply, HardwareError> {
        let operation = cmd.kind().mnemonic();
        let started = Instant::now();
        match self.exchange(cmd) {
            Ok(reply) => Ok(reply),
            Err(Failure::Timeout) => {
                self.stats.timeouts += 1;
                let silent = self.last_heard.elapsed();
                if self.port.is_some() && silent >= self.config.silent_reopen() {
                    // Open but silent: only a fresh open can bring it back.
                    self.port = None;
                    self.stats.silent_closes += 1;
                    if self.silent.is_none() {
                        self.silent = Some((Instant::now(), 0));
                        tracing::warn!(
                            "scout link: nothing heard for {} ms: port closed, reopened at most every {} ms (logged once per outage)",
                            silent.as_millis(),
                            self.config.reconnect_interval_ms
                        );
                    }
                    return Err(HardwareError::Disconnected {
                        reason: format!(
                            "nothing heard on the port for {} ms: closed, reopened at most every {} ms (silent closes so far: {})",
                            silent.as_millis(),
                            self.config.reconnect_interval_ms,
                            self.stats.silent_closes
                        ),
                    });
                }
                Err(HardwareError::Timeout {
                    operation,
                    after: started.elapsed(),
                })
            }
            Err(Failure::Nak) => {
                self.stats.naks += 1;
                Err(HardwareError::Rejected {
                    operation,
                    reason: "the robot answered NAK".into(),
                })
            }
            Err(Failure::Io(e)) => {
                self.port = None;
                self.stats.disconnects += 1;
                Err(io_reason(&e))
            }
        }
    }

    /// One request and its reply.
    fn exchange(&mut self, cmd: &Command) -> Result<Reply, Failure> {
        let kind = cmd.kind();
        let bytes = cmd
            .to_packet()
            .encode()
            .map_err(|e| Failure::Io(std::io::Error::other(e)))?;
        let wait = self.reply_wait(cmd);
        let port = self
            .port
            .as_mut()
            .ok_or_else(|| Failure::Io(std::io::Error::from(ErrorKind::NotConnected)))?;
        // Replies to earlier, timed-out requests must not answer this one.
        port.clear(serialport::ClearBuffer::Input)
            .map_err(|e| Failure::Io(e.into()))?;
        self.decoder.clear();
        port.write_all(&bytes).map_err(Failure::Io)?;
        port.flush().map_err(Failure::Io)?;

        let deadline = Instant::now() + wait;
        let mut buf = [0u8; 128];
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Err(Failure::Timeout);
            }
            port.set_timeout(deadline - now)
                .map_err(|e| Failure::Io(e.into()))?;
            match port.read(&mut buf) {
                Ok(0) => {
                    return Err(Failure::Io(std::io::Error::new(
                        ErrorKind::UnexpectedEof,
                        "serial port closed",
                    )));
                }
                Ok(n) => self.decoder.push(&buf[..n]),
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::Interrupted) => {}
                Err(e) => return Err(Failure::Io(e)),
            }
            while let Some(packet) = self.decoder.next_packet() {
                self.last_heard = Instant::now();
                if let Some((since, reopens)) = self.silent.take() {
                    tracing::info!(
                        reopens,
                        silent_s = since.elapsed().as_secs_f64(),
                        "scout link heard again after a silent line"
                    );
                }
                match Reply::from_packet(&packet) {
                    // One command is in flight and the input was flushed: a NAK
                    // is this command's (Ndirect reads nothing of its payload).
                    Ok(Reply::Nak { .. }) => return Err(Failure::Nak),
                    Ok(reply) if reply.answers() == Some(kind) => {
                        if let Reply::State { state, .. } = reply {
                            let s = ScoutState::from_raw(
                                &state,
                                self.geometry,
                                self.config.wheel_order,
                            );
                            self.last = Some((s, self.clock.now()));
                        }
                        self.stats.replies += 1;
                        return Ok(reply);
                    }
                    _ => self.stats.stray_packets += 1,
                }
            }
        }
    }

    fn odometry_sample(&mut self) -> Result<OdometrySample, HardwareError> {
        let (s, at) = self.state()?;
        Ok(OdometrySample {
            pose: s.pose,
            wheels: s.wheels,
            measured_at: at,
        })
    }
}

impl<C: Connector> DriveBase for ScoutLink<C> {
    fn geometry(&self) -> DiffDrive {
        self.geometry
    }

    fn set_wheel_speeds(&mut self, wheels: WheelSpeeds) -> Result<(), HardwareError> {
        let cmd = vm_command(
            wheels,
            self.config.wheel_order,
            self.config.max_wheel_speed_mps,
        )?;
        self.send(&cmd).map(drop)
    }

    fn stop(&mut self) -> Result<(), HardwareError> {
        self.send(&Command::St).map(drop)
    }

    fn limp(&mut self) -> Result<(), HardwareError> {
        self.send(&Command::Lp).map(drop)
    }

    fn set_acceleration_limits(&mut self, limits: AccelerationLimits) -> Result<(), HardwareError> {
        // The Scout ramps each wheel alone: the largest wheel acceleration that
        // keeps both the linear and the angular limit.
        let linear = HardwareError::check_finite("linear acceleration (m/s²)", limits.linear_mps2)?;
        let angular =
            HardwareError::check_finite("angular acceleration (rad/s²)", limits.angular_radps2)?;
        let a = linear.min(angular * self.geometry.track_width_m() / 2.0);
        if a <= 0.0 {
            return Err(HardwareError::OutOfRange {
                quantity: "wheel acceleration (m/s²)",
                value: a,
                min: f64::MIN_POSITIVE,
                max: f64::from(Sm16::MAX) * TENTH_INCH_M,
            });
        }
        let ticks = quantize_arg("wheel acceleration (m/s²)", a, TENTH_INCH_M)?;
        self.send(&Command::Ac([ticks, ticks, Sm16::ZERO]))
            .map(drop)
    }

    fn odometry(&mut self) -> Result<OdometrySample, HardwareError> {
        self.odometry_sample()
    }

    fn set_odometry(&mut self, pose: Pose2<World>) -> Result<(), HardwareError> {
        let x = quantize_arg("odometry x (m)", pose.position.x, TENTH_INCH_M)?;
        let y = quantize_arg("odometry y (m)", pose.position.y, TENTH_INCH_M)?;
        let heading = heading_ticks(pose.heading())?;
        self.send(&Command::Dp { x, y })?;
        self.send(&Command::Da {
            steering: heading,
            turret: Sm16::ZERO,
        })
        .map(drop)
    }
}

impl<C: Connector> RangeSensors for ScoutLink<C> {
    fn ranges(&mut self) -> Result<RangeSample, HardwareError> {
        let (s, at) = self.state()?;
        Ok(RangeSample {
            sonars: s.sonars,
            bumpers: s.bumpers,
            measured_at: at,
        })
    }
}
