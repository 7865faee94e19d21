//! TOML examples: each ```` ```toml LOADER ```` block is read by the loader it
//! names, as a user who copies it would; a block that names none is a finding
//! (an example nobody loads drifts unseen).

use crate::markdown::Doc;
use crate::{Finding, keys::load_config};

/// Who reads a TOML example.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loader {
    /// The goalkeeper program's `--config FILE`.
    Goalkeeper,
    /// A behaviour configuration (`[keeper]`, `shootout --keeper-config`).
    Keeper,
    /// A camera calibration (`calibration.toml`).
    Calibration,
    /// Colour thresholds (`colours.toml`).
    Colours,
}

impl Loader {
    /// The tag after `toml` in the info string.
    #[must_use]
    pub fn from_tag(tag: &str) -> Option<Self> {
        match tag {
            "goalkeeper" => Some(Self::Goalkeeper),
            "keeper" => Some(Self::Keeper),
            "calibration" => Some(Self::Calibration),
            "colours" => Some(Self::Colours),
            _ => None,
        }
    }

    /// Loads `text`; the loader's own message on failure.
    ///
    /// # Errors
    /// What the loader says.
    pub fn load(self, text: &str) -> Result<(), String> {
        match self {
            Self::Goalkeeper => {
                let file = tempfile::NamedTempFile::new().map_err(|e| e.to_string())?;
                std::fs::write(file.path(), text).map_err(|e| e.to_string())?;
                load_config(Some(file.path()), &[]).map(|_| ())
            }
            Self::Keeper => behaviour::GoalkeeperConfig::from_toml_str(text)
                .map(|_| ())
                .map_err(|e| e.to_string()),
            Self::Calibration => omnivision::Calibration::from_toml_str(text)
                .map(|_| ())
                .map_err(|e| e.to_string()),
            Self::Colours => toml::from_str::<omnivision::ColourThresholds>(text)
                .map_err(|e| e.to_string())
                .and_then(|t| t.validate().map_err(|e| e.to_string())),
        }
    }
}

/// Loads every TOML example of `doc`.
#[must_use]
pub fn check(doc: &Doc) -> Vec<Finding> {
    let mut out = Vec::new();
    for block in doc.blocks() {
        let mut words = block.info.split_whitespace();
        if words.next() != Some("toml") {
            continue;
        }
        let Some(loader) = words.next().and_then(Loader::from_tag) else {
            out.push(Finding::at(
                doc,
                block.line,
                "a TOML example names no loader: write ```toml goalkeeper, keeper, calibration or colours",
            ));
            continue;
        };
        if let Err(e) = loader.load(&block.body) {
            out.push(Finding::at(
                doc,
                block.line,
                format!("this {loader:?} example does not load: {e}"),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_broken_example_and_an_untagged_one_are_found() {
        let doc = Doc::from_text(
            "x.md",
            "```toml goalkeeper\nwatchdog_ms = 200\n```\n\n```toml goalkeeper\nwatchdog_msec = 200\n```\n\n```toml\na = 1\n```\n",
        );
        let found = check(&doc);
        assert_eq!(found.len(), 2, "{found:?}");
        assert_eq!(found[0].line, 5);
        assert!(found[0].message.contains("watchdog_msec"), "{}", found[0]);
        assert_eq!(found[1].line, 9);
    }
}
