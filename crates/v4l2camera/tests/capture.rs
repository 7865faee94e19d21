//! The capture thread over a scripted device: newest frame wins, driver
//! timestamps, device gone and back.

use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

use hardware::{Camera, CameraId, Clock, HardwareError, MonotonicClock};
use v4l2camera::{CaptureCamera, Device, DeviceError, PixelFormat, RawFrame, StreamFormat};

const FORMAT: StreamFormat = StreamFormat {
    format: PixelFormat::Yuyv,
    width: 4,
    height: 2,
};

/// Delivers a grey 4x2 YUYV frame every `period`, stamped `age` ago by the
/// "driver"; fails with `Gone` after `fail_after` frames, and refuses the
/// next `refuse_opens` opens.
struct Scripted {
    period: Duration,
    age: Option<Duration>,
    fail_after: Option<u32>,
    refuse_opens: Arc<AtomicU32>,
    opens: Arc<AtomicU32>,
    sent: u32,
}

impl Scripted {
    fn new(period_ms: u64) -> Self {
        Self {
            period: Duration::from_millis(period_ms),
            age: None,
            fail_after: None,
            refuse_opens: Arc::new(AtomicU32::new(0)),
            opens: Arc::new(AtomicU32::new(0)),
            sent: 0,
        }
    }
}

impl Device for Scripted {
    fn open(&mut self) -> Result<StreamFormat, DeviceError> {
        self.opens.fetch_add(1, Ordering::SeqCst);
        if self
            .refuse_opens
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| n.checked_sub(1))
            .is_ok()
        {
            return Err(DeviceError::NoSuchDevice {
                path: "/dev/video9".into(),
            });
        }
        self.sent = 0;
        Ok(FORMAT)
    }

    fn capture(&mut self, frame: &mut dyn FnMut(RawFrame<'_>)) -> Result<(), DeviceError> {
        std::thread::sleep(self.period);
        if self.fail_after.is_some_and(|n| self.sent >= n) {
            // Unplugged: the next open fails twice, then it is back.
            self.fail_after = None;
            self.refuse_opens.store(2, Ordering::SeqCst);
            return Err(DeviceError::Gone {
                path: "/dev/video9".into(),
                why: "No such device (os error 19)".into(),
            });
        }
        self.sent += 1;
        frame(RawFrame {
            data: &[128; 16],
            age: self.age,
        });
        Ok(())
    }

    fn close(&mut self) {}
}

fn spawn(d: Scripted) -> (CaptureCamera, Arc<dyn Clock>) {
    let clock: Arc<dyn Clock> = Arc::new(MonotonicClock::new());
    let cam = CaptureCamera::spawn(
        d,
        CameraId::Omni,
        Arc::clone(&clock),
        Duration::from_millis(50),
    )
    .unwrap();
    (cam, clock)
}

#[test]
fn a_slow_reader_gets_the_newest_frame_never_a_queue() {
    let (mut cam, _clock) = spawn(Scripted::new(5));
    let first = cam.next_frame(Duration::from_secs(1)).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    let next = cam.next_frame(Duration::from_secs(1)).unwrap();
    // ~20 frames were captured meanwhile (fewer on a loaded machine); only
    // the newest is handed over, where a queue would give the next one.
    assert!(
        next.sequence >= first.sequence + 3,
        "{} then {}",
        first.sequence,
        next.sequence
    );
    let after = cam.next_frame(Duration::from_secs(1)).unwrap();
    assert!(after.sequence > next.sequence);
    assert_eq!(after.image.dimensions(), (4, 2));
}

#[test]
fn frames_are_stamped_with_the_driver_time_when_it_is_given() {
    let mut d = Scripted::new(5);
    d.age = Some(Duration::from_millis(30));
    let (mut cam, clock) = spawn(d);
    // Past the clock's first 30 ms, so the stamp can lie 30 ms back.
    std::thread::sleep(Duration::from_millis(60));
    let f = cam.next_frame(Duration::from_secs(1)).unwrap();
    let age = clock.now().saturating_since(f.captured_at);
    // Stamped 30 ms before it was dequeued (plus the wait for the hand-over).
    assert!(age >= Duration::from_millis(30), "{age:?}");
    assert!(age < Duration::from_millis(300), "{age:?}");
}

#[test]
fn a_device_that_goes_away_is_reported_and_reopened() {
    let mut d = Scripted::new(5);
    d.fail_after = Some(3);
    let opens = Arc::clone(&d.opens);
    let (mut cam, _clock) = spawn(d);
    // Counted apart: a loaded reader may see only the newest of the three
    // frames before the outage, but it must see one after it.
    let (mut before, mut after) = (0, 0);
    let mut disconnected = None;
    for _ in 0..200 {
        match cam.next_frame(Duration::from_millis(20)) {
            Ok(_) if disconnected.is_some() => {
                after += 1;
                break;
            }
            Ok(_) => before += 1,
            Err(HardwareError::Disconnected { reason }) => disconnected = Some(reason),
            Err(HardwareError::Timeout { .. }) => {}
            Err(e) => panic!("{e}"),
        }
    }
    let reason = disconnected.expect("the outage is reported");
    assert!(reason.contains("/dev/video9"), "{reason}");
    assert!(before >= 1, "no frame before the outage");
    assert!(after >= 1, "no frame came back");
    // First open, two refused while unplugged, the one that worked: at the
    // 50 ms reconnect period, never a spin.
    let n = opens.load(Ordering::SeqCst);
    assert!((4..=6).contains(&n), "{n} opens");
}

#[test]
fn a_reader_waiting_on_a_dead_device_waits_its_whole_timeout() {
    let d = Scripted::new(5);
    d.refuse_opens.store(u32::MAX, Ordering::SeqCst);
    let (mut cam, _clock) = spawn(d);
    std::thread::sleep(Duration::from_millis(30));
    let t = std::time::Instant::now();
    let e = cam.next_frame(Duration::from_millis(50)).unwrap_err();
    assert!(t.elapsed() >= Duration::from_millis(50));
    assert!(e.to_string().contains("no such device"), "{e}");
}
