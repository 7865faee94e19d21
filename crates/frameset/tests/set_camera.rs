//! Playing a set as a camera: pace, newest frame wins, the end, bad frames.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use frameset::{Dataset, Ending, SetCamera};
use hardware::{Camera, CameraId, Clock, HardwareError, MonotonicClock};

fn grid() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/grid")
}

/// A copy of the first frames of the committed grid set with times `times`;
/// `missing` names a frame file that is not copied.
fn small_set(times: &[f64], missing: Option<usize>) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        grid().join("calibration.toml"),
        dir.path().join("calibration.toml"),
    )
    .unwrap();
    let mut manifest = String::from("frame,time_s,file\n");
    for (i, t) in times.iter().enumerate() {
        let file = format!("frame_{i:05}.png");
        manifest.push_str(&format!("{i},{t},{file}\n"));
        if missing != Some(i) {
            std::fs::copy(grid().join(&file), dir.path().join(&file)).unwrap();
        }
    }
    std::fs::write(dir.path().join("manifest.csv"), manifest).unwrap();
    dir
}

fn camera(dir: &Path, ending: Ending) -> SetCamera {
    let clock: Arc<dyn Clock> = Arc::new(MonotonicClock::new());
    SetCamera::new(Dataset::load(dir).unwrap(), CameraId::Omni, clock, ending).unwrap()
}

#[test]
fn frames_come_at_the_recorded_pace_stamped_with_their_recorded_times() {
    let set = small_set(&[0.0, 0.05, 0.1], None);
    let mut cam = camera(set.path(), Ending::Stop);
    let t0 = Instant::now();
    let frames: Vec<_> = (0..3)
        .map(|_| cam.next_frame(Duration::from_secs(1)).unwrap())
        .collect();
    assert!(
        t0.elapsed() >= Duration::from_millis(100),
        "{:?}",
        t0.elapsed()
    );
    let seq: Vec<u64> = frames.iter().map(|f| f.sequence).collect();
    assert_eq!(seq, vec![1, 2, 3]);
    let dt = frames[2]
        .captured_at
        .saturating_since(frames[0].captured_at);
    assert_eq!(dt, Duration::from_millis(100));
    assert_eq!(
        (frames[0].image.width(), frames[0].image.height()),
        (640, 480)
    );
    // The set has ended: a timeout, not a frame.
    assert!(matches!(
        cam.next_frame(Duration::from_millis(10)),
        Err(HardwareError::Timeout { .. })
    ));
}

#[test]
fn a_late_caller_gets_the_newest_frame_and_the_sequence_shows_the_gap() {
    let times: Vec<f64> = (0..10).map(|i| f64::from(i) * 0.02).collect();
    let set = small_set(&times, None);
    let mut cam = camera(set.path(), Ending::Loop);
    let first = cam.next_frame(Duration::from_secs(1)).unwrap();
    std::thread::sleep(Duration::from_millis(110));
    let late = cam.next_frame(Duration::from_secs(1)).unwrap();
    // 110 ms late at 20 ms per frame: frame 6 (or later on a loaded machine).
    assert!(late.sequence >= first.sequence + 5, "{}", late.sequence);
    // Looping: after the last frame the sequence keeps counting and the times
    // keep growing.
    std::thread::sleep(Duration::from_millis(200));
    let looped = cam.next_frame(Duration::from_secs(1)).unwrap();
    assert!(looped.sequence > 10, "{}", looped.sequence);
    assert!(looped.captured_at > late.captured_at);
}

#[test]
fn a_frame_that_cannot_be_read_is_a_named_error_and_play_goes_on() {
    let set = small_set(&[0.0, 0.01, 0.02], Some(1));
    let mut cam = camera(set.path(), Ending::Stop);
    assert!(cam.next_frame(Duration::from_secs(1)).is_ok());
    let e = cam
        .next_frame(Duration::from_secs(1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("frame_00001.png"), "{e}");
    assert_eq!(cam.next_frame(Duration::from_secs(1)).unwrap().sequence, 3);
}

#[test]
fn an_empty_set_is_refused() {
    let set = small_set(&[], None);
    let clock: Arc<dyn Clock> = Arc::new(MonotonicClock::new());
    let e = SetCamera::new(
        Dataset::load(set.path()).unwrap(),
        CameraId::Omni,
        clock,
        Ending::Loop,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("no frames"), "{e}");
}
