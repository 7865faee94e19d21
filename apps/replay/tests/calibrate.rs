//! `calibrate` from the command line: a rendered venue's spots calibrate and
//! the file it writes is what `replay --calibration` reads; bad input gets a
//! message naming what is wrong.

use std::path::{Path, PathBuf};
use std::process::Command;

use omnirender::CameraModel;
use replay::testset::{SetSpec, generate, generate_through};
use replay::venue::Venue;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("calibrate-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Three frames at the marked spots of a miscalibrated, colour-shifted venue.
fn spots(dir: &Path) {
    let spec = SetSpec {
        seed: 77,
        grid: false,
        random: 0,
        max_occluders: 0,
        max_noise: 3.0,
        odometry: false,
        camera: CameraModel::default_2002(),
        sequence_s: 0.0,
        venue: Venue::NOMINAL.miscalibrated(5).colour_shifted(5),
        spots: 3,
        ball: false,
        labels: false,
    };
    assert_eq!(generate(&spec, dir, |_, _| {}).unwrap(), 3);
}

fn calibrate(dir: &Path, poses: &Path, out: &Path) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_calibrate"))
        .arg(dir)
        .args([
            "--poses".as_ref(),
            poses.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ])
        .arg("--truth")
        .arg(dir.join("true-calibration.toml"))
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_venue_calibrates_and_bad_input_is_named() {
    let dir = scratch("venue");
    spots(&dir);
    let poses = dir.join("poses.csv");
    let out = dir.join("camera.toml");
    let (ok, stdout, stderr) = calibrate(&dir, &poses, &out);
    assert!(ok, "{stdout}\n{stderr}");
    assert!(
        stderr.contains("pass 2: fitting"),
        "progress on stderr: {stderr}"
    );
    assert!(
        stdout.contains("optical centre") && stdout.contains("± "),
        "{stdout}"
    );
    assert!(stdout.contains("against the truth, fitted"), "{stdout}");
    let file = replay::dataset::read_camera_file(&out).unwrap();
    assert!(file.colours.is_some(), "the file holds the colours");
    // The colour models are written and printed with what they rest on.
    let models = file.colours.and_then(|c| c.fitted).expect("colour models");
    assert!(models.green.is_some() && models.white.is_some());
    assert!(stdout.contains("  green   model RGB ("), "{stdout}");
    let replayed = Command::new(env!("CARGO_BIN_EXE_replay"))
        .arg(&dir)
        .args([
            "--calibration".as_ref(),
            out.as_os_str(),
            "--quiet".as_ref(),
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&replayed.stdout);
    assert!(
        replayed.status.success() && text.contains("frames 3"),
        "{text}"
    );

    // At a venue there is no manifest: the frames POSES.csv names are enough.
    std::fs::remove_file(dir.join("manifest.csv")).unwrap();
    let again = dir.join("again.toml");
    let (ok, stdout, stderr) = calibrate(&dir, &poses, &again);
    assert!(ok, "without a manifest: {stdout}\n{stderr}");
    assert_eq!(
        replay::dataset::read_camera_file(&again).unwrap(),
        file,
        "the same calibration"
    );

    let text = std::fs::read_to_string(&poses).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let bad = |name: &str, body: String| {
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        let (ok, _, stderr) = calibrate(&dir, &p, &dir.join("never.toml"));
        assert!(!ok, "{name} calibrated");
        assert!(!dir.join("never.toml").exists());
        stderr
    };
    let two = bad("two.csv", lines[..3].join("\n"));
    assert!(two.contains("2 calibration frames given"), "{two}");
    let off = lines[1].replacen("-4.5,", "9.5,", 1);
    let e = bad("off.csv", [lines[0], &off, lines[2], lines[3]].join("\n"));
    assert!(e.contains("off the field"), "{e}");
    let missing = lines[2].replace("spot_1.png", "spot_9.png");
    let e = bad(
        "missing.csv",
        [lines[0], lines[1], &missing, lines[3]].join("\n"),
    );
    assert!(e.contains("line 3") && e.contains("spot_9.png"), "{e}");
    let e = bad("columns.csv", "file,x_m,y_m\nspot_0.png,0,0\n".into());
    assert!(e.contains("heading_rad"), "{e}");
    // Two frames' files swapped: each was taken elsewhere than its row says.
    let (a, b) = (
        lines[1].replace("spot_0.png", "spot_2.png"),
        lines[3].replace("spot_2.png", "spot_0.png"),
    );
    lines[1] = &a;
    lines[3] = &b;
    let e = bad("swapped.csv", lines.join("\n"));
    assert!(e.contains("does not fit"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `render-set --calibration FILE` renders through the camera a calibration
/// file describes (here the venue's true one, centre 3–6 px off the stated):
/// the set's calibration.toml is that geometry, `replay` poses its frames,
/// and a bad file or a miscalibration on top is refused by name.
#[test]
fn a_set_renders_through_a_camera_file() {
    let dir = scratch("through");
    spots(&dir);
    let file = dir.join("true-calibration.toml");
    let set = dir.join("set");
    let render = |extra: &[&std::ffi::OsStr]| {
        Command::new(env!("CARGO_BIN_EXE_render-set"))
            .arg(&set)
            .args(["--seed", "3", "--random", "6", "--max-occluders", "0"])
            .args(extra)
            .output()
            .unwrap()
    };
    let o = render(&["--calibration".as_ref(), file.as_os_str()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let written = replay::dataset::read_camera_file(&set.join("calibration.toml")).unwrap();
    let truth = replay::dataset::read_camera_file(&file).unwrap();
    assert_eq!(written.geometry, truth.geometry);
    let replayed = Command::new(env!("CARGO_BIN_EXE_replay"))
        .arg(&set)
        .arg("--quiet")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&replayed.stdout);
    let all: Vec<&str> = text
        .lines()
        .find(|l| l.starts_with("all "))
        .unwrap_or_else(|| panic!("{text}"))
        .split_whitespace()
        .collect();
    assert_eq!(all[1], "6", "{text}");
    let in_spec: f64 = all[2].parse().unwrap();
    assert!(
        in_spec >= 80.0,
        "{in_spec} % posed in spec through the file: {text}"
    );
    // The stated mirror centre, not the true one: the frames do not fit it.
    let stated = replay::dataset::read_camera_file(&dir.join("calibration.toml")).unwrap();
    assert_ne!(stated.geometry, truth.geometry);

    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "width_px = 640\n").unwrap();
    let o = render(&["--calibration".as_ref(), bad.as_os_str()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.toml"));
    let o = render(&[
        "--calibration".as_ref(),
        file.as_os_str(),
        "--miscalibrate".as_ref(),
        "1".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--miscalibrate"));
    // The library refuses it too: the file is the camera's truth.
    let spec = SetSpec {
        seed: 3,
        grid: false,
        random: 1,
        max_occluders: 0,
        max_noise: 3.0,
        odometry: false,
        camera: CameraModel::default_2002(),
        sequence_s: 0.0,
        venue: Venue::NOMINAL.miscalibrated(5),
        spots: 0,
        ball: false,
        labels: false,
    };
    let e = generate_through(&spec, &truth.geometry, &dir.join("never"), |_, _| {});
    assert!(
        matches!(e, Err(replay::testset::TestsetError::MiscalibratedThrough)),
        "{e:?}"
    );
    assert!(!dir.join("never").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
