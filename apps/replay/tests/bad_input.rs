//! Unusable frames become error rows and the run goes on; a bad manifest or
//! calibration stops with a message naming the line.

use std::path::{Path, PathBuf};

use replay::dataset::Dataset;
use replay::report::{self, Status};
use selfloc::LocalizerConfig;

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("replay-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn testdata() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/grid")
}

const HEADER: &str = "frame,time_s,file,odom_x_m,odom_y_m,odom_heading_rad,odom_trusted,truth_x_m,truth_y_m,truth_heading_rad,occluders\n";

#[test]
fn bad_frames_become_error_rows() {
    let dir = scratch_dir("frames");
    std::fs::copy(
        testdata().join("calibration.toml"),
        dir.join("calibration.toml"),
    )
    .unwrap();
    std::fs::copy(testdata().join("frame_00020.png"), dir.join("good.png")).unwrap();
    image::GrayImage::new(640, 480)
        .save(dir.join("grey.png"))
        .unwrap();
    image::RgbImage::new(320, 240)
        .save(dir.join("small.png"))
        .unwrap();
    std::fs::write(dir.join("corrupt.png"), b"\x89PNG not really").unwrap();
    let files = [
        "good.png",
        "grey.png",
        "small.png",
        "corrupt.png",
        "missing.png",
        "good.png",
    ];
    let mut manifest = HEADER.to_string();
    for (i, f) in files.iter().enumerate() {
        manifest.push_str(&format!("{i},{}.0,{f},,,,,,,,\n", i));
    }
    std::fs::write(dir.join("manifest.csv"), manifest).unwrap();
    let set = Dataset::load(&dir).unwrap();
    let rows = report::replay(&set, LocalizerConfig::default(), |_, _| {}).unwrap();
    let status: Vec<Status> = rows.iter().map(|r| r.status).collect();
    assert_eq!(status[1..5], [Status::Error; 4]);
    assert_ne!(status[0], Status::Error);
    assert_eq!(status[5], status[0], "the run goes on after bad frames");
    let messages: Vec<&str> = rows[1..5]
        .iter()
        .map(|r| r.message.as_deref().unwrap())
        .collect();
    assert!(messages[0].contains("grey-scale"), "{}", messages[0]);
    assert!(messages[1].contains("320x240"), "{}", messages[1]);
    assert!(messages[2].contains("corrupt"), "{}", messages[2]);
    assert!(messages[3].contains("missing"), "{}", messages[3]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_manifest_and_calibration_name_the_line() {
    let dir = scratch_dir("config");
    let cal = std::fs::read_to_string(testdata().join("calibration.toml")).unwrap();
    std::fs::write(dir.join("calibration.toml"), &cal).unwrap();
    std::fs::write(
        dir.join("manifest.csv"),
        format!("{HEADER}0,0.0,a.png,,,,,,,,\n1,oops,b.png,,,,,,,,\n"),
    )
    .unwrap();
    let e = Dataset::load(&dir).unwrap_err().to_string();
    assert!(e.contains("manifest.csv") && e.contains("line 3"), "{e}");

    std::fs::write(
        dir.join("manifest.csv"),
        format!("{HEADER}0,0.0,a.png,,,,,,,,\n"),
    )
    .unwrap();
    let line = cal
        .lines()
        .position(|l| l.starts_with("viewpoint_height_m"))
        .unwrap()
        + 1;
    let bad = cal.replace("viewpoint_height_m = 0.7", "viewpoint_height_m = -0.7");
    std::fs::write(dir.join("calibration.toml"), bad).unwrap();
    let e = Dataset::load(&dir).unwrap_err().to_string();
    assert!(
        e.contains(&format!("line {line}")) && e.contains("viewpoint_height_m"),
        "{e}"
    );

    // A radial table that turns back.
    let bad = cal.replacen("[3.0, ", "[1.0, ", 1);
    assert_ne!(bad, cal);
    std::fs::write(dir.join("calibration.toml"), bad).unwrap();
    let e = Dataset::load(&dir).unwrap_err().to_string();
    assert!(e.contains("radial_table") && e.contains("line"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
