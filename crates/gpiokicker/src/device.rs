//! The valve's line on the Linux GPIO character device (`gpiocdev`, v2 uAPI).

use gpiocdev::Request;
use gpiocdev::line::Value;

use crate::config::{ActiveLevel, GpioKickerConfig};
use crate::kicker::KickerError;
use crate::valve::{LineError, ValveLine};

/// The consumer name the kernel shows for the line (`gpioinfo`).
const CONSUMER: &str = "socrob-kicker";

/// One requested output line, driven by logical value (the active level is
/// set in the request, so `true` always opens the valve).
pub struct GpioLine {
    request: Request,
}

impl GpioLine {
    /// Requests the configured line as an output, inactive (valve closed).
    ///
    /// # Errors
    /// The chip missing or not a GPIO chip, the line missing or busy, no permission.
    pub fn open(config: &GpioKickerConfig) -> Result<Self, KickerError> {
        let chip = config.chip.display().to_string();
        let info = gpiocdev::chip::Chip::from_path(&config.chip)
            .and_then(|c| c.info())
            .map_err(|e| open_error(&chip, config.line, &e))?;
        if config.line >= info.num_lines {
            return Err(KickerError::LineMissing {
                chip,
                line: config.line,
                lines: info.num_lines,
            });
        }
        let mut builder = Request::builder();
        builder
            .on_chip(&config.chip)
            .with_consumer(CONSUMER)
            .with_line(config.line);
        match config.active {
            ActiveLevel::High => builder.as_active_high(),
            ActiveLevel::Low => builder.as_active_low(),
        };
        let request = builder
            .as_output(Value::Inactive)
            .request()
            .map_err(|e| open_error(&chip, config.line, &e))?;
        Ok(Self { request })
    }
}

impl ValveLine for GpioLine {
    fn set_open(&mut self, open: bool) -> Result<(), LineError> {
        let v = if open { Value::Active } else { Value::Inactive };
        self.request
            .set_lone_value(v)
            .map_err(|e| LineError(e.to_string()))
    }
}

/// The OS error number inside a gpiocdev error, if there is one.
fn errno(e: &gpiocdev::Error) -> Option<i32> {
    match e {
        gpiocdev::Error::Os(n) => Some(n.0),
        gpiocdev::Error::Uapi(_, gpiocdev_uapi::Error::Os(n)) => Some(n.0),
        _ => None,
    }
}

/// A named error for a failed open or request.
fn open_error(chip: &str, line: u32, e: &gpiocdev::Error) -> KickerError {
    let chip = chip.to_string();
    if let gpiocdev::Error::GpioChip(_, kind) = e {
        return KickerError::NotAGpioChip {
            chip,
            why: kind.to_string(),
        };
    }
    match errno(e).map(|n| std::io::Error::from_raw_os_error(n).kind()) {
        Some(std::io::ErrorKind::NotFound) => KickerError::ChipMissing { chip },
        Some(std::io::ErrorKind::ResourceBusy) => KickerError::LineBusy { chip, line },
        Some(std::io::ErrorKind::PermissionDenied) => KickerError::PermissionDenied { chip },
        _ => KickerError::Line {
            chip,
            line,
            why: e.to_string(),
        },
    }
}
