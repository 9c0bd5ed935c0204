//! The one error type of the library: every failure says what went wrong and where.

use thiserror::Error;

/// Everything the panelnav library can refuse or fail at.
#[derive(Debug, Error)]
pub enum Error {
    /// A scenario file or string could not be read as a scenario; `path` is the JSON path.
    #[error("scenario: {path}: {message}")]
    Scenario {
        /// JSON path of the offending value, e.g. `obstacles[2].polygon[1]`.
        path: String,
        /// What is wrong with it.
        message: String,
    },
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
    /// A GPU adapter, device or surface could not be obtained or used.
    #[error("GPU: {0}")]
    Gpu(String),
    /// A command-line or API argument is out of range.
    #[error("{0}")]
    InvalidArgument(String),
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
}
