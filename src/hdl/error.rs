//! The backend's error type: every way emission can fail, as a value.

use std::path::PathBuf;

/// Why a block could not be turned into Verilog (or written out).
#[derive(Debug, thiserror::Error)]
pub enum HdlError {
    /// The requested top-level module name is not a plain Verilog identifier.
    #[error("invalid top-level module name {0:?}: use letters, digits and single underscores, starting with a letter")]
    BadTopName(String),
    /// rust-hdl's own design checks (`check_all`) rejected the block.
    #[error("rust-hdl design check failed: {0}")]
    Check(String),
    /// rust-hdl (or a block's `hdl()`/`connect()`) panicked; the message is kept.
    #[error("rust-hdl panicked while {during}: {message}")]
    Panic { during: String, message: String },
    /// A construct in a kernel that this backend cannot translate faithfully.
    #[error("in module {module}: {message}")]
    Emit { module: String, message: String },
    /// Writing the output directory failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl HdlError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        HdlError::Io {
            path: path.into(),
            source,
        }
    }
}
