//! Docs that cannot drift: the checks `.ci/run` runs over `docs/` and the
//! README, so that a doc fails CI the way a test does.
//!
//! - [`examples`]: every TOML example block is loaded by the loader its info
//!   string names (`toml goalkeeper` is a `--config` file);
//! - [`keys`]: every configuration key a doc names exists, `--set` accepts it
//!   at its documented default (and that changes nothing), and every `--set`
//!   in a quoted goalkeeper command is accepted;
//! - [`commands`]: the quoted commands listed in `docs/checks.toml` are re-run
//!   and the figures the doc quotes from them compared with their output.

pub mod commands;
pub mod examples;
pub mod keys;
pub mod markdown;

use std::fmt;
use std::path::PathBuf;

/// One thing a doc gets wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Finding {
    /// The doc.
    pub doc: PathBuf,
    /// 1-based line (0: the whole doc or a manifest entry).
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.doc.display(), self.line, self.message)
    }
}

impl Finding {
    /// A finding at a line of a doc.
    #[must_use]
    pub fn at(doc: &markdown::Doc, line: usize, message: impl Into<String>) -> Self {
        Self {
            doc: doc.path.clone(),
            line,
            message: message.into(),
        }
    }
}
