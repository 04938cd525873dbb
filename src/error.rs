//! The library's error type: one enum for everything a caller can get wrong
//! or an environment can lack. Each message names the file or field.

use std::path::PathBuf;

/// Everything that can go wrong in groundseg. Non-exhaustive: new
/// variants come as new kinds of input do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is out of its documented range.
    #[error("parameter `{field}`: {reason}")]
    Param {
        /// The field's name as in the TOML file.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A parameter file could not be read or parsed.
    #[error("{path}: {reason}")]
    ParamFile {
        /// The file.
        path: PathBuf,
        /// Why it failed.
        reason: String,
    },
    /// An image file could not be read, decoded or written.
    #[error("{path}: {reason}")]
    Image {
        /// The file.
        path: PathBuf,
        /// Why it failed.
        reason: String,
    },
    /// A dataset file or folder is missing, malformed or inconsistent.
    #[error("{path}: {reason}")]
    Dataset {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A model file (learned classifiers) could not be read, or breaks its format.
    #[error("{path}: {reason}")]
    Model {
        /// The file (or `built-in` for the default model).
        path: PathBuf,
        /// What is wrong, naming the field.
        reason: String,
    },
    /// A pilot parameter file (`--pilot`) could not be read, parsed or validated.
    #[error("{path}: {reason}")]
    PilotFile {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the field.
        reason: String,
    },
    /// A flight recording (`--record`, `replay`) or a drone capture
    /// (`probe`) could not be read, or breaks its format.
    #[error("{path}: {reason}")]
    Recording {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A run finished but measured nothing it was asked to measure (a
    /// flight that segmented no front frame, a dataset with nothing scored).
    #[error("{0}")]
    NothingMeasured(String),
    /// A frame's size is outside what the engine supports.
    #[error("frame size {width}x{height}: {reason}")]
    FrameSize {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// The bound it breaks.
        reason: String,
    },
    /// A method needs a bottom reference and none was given.
    #[error("no bottom frame: the {0} method needs at least one bottom image")]
    NoBottom(String),
    /// Ulrich's methods need a front frame's trapezoid first.
    #[error("no reference for {0}: observe a front frame first (its trapezoid is the reference)")]
    NoTrapezoid(String),
    /// An unknown method name.
    #[error("unknown method `{0}`; known methods: {1}")]
    UnknownMethod(String, String),
    /// No GPU adapter could be found or opened.
    #[error("no GPU adapter: {0}")]
    NoAdapter(String),
    /// The GPU reported an error while running the engine: what was being
    /// done, and wgpu's own error as the source when it gave one (shown
    /// in the message too).
    #[error("GPU: {what}{}", source.as_ref().map_or(String::new(), |s| format!(": {s}")))]
    Gpu {
        /// What the engine was doing, e.g. `running a 640x360 plan`.
        what: String,
        /// wgpu's error.
        #[source]
        source: Option<Box<dyn std::error::Error + Send + Sync>>,
    },
    /// A backend was driven out of order (collect before submit, two submits).
    #[error("backend: {0}")]
    Backend(String),
    /// An I/O error on a named path.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// What is wrong, without the file's name (for a caller that names
    /// the file itself).
    pub fn reason(self) -> String {
        match self {
            Error::Io { source, .. } => source.to_string(),
            Error::Dataset { reason, .. }
            | Error::Image { reason, .. }
            | Error::ParamFile { reason, .. }
            | Error::PilotFile { reason, .. }
            | Error::Recording { reason, .. }
            | Error::Model { reason, .. } => reason,
            other => other.to_string(),
        }
    }

    /// A GPU error while doing `what`, with wgpu's error as its source.
    pub fn gpu(
        what: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Error::Gpu {
            what: what.into(),
            source: Some(Box::new(source)),
        }
    }

    /// A GPU error with no error of wgpu's behind it.
    pub fn gpu_failed(what: impl Into<String>) -> Self {
        Error::Gpu {
            what: what.into(),
            source: None,
        }
    }

    /// A parameter error.
    pub fn param(field: &str, reason: impl Into<String>) -> Self {
        Error::Param {
            field: field.to_string(),
            reason: reason.into(),
        }
    }
}
