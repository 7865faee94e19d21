//! The program's log on stderr: plain text for people (colours only when
//! stderr is a terminal: a log written to a file or a pipe carries no escape
//! codes), or one JSON object per line for machines (`--log-format json`,
//! tracing-subscriber's JSON layer: `timestamp`, `level`, `target`, `fields`
//! with the message and every field).

use std::io::IsTerminal;

use tracing_subscriber::EnvFilter;

/// How log lines are written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LogFormat {
    /// Text, coloured on a terminal only.
    #[default]
    Text,
    /// One JSON object per line.
    Json,
}

impl std::str::FromStr for LogFormat {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "text" => Ok(Self::Text),
            "json" => Ok(Self::Json),
            _ => Err(format!("{s:?} is not a log format: text or json")),
        }
    }
}

/// The log cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The filter does not parse.
    #[error("--log {filter:?}: {message}")]
    Filter {
        /// What was given.
        filter: String,
        /// The parser's message.
        message: String,
    },
    /// A subscriber was set already (a second call).
    #[error("the log is already set up")]
    AlreadySet,
}

/// Installs the log for the process: `filter` in tracing's `EnvFilter` syntax
/// (`warn`, `runtime=debug,info`), written to stderr in `format`.
///
/// # Errors
/// A filter that does not parse (named, not replaced by a default), or a log
/// set up before.
pub fn init(filter: &str, format: LogFormat) -> Result<(), LogError> {
    let filter = EnvFilter::try_new(filter).map_err(|e| LogError::Filter {
        filter: filter.into(),
        message: e.to_string(),
    })?;
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    match format {
        LogFormat::Text => builder
            .with_ansi(std::io::stderr().is_terminal())
            .try_init(),
        LogFormat::Json => builder.json().try_init(),
    }
    .map_err(|_| LogError::AlreadySet)
}
