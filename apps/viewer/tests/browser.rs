//! The viewer in a real browser: headless Chromium (Debian's `chromium`)
//! driven by `playwright-core` (pinned in `browser/package-lock.json`, launched
//! with the system binary, never a browser download).
//!
//! A short simulated game is recorded here; the page must draw each cycle's
//! keeper and ball where the recording has them and name its behaviour, while
//! stepping, scrubbing and playing; a bad file must give a readable error; a
//! live viewer fed frames of two robots must draw both and switch between them.
//!
//! Without Chromium, node or `npm ci` having been run, this prints a loud SKIPPED
//! banner and passes — unless `VIEWER_BROWSER_TEST=required` (set by `.ci/run`),
//! when it fails. Screenshot: `viewer.png` in cargo's test temporary directory, or the path in
//! `VIEWER_SCREENSHOT` (the README's is `docs/viewer.png`).

use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use runtime::config::Config;
use runtime::recording::recording_views;
use runtime::recording::{Recorder, Recording};
use runtime::{backend, run};
use serde_json::json;
use simrobot::Script;

/// Kills the viewer when the test ends, however it ends.
struct Viewer(Child);
impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn start_viewer(source: &[&std::ffi::OsStr]) -> (Viewer, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_viewer"))
        .args(source)
        .args(["--addr", "127.0.0.1:0"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("viewer starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut line)
        .expect("viewer prints its address");
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://127.0.0.1:"))
        .unwrap_or_else(|| panic!("no local URL in {line:?}"))
        .to_owned();
    (Viewer(child), url)
}

fn record_game(path: &Path) {
    let sets: Vec<String> = ["shots.limit=12", "keeper.preset=\"ours\""]
        .iter()
        .map(|s| (*s).to_owned())
        .collect();
    let config = Config::load(None, &sets).expect("config");
    let shots = config.robot.shots.shots().expect("shots");
    let (_robot, mut devices, mut core) =
        backend::simulated_game(&config, Script::Shots(shots)).expect("robot");
    let mut rec = Recorder::create(path, &core).expect("recorder");
    run::run_alone(
        &mut devices,
        &mut core,
        &backend::loop_config(&config),
        Some(&mut rec),
    )
    .expect("game runs");
    rec.finish().expect("recording written");
}

/// Each cycle as the recording has it, read straight from the records (not
/// through the telemetry code the page is fed by).
fn expected(rec: &Recording) -> Vec<serde_json::Value> {
    let mut pose = None;
    rec.cycles
        .iter()
        .map(|c| {
            if let Some(o) = c.sensed.odometry {
                pose = Some(o.pose);
            }
            let b = c.output.trace.ball;
            json!({
                "keeper": pose.map(|p| [p.position.x, p.position.y, p.heading()]),
                "ball": (b.status != messages::TrackStatus::Lost).then_some([b.position.x, b.position.y]),
                "behaviour": c.output.trace.behaviour.name(),
            })
        })
        .collect()
}

/// A calibration set as a venue gives it: three frames at the marked spots of a
/// camera whose stated calibration is off (centre 4.6 px, table 5 % too
/// long), under another carpet shade; written with its stated
/// `calibration.toml`, then calibrated (`after.toml`).
fn camera_set(dir: &Path) -> (PathBuf, PathBuf) {
    use omnirender::{CameraModel, Lighting, Miscalibration, Palette, Renderer, Scene};
    let set = dir.join("venue");
    std::fs::create_dir_all(&set).expect("set dir");
    let field = field::Field::default();
    let error = Miscalibration {
        centre_offset_px: [3.5, -3.0],
        table_scale: 1.05,
    };
    let camera = CameraModel::default_2002().with_centre_moved(error.centre_offset_px);
    let stated = camera.stated_calibration(&error).expect("stated");
    std::fs::write(
        set.join("calibration.toml"),
        stated.to_toml_string().expect("toml"),
    )
    .expect("calibration written");
    let renderer = Renderer::with_palette(
        camera,
        Palette {
            carpet: [50, 125, 80],
            ..Palette::NOMINAL
        },
    );
    let mut rows = Vec::new();
    let mut images = Vec::new();
    let spots = omnicalib::poses::marked_spots(&field);
    for (k, spot) in spots.iter().take(3).enumerate() {
        let p = spot.pose;
        let truth = field::Pose2::from_xy_heading(
            p.position.x + 0.03,
            p.position.y - 0.02,
            p.heading() + 0.05,
        );
        let scene = Scene {
            field,
            robot: truth,
            obstacles: vec![],
            ball: Some(spot.ball),
        };
        let lighting = Lighting {
            gain: 0.8,
            noise_sigma: 2.0,
            blur_sigma_px: 0.5,
            ..Lighting::default()
        };
        let img = renderer
            .render(&scene, &lighting, k as u64)
            .expect("render");
        let file = format!("spot_{k}.png");
        img.save(set.join(&file)).expect("png");
        rows.push(frameset::manifest::ManifestRow::rendered(
            k as u64,
            k as f64 * 0.1,
            file,
            truth,
            None,
            0,
        ));
        images.push((img, p, spot.ball));
    }
    let manifest = std::fs::File::create(set.join("manifest.csv")).expect("manifest");
    frameset::manifest::write(manifest, &rows).expect("manifest written");
    let names: Vec<String> = rows.iter().map(|r| r.file.clone()).collect();
    let shots: Vec<omnicalib::Shot<'_>> = images
        .iter()
        .zip(&names)
        .map(|((img, placed, ball), file)| omnicalib::Shot {
            file,
            frame: img.into(),
            placed: *placed,
            ball: Some(*ball),
        })
        .collect();
    let start = omnivision::CameraCalibration {
        geometry: stated,
        colours: None,
    };
    let (_, fitted, _) =
        omnicalib::calibrate(&shots, &start, &field, &mut |_| {}).expect("calibrates");
    let after = dir.join("after.toml");
    std::fs::write(&after, fitted.to_toml_string().expect("toml")).expect("after written");
    (set, after)
}

/// What the camera page must draw for each frame and calibration: the
/// calibration's centre and annulus (from its file), and what the localizer
/// finds through it (run here, not through the page's server).
fn camera_expected(set: &Path, after: &Path) -> Vec<serde_json::Value> {
    let data = frameset::Dataset::load(set).expect("set");
    let mut out = Vec::new();
    for (name, path) in [
        ("set", set.join("calibration.toml")),
        ("after", after.to_owned()),
    ] {
        let file = frameset::read_camera_file(&path).expect("camera file");
        let cal = file.geometry.clone();
        let table = omnivision::ColourTable::new(file.colours_or(data.colours)).expect("colours");
        let mut loc = selfloc::Localizer::new(
            cal.clone(),
            data.field,
            table,
            selfloc::LocalizerConfig::default(),
        )
        .expect("localizer");
        for entry in &data.entries {
            let img = data.load_frame(entry).expect("frame");
            let pose = loc.localize((&img).into(), None).ok().map(|l| l.pose);
            let posts = loc.trace().posts().iter().flatten().count();
            let lines = loc
                .line_points_shown()
                .filter(|p| cal.floor_to_pixel(*p).is_some())
                .count();
            let c = cal.centre();
            // The middle of the kicker's default sector (0.45 m out on the left)
            // at a ball centre's height: inside the outline the page draws.
            let inside = cal
                .point_to_pixel(field::Point2::new(0.0, 0.45), 0.11)
                .map(|p| [p.u, p.v]);
            out.push(json!({
                "blind_inside": inside,
                "frame": entry.frame,
                "calibration": name,
                "centre": [c.u, c.v],
                "annulus": [cal.body_radius_px(), cal.rim_radius_px()],
                "posts": posts,
                "lines": lines,
                "posed": pose.is_some(),
            }));
        }
    }
    out
}

fn main() {
    let required = std::env::var("VIEWER_BROWSER_TEST").is_ok_and(|v| v == "required");
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let chromium = std::env::var("VIEWER_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    let client = here.join("browser/node_modules/playwright-core");
    let node_ok = Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    let missing: Vec<String> = [
        (!Path::new(&chromium).exists()).then(|| format!("{chromium} (apt-get install chromium)")),
        (!node_ok).then(|| "node (apt-get install nodejs npm)".to_owned()),
        (!client.exists()).then(|| format!("{} (npm ci in apps/viewer/browser)", client.display())),
    ]
    .into_iter()
    .flatten()
    .collect();
    if !missing.is_empty() {
        let banner = "!".repeat(78);
        println!(
            "{banner}\n!! BROWSER TEST SKIPPED: missing {}",
            missing.join(", ")
        );
        println!(
            "!! `bash .ci/run` installs them; VIEWER_BROWSER_TEST=required makes this a failure.\n{banner}"
        );
        if required {
            println!("browser: 0 passed, 1 failed");
            std::process::exit(1);
        }
        println!("browser: 0 passed, 0 failed, 1 skipped");
        return;
    }

    let dir = tempfile::tempdir().expect("tempdir");
    let good = dir.path().join("game.gkrec");
    record_game(&good);
    let rec = Recording::read(&good).expect("recording reads back");
    let expected = expected(&rec);
    let n = expected.len();
    let behaviours: std::collections::BTreeSet<&str> = expected
        .iter()
        .filter_map(|e| e["behaviour"].as_str())
        .collect();
    assert!(n > 150, "the game is long enough to play ({n} cycles)");
    assert!(
        behaviours.len() >= 2,
        "the game shows more than one behaviour: {behaviours:?}"
    );
    // The picture: a cycle with the ball moving and the keeper intercepting, if any.
    let screenshot_cycle = rec
        .cycles
        .iter()
        .position(|c| {
            c.output.trace.behaviour == messages::Behaviour::InterceptBall
                && c.output.trace.ball.velocity.is_some()
        })
        .map_or(n / 2, |i| (i + 8).min(n - 1));
    let bad = dir.path().join("bad.gkrec");
    std::fs::write(&bad, b"GKREC but not really a recording").expect("bad file");

    let (_good_viewer, url) = start_viewer(&[good.as_os_str()]);
    let (_bad_viewer, bad_url) = start_viewer(&[bad.as_os_str()]);
    // Live, two robots: frames of the recording sent as robots 1 and 2 would send them.
    let udp = UdpSocket::bind("127.0.0.1:0")
        .expect("udp")
        .local_addr()
        .expect("addr");
    let udp_arg = udp.to_string();
    let (_live_viewer, live_url) =
        start_viewer(&["--live".as_ref(), std::ffi::OsStr::new(&udp_arg)]);
    let frames = recording_views(&rec).expect("frames");
    let live: Vec<telemetry::CycleView> = [(1u8, screenshot_cycle), (2, n / 2)]
        .iter()
        .map(|&(robot, i)| telemetry::CycleView {
            robot,
            ..frames[i].clone()
        })
        .collect();
    let tx = UdpSocket::bind("127.0.0.1:0").expect("udp");
    let mut buf = Vec::new();
    // Keep-latest on the viewer's side: sending twice changes nothing but covers a lost datagram.
    for f in live.iter().chain(&live) {
        f.to_bytes(&mut buf).expect("encodes");
        tx.send_to(&buf, udp).expect("sent");
    }
    let live_expect: Vec<_> = live
        .iter()
        .map(|f| {
            let k = f.keeper.as_ref().expect("a pose");
            json!({
                "robot": f.robot,
                "cycle": f.cycle,
                "keeper": [k.position[0], k.position[1], k.heading_rad],
                "behaviour": f.behaviour,
            })
        })
        .collect();
    let (venue, after) = camera_set(dir.path());
    let camera_expect = camera_expected(&venue, &after);
    let frames_spec = format!("frames:{}", venue.display());
    let play_spec = format!("play:{}", venue.display());
    let (_camera_viewer, camera_url) = start_viewer(&[
        "--camera".as_ref(),
        std::ffi::OsStr::new(&frames_spec),
        "--calibration".as_ref(),
        after.as_os_str(),
        "--blind-sector".as_ref(),
    ]);
    let (_live_camera_viewer, camera_live_url) = start_viewer(&[
        "--camera".as_ref(),
        std::ffi::OsStr::new(&play_spec),
        "--calibration".as_ref(),
        after.as_os_str(),
    ]);
    let camera_shot: PathBuf = std::env::var_os("VIEWER_CAMERA_SCREENSHOT").map_or_else(
        || Path::new(env!("CARGO_TARGET_TMPDIR")).join("camera.png"),
        PathBuf::from,
    );
    let shot: PathBuf = std::env::var_os("VIEWER_SCREENSHOT").map_or_else(
        || Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer.png"),
        PathBuf::from,
    );
    let cfg = dir.path().join("check.json");
    std::fs::write(
        &cfg,
        serde_json::to_vec(&json!({
            "url": url,
            "bad_url": bad_url,
            "live_url": live_url,
            "live": live_expect,
            "bad_message": "not a goalkeeper recording",
            "chromium": chromium,
            "profile_dir": dir.path().join("profile"),
            "expected": expected,
            "steps": 30,
            "scrub_to": [n - 1, n / 3, 2 * n / 3, 5],
            "screenshot_cycle": screenshot_cycle,
            "screenshot": shot,
            "camera_url": camera_url,
            "camera_live_url": camera_live_url,
            "camera": camera_expect,
            "camera_screenshot": camera_shot,
        }))
        .expect("json"),
    )
    .expect("config written");
    let status = Command::new("node")
        .arg(here.join("browser/check.mjs"))
        .arg(&cfg)
        .current_dir(here.join("browser"))
        .status()
        .expect("node runs");
    println!("screenshots: {} {}", shot.display(), camera_shot.display());
    assert!(status.success(), "the browser checks failed (see above)");
}
