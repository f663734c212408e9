//! The error that crosses the boundary: plain data, no trait objects.

use abi_stable::{
    std_types::{ROption, RString},
    StableAbi,
};
use std::fmt;

/// An extensible error code: a transparent integer with associated constants (abi_stable's
/// "field-less enum as struct" rule), so new codes can be added in a minor version and an
/// old host still prints a newer plugin's code.
#[repr(transparent)]
#[derive(StableAbi, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ErrorCode(pub u16);

impl ErrorCode {
    /// Parameters did not validate (unknown key, wrong type, out of range).
    pub const INVALID_PARAMS: Self = Self(1);
    /// An expected input file or folder is missing.
    pub const MISSING_INPUT: Self = Self(2);
    /// The method's output could not be parsed.
    pub const PARSE_FAILED: Self = Self(3);
    /// A panic was caught inside the plugin.
    pub const PANICKED: Self = Self(4);
    /// Unknown sequence, method variant or other name.
    pub const UNKNOWN_NAME: Self = Self(5);
    /// Reading or writing a file failed.
    pub const IO: Self = Self(6);
    /// The request is valid but this plugin cannot do it (for example a frame mode it does
    /// not support).
    pub const UNSUPPORTED: Self = Self(7);
    /// Input data is malformed (corrupt file, wrong units, inconsistent shapes).
    pub const BAD_DATA: Self = Self(8);
    /// A JSON value crossing the boundary did not match the API's types.
    pub const PROTOCOL: Self = Self(9);
    /// Anything else.
    pub const OTHER: Self = Self(100);

    /// A short name for the code, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::INVALID_PARAMS => "invalid-params",
            Self::MISSING_INPUT => "missing-input",
            Self::PARSE_FAILED => "parse-failed",
            Self::PANICKED => "panicked",
            Self::UNKNOWN_NAME => "unknown-name",
            Self::IO => "io",
            Self::UNSUPPORTED => "unsupported",
            Self::BAD_DATA => "bad-data",
            Self::PROTOCOL => "protocol",
            _ => "other",
        }
    }
}

/// A plugin error: a code, a one-sentence message and an optional hint on how to fix it
/// (compare nushell's `LabeledError`).
#[repr(C)]
#[derive(StableAbi, Debug, Clone, PartialEq, Eq)]
pub struct PluginError {
    /// What kind of failure.
    pub code: ErrorCode,
    /// One sentence saying what went wrong, naming the file or value involved.
    pub message: RString,
    /// How to fix it, if known.
    pub hint: ROption<RString>,
}

impl PluginError {
    /// An error with `code` and `message`.
    pub fn new(code: ErrorCode, message: impl Into<String>) -> Self {
        Self {
            code,
            message: RString::from(message.into()),
            hint: ROption::RNone,
        }
    }
    /// Adds a hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = ROption::RSome(RString::from(hint.into()));
        self
    }
    /// Shorthand for [`ErrorCode::INVALID_PARAMS`].
    pub fn invalid_params(message: impl Into<String>) -> Self {
        Self::new(ErrorCode::INVALID_PARAMS, message)
    }
    /// Shorthand for [`ErrorCode::MISSING_INPUT`].
    pub fn missing_input(message: impl Into<String>) -> Self {
        Self::new(ErrorCode::MISSING_INPUT, message)
    }
    /// Shorthand for [`ErrorCode::IO`].
    pub fn io(message: impl Into<String>) -> Self {
        Self::new(ErrorCode::IO, message)
    }
    /// Shorthand for [`ErrorCode::BAD_DATA`].
    pub fn bad_data(message: impl Into<String>) -> Self {
        Self::new(ErrorCode::BAD_DATA, message)
    }
    /// Shorthand for [`ErrorCode::OTHER`], for wrapping another library's error.
    pub fn other(err: impl fmt::Display) -> Self {
        Self::new(ErrorCode::OTHER, err.to_string())
    }
    /// The message.
    pub fn message(&self) -> &str {
        self.message.as_str()
    }
    /// The hint, if any.
    pub fn hint(&self) -> Option<&str> {
        match &self.hint {
            ROption::RSome(h) => Some(h.as_str()),
            ROption::RNone => None,
        }
    }
}

impl fmt::Display for PluginError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} [{}]", self.message, self.code.name())?;
        if let Some(h) = self.hint() {
            write!(f, "; hint: {h}")?;
        }
        Ok(())
    }
}

impl std::error::Error for PluginError {}
