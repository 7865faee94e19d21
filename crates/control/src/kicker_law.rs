//! What the two tracking laws share: a validated configuration, the side the
//! kicker faces, and the TOML loader ([`crate::ArcLaw`], [`crate::LineLaw`]).

use serde::de::DeserializeOwned;

use crate::{ControlError, KickerSide};

/// A tracking law's parameters, able to check themselves.
pub trait LawConfig: DeserializeOwned + Sized {
    /// The parameters, if every one is valid.
    ///
    /// # Errors
    /// The first invalid parameter, by name.
    fn validated(self) -> Result<Self, ControlError>;
}

/// A tracking law: its validated parameters and its kicker's side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KickerLaw<C> {
    pub(crate) config: C,
    pub(crate) kicker: KickerSide,
}

impl<C: LawConfig> KickerLaw<C> {
    /// Validates the parameters; the kicker faces `kicker`.
    ///
    /// # Errors
    /// An invalid parameter.
    pub fn new(config: C, kicker: KickerSide) -> Result<Self, ControlError> {
        Ok(Self {
            config: config.validated()?,
            kicker,
        })
    }

    /// Parses and validates a TOML table of the parameters, for a kicker on `kicker`.
    ///
    /// # Errors
    /// Text that does not parse, or an invalid parameter.
    pub fn from_toml_str(text: &str, kicker: KickerSide) -> Result<Self, ControlError> {
        Self::new(toml::from_str(text)?, kicker)
    }

    /// The side the kicker faces.
    #[must_use]
    pub const fn kicker(&self) -> KickerSide {
        self.kicker
    }

    /// The parameters.
    #[must_use]
    pub const fn config(&self) -> &C {
        &self.config
    }
}
