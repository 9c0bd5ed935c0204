//! The one error type of the library: every failure says what went wrong and where.
//!
//! Two kinds: what the caller can fix (a scenario value, named by its JSON path; an edit of a
//! running world, named by the edit; an argument; geometry the panel method cannot take; a
//! file that cannot be read or written), and what only a fix of the library can
//! ([`Error::Internal`], a broken invariant). [`Error::is_internal`] tells them apart.

use thiserror::Error;

/// Everything the panelnav library can refuse or fail at.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// A scenario file or string could not be read as a scenario; `path` is the JSON path.
    #[error("scenario: {path}: {message}")]
    Scenario {
        /// JSON path of the offending value, e.g. `obstacles[2].polygon[1]`.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// An edit of a running world was refused; the world is as it was.
    #[error("{edit}: {message}")]
    Edit {
        /// The edit, e.g. `move obstacle 2`.
        edit: String,
        /// Why it was refused, e.g. `obstacle 2 would overlap robot 0`.
        message: String,
    },
    /// A command-line or API argument is out of range or names nothing known.
    #[error("{0}")]
    InvalidArgument(String),
    /// An obstacle's geometry cannot be turned into a valid closed contour.
    #[error("{body}: {message}")]
    Geometry {
        /// Which body, e.g. `obstacle 2` or `sensed contour 0`.
        body: String,
        /// What is wrong with it.
        message: String,
    },
    /// The panel system is singular or too ill-conditioned to trust.
    #[error(
        "panel system with {unknowns} unknowns is ill-conditioned (condition number estimate {condition:.3e}); \
         check for overlapping or nearly coincident panels"
    )]
    IllConditioned {
        /// Size of the linear system.
        unknowns: usize,
        /// Estimated 1-norm condition number.
        condition: f64,
    },
    /// An iterative panel solve missed its residual bound.
    #[error(
        "iterative panel solve with {unknowns} unknowns stopped at relative residual {residual:.1e} after {products} products"
    )]
    NotConverged {
        /// Size of the linear system.
        unknowns: usize,
        /// Relative residual reached.
        residual: f64,
        /// Matrix-vector products spent.
        products: usize,
    },
    /// A computed value was not finite (a guard, not an expected outcome).
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Which quantity.
        what: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A GPU adapter, device or surface could not be obtained or used.
    #[cfg(feature = "render")]
    #[error("GPU: {0}")]
    Gpu(String),
    /// An internal invariant broke: a bug in panelnav, not in its input.
    #[error("internal error (please report): {0}")]
    Internal(String),
}

/// Library result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A geometry error for the named body.
    pub fn geometry(body: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Geometry {
            body: body.into(),
            message: message.into(),
        }
    }

    /// A scenario error at a JSON path.
    pub fn scenario(path: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Scenario {
            path: path.into(),
            message: message.into(),
        }
    }

    /// A refused edit.
    pub fn edit(edit: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Edit {
            edit: edit.into(),
            message: message.into(),
        }
    }

    /// An I/O error on the file at `path`.
    pub fn io(path: impl std::fmt::Display, message: impl std::fmt::Display) -> Self {
        Error::Io {
            path: path.to_string(),
            message: message.to_string(),
        }
    }

    /// Whether this is a broken invariant of the library (a bug) rather than something the
    /// caller asked for, gave or has (a refused scenario, edit or argument, geometry or a system
    /// the panel method cannot take, a file, a GPU).
    pub fn is_internal(&self) -> bool {
        matches!(self, Error::Internal(_) | Error::NonFinite { .. })
    }
}
