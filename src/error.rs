//! Errors a user can act on, and the process exit codes they map to.
//!
//! Every failure caused by what the user gave us (a scenario file, a flag, an
//! output folder) is an [`InputError`]: it names the file, the field (with
//! line:column when the TOML parser knows it) and the allowed range, and the
//! binary exits with [`EXIT_BAD_INPUT`]. Everything else is a [`SimError::Io`]
//! or [`SimError::Runtime`] and exits with 1.

use std::fmt;
use std::path::Path;

/// Exit code for bad input: malformed scenario, impossible track, missing
/// file, flag out of range, unusable output folder.
pub const EXIT_BAD_INPUT: i32 = 2;

/// Exit code for a failure that is not the user's input (I/O during a run,
/// a numerical blow-up).
pub const EXIT_FAILURE: i32 = 1;

/// A problem with something the user supplied.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file (or `<embedded default>`, `<command line>`) the problem is in.
    pub file: String,
    /// Dotted path of the offending field, e.g. `simulation.dt`.
    pub field: Option<String>,
    /// 1-based line and column of the field in `file`, when known.
    pub location: Option<(usize, usize)>,
    /// What is wrong.
    pub message: String,
    /// The allowed values, e.g. `(0, 0.05] s`.
    pub allowed: Option<String>,
}

impl InputError {
    /// An error about a whole file (missing, unreadable, unwritable).
    pub fn file(file: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            file: file.into(),
            field: None,
            location: None,
            message: message.into(),
            allowed: None,
        }
    }

    /// An error about one field, with its allowed range.
    pub fn field(
        file: impl Into<String>,
        field: impl Into<String>,
        message: impl Into<String>,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            file: file.into(),
            field: Some(field.into()),
            location: None,
            message: message.into(),
            allowed: Some(allowed.into()),
        }
    }

    /// The same error, located at a 1-based line and column.
    pub fn at(mut self, line: usize, column: usize) -> Self {
        self.location = Some((line, column));
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((line, col)) = self.location {
            write!(f, ":{line}:{col}")?;
        }
        write!(f, ": ")?;
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        write!(f, "{}", self.message)?;
        if let Some(allowed) = &self.allowed {
            write!(f, " (allowed: {allowed})")?;
        }
        Ok(())
    }
}

impl std::error::Error for InputError {}

/// Any failure of a command.
#[derive(Debug)]
pub enum SimError {
    /// The user's input is unusable; exit code 2.
    Input(InputError),
    /// Reading or writing failed for a reason outside the user's input.
    Io {
        /// The path being read or written.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The simulation itself failed (for example a non-finite state).
    Runtime(String),
}

impl SimError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }

    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Input(_) => EXIT_BAD_INPUT,
            Self::Io { .. } | Self::Runtime(_) => EXIT_FAILURE,
        }
    }
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Input(e) => write!(f, "{e}"),
            Self::Io { path, source } => write!(f, "{path}: {source}"),
            Self::Runtime(msg) => write!(f, "{msg}"),
        }
    }
}

impl std::error::Error for SimError {}

impl From<InputError> for SimError {
    fn from(e: InputError) -> Self {
        Self::Input(e)
    }
}
