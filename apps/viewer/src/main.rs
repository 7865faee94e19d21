//! `viewer run.gkrec`: a recorded game in the browser; `viewer --live`: the
//! telemetry of running keepers (`goalkeeper --view`). Prints the page's
//! address on its first line.

use std::net::UdpSocket;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use clap::Parser;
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

fn run(cli: &Cli) -> Result<()> {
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
