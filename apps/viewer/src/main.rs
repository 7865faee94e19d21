//! `viewer run.gkrec`: a recorded game in the browser; `viewer --live`: the
//! telemetry of running keepers (`goalkeeper --view`). Prints the page's
//! address on its first line.

use std::net::UdpSocket;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use clap::Parser;
use frameset::Dataset;
use viewer::server::Server;
use viewer::source::{LiveFrames, RecordedGame, Source};

/// The game interface in the browser.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    /// A recording (`goalkeeper --record FILE`) to play.
    recording: Option<PathBuf>,
    /// Show live telemetry received on this UDP address instead of a recording
    /// (`goalkeeper --view` sends to 127.0.0.1:5140 by default).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:5140")]
    live: Option<String>,
    /// The camera page instead of a game: `frames:DIR` (a recorded or rendered
    /// set, stepped through), `play:DIR` (the set played at its pace, as a
    /// live camera), `v4l:/dev/videoN` (a live camera; build with
    /// `--features v4l2`).
    #[arg(long, value_name = "SPEC")]
    camera: Option<String>,
    /// With --camera: a camera calibration (`calibrate --out`) to show the frames
    /// through, after the set's own (for `v4l:` the only one unless --before).
    #[arg(long, value_name = "FILE")]
    calibration: Option<PathBuf>,
    /// With --camera: a calibration to compare with, shown first.
    #[arg(long, value_name = "FILE")]
    before: Option<PathBuf>,
    /// With --camera: the kicker hides a blind sector (its pixels are not
    /// classified, as on the robot): RANGE_M,HALF_WIDTH_M,BEARING_DEG, or the
    /// keeper's default (0.7 m, ±0.15 m, on its left) without a value.
    #[arg(long, value_name = "R,W,B", num_args = 0..=1, default_missing_value = "0.7,0.15,90")]
    blind_sector: Option<String>,
    /// Where the page is served (port 0: any free port).
    #[arg(long, default_value = "127.0.0.1:8080")]
    addr: String,
}

fn main() {
    if let Err(e) = run(&Cli::parse()) {
        eprintln!("viewer: {e:#}");
        std::process::exit(1);
    }
}

/// The camera page's source and calibrations from the command line.
fn camera_source(cli: &Cli, spec: &str) -> Result<(Source, String)> {
    use viewer::camera::{CameraPage, Frames, LiveFrames};
    let read = |p: &PathBuf| frameset::read_camera_file(p).map_err(anyhow::Error::from);
    let mut calibrations = Vec::new();
    if let Some(b) = &cli.before {
        calibrations.push(("before".to_owned(), read(b)?));
    }
    let set_of = |dir: &str| Dataset::load(std::path::Path::new(dir)).map_err(anyhow::Error::from);
    let (frames, colours, field) = if let Some(dir) = spec.strip_prefix("frames:") {
        let set = set_of(dir)?;
        if cli.before.is_none() {
            calibrations.push(("set".to_owned(), read(&set.dir.join("calibration.toml"))?));
        }
        let (colours, field) = (set.colours, set.field);
        (Frames::Set(Box::new(set)), colours, field)
    } else if let Some(dir) = spec.strip_prefix("play:") {
        let set = set_of(dir)?;
        if cli.before.is_none() {
            calibrations.push(("set".to_owned(), read(&set.dir.join("calibration.toml"))?));
        }
        let (colours, field) = (set.colours, set.field);
        let clock: Arc<dyn hardware::Clock> = Arc::new(hardware::MonotonicClock::new());
        let camera =
            frameset::SetCamera::new(set, hardware::CameraId::Omni, clock, frameset::Ending::Loop)?;
        (
            Frames::Live(std::sync::Mutex::new(LiveFrames::new(Box::new(camera)))),
            colours,
            field,
        )
    } else if let Some(path) = spec.strip_prefix("v4l:") {
        let Some(cal) = &cli.calibration else {
            bail!("--camera v4l:{path} needs --calibration FILE (its size and geometry)");
        };
        let file = read(cal)?;
        let camera = v4l2_camera(path, &file.geometry)?;
        (
            Frames::Live(std::sync::Mutex::new(LiveFrames::new(camera))),
            omnivision::ColourThresholds::default(),
            field::Field::default(),
        )
    } else {
        bail!("--camera {spec}: give frames:DIR, play:DIR or v4l:DEVICE");
    };
    if let Some(c) = &cli.calibration {
        calibrations.push(("after".to_owned(), read(c)?));
    }
    let blind = cli.blind_sector.as_deref().map(blind_sector).transpose()?;
    let page = CameraPage::new(spec.to_owned(), frames, calibrations, colours, field, blind)
        .map_err(anyhow::Error::msg)?;
    let what = format!("the camera page of {spec}");
    Ok((Source::Camera(Arc::new(page)), what))
}

/// `RANGE_M,HALF_WIDTH_M,BEARING_DEG` as a validated blind sector.
fn blind_sector(text: &str) -> Result<field::BlindSector> {
    let v: Vec<f64> = text
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--blind-sector {text}: three numbers, R,W,B"))?;
    let [range_m, half_width_m, bearing_deg] = v[..] else {
        bail!("--blind-sector {text}: three numbers, RANGE_M,HALF_WIDTH_M,BEARING_DEG");
    };
    field::BlindSector {
        range_m,
        half_width_m,
        bearing_rad: bearing_deg.to_radians(),
    }
    .validate()
    .map_err(anyhow::Error::from)
}

#[cfg(feature = "v4l2")]
fn v4l2_camera(
    path: &str,
    c: &omnivision::Calibration,
) -> Result<Box<dyn hardware::Camera + Send>> {
    use v4l2camera::{CaptureCamera, PixelFormat, StreamFormat, V4l2Device};
    let want = StreamFormat {
        format: PixelFormat::Yuyv,
        width: c.width_px(),
        height: c.height_px(),
    };
    let device = V4l2Device::new(path, want, std::time::Duration::from_millis(200));
    let clock: Arc<dyn hardware::Clock> = Arc::new(hardware::MonotonicClock::new());
    let camera = CaptureCamera::spawn(
        device,
        hardware::CameraId::Omni,
        clock,
        std::time::Duration::from_secs(1),
    )
    .context("starting the camera thread")?;
    Ok(Box::new(camera))
}

#[cfg(not(feature = "v4l2"))]
fn v4l2_camera(
    path: &str,
    _: &omnivision::Calibration,
) -> Result<Box<dyn hardware::Camera + Send>> {
    bail!(
        "--camera v4l:{path}: this viewer has no V4L2 support; build it with `--features v4l2` (needs libclang)"
    )
}

fn run(cli: &Cli) -> Result<()> {
    if let Some(spec) = &cli.camera {
        if cli.recording.is_some() || cli.live.is_some() {
            bail!("give --camera alone, without a recording or --live");
        }
        let (source, what) = camera_source(cli, spec)?;
        let server = Server::bind(&cli.addr, source)?;
        let addr = server.addr().context("the server has no IP address")?;
        println!("viewer: http://{addr}/ showing {what}");
        server.run();
        return Ok(());
    }
    if cli.calibration.is_some() || cli.before.is_some() {
        bail!("--calibration and --before go with --camera");
    }
    let (source, what) = match (&cli.recording, &cli.live) {
        (Some(path), None) => {
            let game = RecordedGame::load(path);
            let what = match &game.frames {
                Ok(f) => format!("recording {} ({} cycles)", path.display(), f.len()),
                Err(e) => format!("recording that cannot be shown: {e}"),
            };
            (Source::Recorded(Arc::new(game)), what)
        }
        (None, Some(addr)) => {
            let socket = UdpSocket::bind(addr)
                .with_context(|| format!("listening for telemetry on {addr}"))?;
            let live = Arc::new(LiveFrames::default());
            let rx = Arc::clone(&live);
            std::thread::Builder::new()
                .name("telemetry".into())
                .spawn(move || {
                    let e = rx.receive(&socket);
                    eprintln!("viewer: telemetry socket failed, no more live frames: {e}");
                })
                .context("starting the telemetry receiver")?;
            (
                Source::Live(live),
                format!("live telemetry on udp://{addr}"),
            )
        }
        (Some(_), Some(_)) => bail!("give a recording or --live, not both"),
        (None, None) => bail!("give a recording to play, or --live for running keepers"),
    };
    let server = Server::bind(&cli.addr, source)?;
    let addr = server.addr().context("the server has no IP address")?;
    println!("viewer: http://{addr}/ showing {what}");
    server.run();
    Ok(())
}
