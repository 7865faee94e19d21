//! Input-event streams in the kernel's 24-byte layout replayed through the
//! decoder and the replay sensor. No recording of a real mouse is in the
//! repository (none was at hand): the streams are written here, byte for byte
//! as `/dev/input/eventN` hands them out — a 125 Hz mouse's `REL_Y`/`REL_X`
//! reports each closed by `SYN_REPORT`, with button and wheel events mixed in
//! and a `SYN_DROPPED` overrun.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use evdevmouse::{
    EV_KEY, EV_REL, EV_SYN, EVENT_BYTES, InputEvent, MouseConfig, REL_X, REL_Y, ReplayMouse,
    SYN_DROPPED, SYN_REPORT, calibrate_cpi, decode_all,
};
use hardware::{Clock, MotionSensor, Timestamp};

/// A clock the test moves.
#[derive(Default)]
struct ManualClock(Mutex<Duration>);

impl ManualClock {
    fn set(&self, t_s: f64) {
        *self.0.lock().unwrap() = Duration::from_secs_f64(t_s);
    }
}

impl Clock for ManualClock {
    fn now(&self) -> Timestamp {
        Timestamp::from_duration(*self.0.lock().unwrap())
    }
}

fn ev(time_us: i64, kind: u16, code: u16, value: i32) -> InputEvent {
    InputEvent {
        time_us,
        kind,
        code,
        value,
    }
}

/// A push straight ahead (the mouse's front along robot +x): `reports` reports
/// 8 ms apart of `per_report` counts towards the mouse's front (negative
/// `REL_Y`), starting at kernel time `t0_us`; a left-button press in the middle
/// and a wheel click that are no motion.
fn push(t0_us: i64, reports: i32, per_report: i32) -> Vec<u8> {
    let mut out = Vec::new();
    for k in 0..reports {
        let t = t0_us + i64::from(k) * 8000;
        let mut events = vec![ev(t, EV_REL, REL_Y, -per_report), ev(t, EV_REL, REL_X, 0)];
        if k == reports / 2 {
            events.push(ev(t, EV_KEY, 0x110, 1));
            events.push(ev(t, EV_REL, 0x08, 1)); // REL_WHEEL
        }
        events.push(ev(t, EV_SYN, SYN_REPORT, 0));
        for e in events {
            out.extend_from_slice(&e.to_bytes());
        }
    }
    out
}

#[test]
fn the_layout_is_the_kernels() {
    // tv_sec = 1, tv_usec = 250000, EV_REL, REL_Y, value -3, little-endian.
    let mut b = [0u8; EVENT_BYTES];
    b[0] = 1;
    b[8..11].copy_from_slice(&[0x90, 0xD0, 0x03]);
    b[16] = 2;
    b[18] = 1;
    b[20..24].copy_from_slice(&(-3i32).to_le_bytes());
    let e = InputEvent::from_bytes(&b);
    assert_eq!(e, ev(1_250_000, EV_REL, REL_Y, -3));
    assert_eq!(e.to_bytes(), b);
    // A recording cut mid-event keeps its whole events.
    let mut two = [b, b].concat();
    two.truncate(40);
    assert_eq!(decode_all(&two).count(), 1);
}

#[test]
fn a_replayed_push_gives_the_distance_by_the_cpi_with_report_times() {
    // 0.5 m at 800 CPI = 15 748 counts, in 125 reports of 126 (15 750).
    let bytes = push(1_700_000_000_000_000, 125, 126);
    let clock = Arc::new(ManualClock::default());
    let start = Timestamp::from_duration(Duration::from_secs(10));
    clock.set(10.0);
    let config = MouseConfig::default();
    let mut mouse = ReplayMouse::new(&bytes, config.clone(), clock.clone(), start);
    assert_eq!(mouse.len(), 125);
    let first = mouse.motion().unwrap();
    assert_eq!(first.reports, 1, "the report at the start is due");
    clock.set(10.5);
    let half = mouse.motion().unwrap();
    assert_eq!(half.reports, 62);
    assert_eq!(
        half.last_at,
        Timestamp::from_duration(Duration::from_micros(10_496_000))
    );
    clock.set(12.0);
    let rest = mouse.motion().unwrap();
    let total = first.dx_m + half.dx_m + rest.dx_m;
    assert!((total - 0.50006).abs() < 1e-4, "{total}");
    assert!(first.dy_m.abs() + half.dy_m.abs() + rest.dy_m.abs() < 1e-12);
    // Nothing more: no reports, stamped at the read.
    let still = mouse.motion().unwrap();
    assert_eq!((still.reports, still.dx_m), (0, 0.0));
    assert_eq!(still.last_at, clock.now());
    // The CPI back from the measured push.
    let cpi = calibrate_cpi(0, 125 * 126, 0.5).unwrap();
    assert!((cpi - 800.1).abs() < 0.1, "{cpi}");
    assert!(calibrate_cpi(0, 10, 0.05).is_err() && calibrate_cpi(0, 0, 1.0).is_err());
}

#[test]
fn an_overrun_drops_the_cut_report_and_a_rotated_mouse_turns_the_axes() {
    let mut bytes = push(0, 10, 100);
    // The kernel's buffer overran inside the 11th report: its counts are lost.
    for e in [
        ev(80_000, EV_REL, REL_Y, -100),
        ev(80_000, EV_SYN, SYN_DROPPED, 0),
        ev(80_000, EV_REL, REL_Y, -100),
        ev(80_000, EV_SYN, SYN_REPORT, 0),
    ] {
        bytes.extend_from_slice(&e.to_bytes());
    }
    bytes.extend_from_slice(&push(88_000, 1, 100));
    let clock = Arc::new(ManualClock::default());
    clock.set(5.0);
    // Mounted with its front to the robot's left (+y).
    let config = MouseConfig {
        mount_rad: std::f64::consts::FRAC_PI_2,
        cpi: 1000.0,
        ..MouseConfig::default()
    };
    let mut mouse = ReplayMouse::new(&bytes, config, clock, Timestamp::ZERO);
    assert_eq!((mouse.len(), mouse.dropped()), (11, 1));
    let m = mouse.motion().unwrap();
    assert_eq!(m.reports, 11);
    assert!(m.dx_m.abs() < 1e-12);
    assert!(
        (m.dy_m - 1100.0 * 0.0254 / 1000.0).abs() < 1e-12,
        "{}",
        m.dy_m
    );
    let bad = MouseConfig {
        cpi: 1e300,
        ..MouseConfig::default()
    };
    assert_eq!(bad.validate().unwrap_err().name, "cpi");
    let parsed: MouseConfig = toml::from_str("device = \"/dev/input/event3\"\ncpi = 1600").unwrap();
    assert_eq!(parsed.cpi, 1600.0);
    assert!(toml::from_str::<MouseConfig>("dpi = 800").is_err());
}

/// With the `evdev` feature: the device layer names what is wrong (CI has no mouse).
#[cfg(feature = "evdev")]
#[test]
fn the_evdev_device_layer_names_what_is_wrong() {
    let clock: Arc<dyn Clock> = Arc::new(ManualClock::default());
    let open = |path: &str| {
        evdevmouse::EvdevMouse::open(
            MouseConfig {
                device: path.into(),
                ..MouseConfig::default()
            },
            Arc::clone(&clock),
        )
        .err()
        .unwrap()
    };
    assert!(matches!(
        open("/dev/input/event-none"),
        evdevmouse::MouseError::NoSuchDevice { .. }
    ));
    let e = open("/dev/null");
    assert!(
        !matches!(e, evdevmouse::MouseError::NoSuchDevice { .. }),
        "{e}"
    );
}
