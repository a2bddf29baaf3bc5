//! Errors of the simulation and tool layer.

use std::path::PathBuf;

use crate::hdl::HdlError;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A required external tool is not on PATH. Never a skip: install it.
    #[error("`{tool}` was not found on PATH; install it with `apt-get install {package}` (Debian/Ubuntu)")]
    ToolMissing {
        tool: &'static str,
        package: &'static str,
    },
    /// The tool ran and failed; `log` is its own output.
    #[error("{tool} failed ({status}):\n{log}")]
    ToolFailed {
        tool: &'static str,
        status: String,
        log: String,
    },
    /// The simulation binary reported a problem (timeout, bad input file...).
    #[error("simulation failed ({status}):\n{log}")]
    Run { status: String, log: String },
    /// The stream description does not match the design's ports.
    #[error("harness/port mismatch: {0}")]
    Ports(String),
    /// The simulation output could not be read back.
    #[error("cannot parse simulation output {path}: {message}")]
    Output { path: PathBuf, message: String },
    #[error(transparent)]
    Hdl(#[from] HdlError),
    #[error("I/O error on {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl SimError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        SimError::Io {
            path: path.into(),
            source,
        }
    }
}
