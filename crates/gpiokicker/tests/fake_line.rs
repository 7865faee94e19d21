//! The threaded kicker over a fake line that records every level it is driven
//! to, with the time: pulse length, recharge, closing on request, on drop, on a
//! panic, and a line that fails and comes back.

use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use gpiokicker::{GpioKicker, GpioKickerConfig, KickerError, LineError, ValveLine};
use hardware::{HardwareError, Kicker};

/// The fake line's shared record.
#[derive(Clone, Default)]
struct Record {
    /// (when, open) for every successful drive.
    levels: Arc<Mutex<Vec<(Instant, bool)>>>,
    /// Drives fail while set.
    broken: Arc<AtomicBool>,
    /// Lines opened so far.
    opened: Arc<AtomicU32>,
}

impl Record {
    fn levels(&self) -> Vec<(Instant, bool)> {
        self.levels.lock().unwrap().clone()
    }

    fn is_open(&self) -> bool {
        self.levels().last().is_some_and(|l| l.1)
    }
}

struct FakeLine(Record);

impl ValveLine for FakeLine {
    fn set_open(&mut self, open: bool) -> Result<(), LineError> {
        if self.0.broken.load(Ordering::SeqCst) {
            return Err(LineError("No such device (os error 19)".into()));
        }
        self.0.levels.lock().unwrap().push((Instant::now(), open));
        Ok(())
    }
}

fn kicker(record: &Record, recharge_ms: u64) -> GpioKicker {
    let r = record.clone();
    let config = GpioKickerConfig {
        recharge_ms,
        ..GpioKickerConfig::default()
    };
    GpioKicker::with_opener(
        config,
        Box::new(move || {
            r.opened.fetch_add(1, Ordering::SeqCst);
            Ok(Box::new(FakeLine(r.clone())) as Box<dyn ValveLine>)
        }),
    )
    .unwrap()
}

/// Waits until `f` holds, up to 2 s.
fn eventually(f: impl Fn() -> bool) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(2) {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    false
}

#[test]
fn a_kick_opens_the_valve_for_its_pulse_and_then_waits_for_the_recharge() {
    let record = Record::default();
    let mut k = kicker(&record, 300);
    assert_eq!(record.levels().len(), 1, "driven closed at start");
    assert!(!record.is_open() && k.ready());
    let fired = Instant::now();
    k.fire(Duration::from_millis(60)).unwrap();
    assert!(record.is_open(), "open when fire returns");
    assert!(!k.ready());
    let e = k.fire(Duration::from_millis(60)).unwrap_err();
    assert!(matches!(e, HardwareError::Rejected { .. }), "{e}");
    assert!(eventually(|| !record.is_open()));
    let l = record.levels();
    let pulse = l[2].0 - l[1].0;
    // The pulse is never short; late by at most a loaded machine's scheduling.
    assert!(
        pulse >= Duration::from_millis(60) && pulse < Duration::from_millis(60 + 150),
        "pulse {pulse:?}"
    );
    assert!(!k.ready(), "recharging");
    assert!(eventually(|| k.ready()));
    assert!(fired.elapsed() >= Duration::from_millis(360));
    k.fire(Duration::from_millis(5)).unwrap();
    assert!(eventually(|| !record.is_open()));
    for bad in [Duration::ZERO, Duration::from_secs(2)] {
        assert!(matches!(k.fire(bad), Err(HardwareError::OutOfRange { .. })));
    }
}

#[test]
fn close_cuts_a_pulse_short_and_dropping_the_kicker_closes_the_valve() {
    let record = Record::default();
    let mut k = kicker(&record, 0);
    k.fire(Duration::from_millis(900)).unwrap();
    let t = Instant::now();
    k.close().unwrap();
    assert!(eventually(|| !record.is_open()));
    assert!(
        t.elapsed() < Duration::from_millis(500),
        "closed at once, not after 900 ms"
    );
    // The next kick still waits for the cut pulse's whole time (the cylinder's
    // air is not known to have refilled sooner).
    assert!(!k.ready());
    assert!(eventually(|| k.ready()));
    k.fire(Duration::from_millis(900)).unwrap();
    assert!(record.is_open());
    drop(k);
    assert!(!record.is_open(), "closed by the time drop returns");
}

#[test]
fn a_panic_in_the_kickers_owner_closes_the_valve() {
    let record = Record::default();
    let r = record.clone();
    let owner = std::thread::spawn(move || {
        let mut k = kicker(&r, 0);
        k.fire(Duration::from_millis(900)).unwrap();
        assert!(r.is_open());
        panic!("the control loop panics with the valve open");
    });
    assert!(owner.join().is_err());
    assert!(!record.is_open());
}

#[test]
fn a_failing_line_blocks_kicks_is_reopened_and_kicks_again() {
    let record = Record::default();
    let mut k = kicker(&record, 0);
    // A pulse long enough that the line surely breaks before it ends, even on
    // a loaded machine.
    let pulse = Duration::from_millis(200);
    let fired = Instant::now();
    k.fire(pulse).unwrap();
    // The line breaks during the pulse: the close fails, is retried, the kicker
    // says it is not ready (past the pulse: because the line fails) and
    // refuses to kick.
    record.broken.store(true, Ordering::SeqCst);
    assert!(fired.elapsed() < pulse, "the line broke after the pulse");
    std::thread::sleep(pulse + Duration::from_millis(50));
    assert!(eventually(|| !k.ready()));
    let e = k.fire(Duration::from_millis(20)).unwrap_err();
    assert!(
        matches!(&e, HardwareError::Rejected { reason, .. } if reason.contains("failing")),
        "{e}"
    );
    assert!(record.is_open(), "no close got through the broken line");
    // The device comes back: within the reopen period the line is fresh and
    // closed, and then the kicker is ready.
    record.broken.store(false, Ordering::SeqCst);
    assert!(eventually(|| k.ready()));
    assert!(record.opened.load(Ordering::SeqCst) >= 1);
    assert!(eventually(|| !record.is_open()));
    k.fire(Duration::from_millis(20)).unwrap();
    assert!(eventually(|| !record.is_open()));
}

#[test]
fn bad_settings_and_a_line_that_cannot_be_opened_are_named() {
    let bad = GpioKickerConfig {
        pulse_ms: 0,
        ..GpioKickerConfig::default()
    };
    let e = GpioKicker::with_opener(bad, Box::new(|| unreachable!()))
        .err()
        .unwrap();
    assert_eq!(
        e.to_string(),
        "kicker.pulse_ms = 0: must be in [1, 1000] ms"
    );
    let busy = GpioKicker::with_opener(
        GpioKickerConfig::default(),
        Box::new(|| {
            Err(KickerError::LineBusy {
                chip: "/dev/gpiochip0".into(),
                line: 0,
            })
        }),
    );
    let msg = busy.err().unwrap().to_string();
    assert_eq!(
        msg,
        "/dev/gpiochip0: line 0 is busy (held by another consumer)"
    );
    let parsed: GpioKickerConfig =
        toml::from_str("chip = \"/dev/gpiochip1\"\nline = 17\nactive = \"low\"\npulse_ms = 80")
            .unwrap();
    assert_eq!(
        (parsed.line, parsed.pulse_ms, parsed.recharge_ms),
        (17, 80, 1000)
    );
    assert!(toml::from_str::<GpioKickerConfig>("lines = 3").is_err());
}

/// With the `gpio` feature: the real device layer names a missing chip and a
/// file that is no GPIO chip (CI has no GPIO hardware; a real line is untried).
#[cfg(feature = "gpio")]
#[test]
fn the_gpio_device_layer_names_what_is_wrong() {
    let open = |chip: &str| {
        GpioKicker::open(GpioKickerConfig {
            chip: chip.into(),
            ..GpioKickerConfig::default()
        })
        .err()
        .unwrap()
    };
    assert!(matches!(
        open("/dev/gpiochip-none"),
        KickerError::ChipMissing { .. }
    ));
    let e = open("/dev/null");
    assert!(matches!(e, KickerError::NotAGpioChip { .. }), "{e}");
}
