//! A simulated Scout on a pseudo-terminal, for trying the driver (or the
//! goalkeeper binary) without a robot:
//!
//! ```sh
//! scout-emulator /tmp/scout      # then open /tmp/scout as the serial port
//! ```
//!
//! Prints the robot's pose once a second until killed.

use std::process::ExitCode;
use std::time::Duration;

use scout::emulator::{Emulator, EmulatorConfig};

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "/tmp/scout".into());
    let emulator = match Emulator::start(EmulatorConfig::default(), &path) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("scout-emulator: cannot start on {path}: {e}");
            return ExitCode::FAILURE;
        }
    };
    println!("scout-emulator: serial port at {path} (38400 8N1)");
    loop {
        std::thread::sleep(Duration::from_secs(1));
        let (pose, wheels) = emulator.with_robot(|s| (s.pose(), s.wheels()));
        println!(
            "pose x={:.3} m y={:.3} m heading={:.3} rad  wheels l={:.3} r={:.3} m/s",
            pose.position.x,
            pose.position.y,
            pose.heading(),
            wheels.left_mps,
            wheels.right_mps
        );
    }
}
