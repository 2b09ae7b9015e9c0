//! The error type of the core library.

use thiserror::Error;

/// Everything the core can refuse, with a message that names the problem.
///
/// `Input` errors are the user's (a malformed expression, a meaningless model); `Computation` errors are
/// the algorithm's (a solver that did not converge, an ill-posed request for this model).
///
/// ```
/// use seigyo::{Error, Poly, Tf};
/// let e = Tf::rational(Poly::constant(1.0), Poly::zero()).unwrap_err(); // the user's zero denominator
/// assert!(e.is_input_error() && e.kind() == "invalid_input");
/// let e = "1/(s-s)".parse::<Tf>().unwrap_err(); // the same in an expression: with its column
/// assert!(matches!(e, Error::Parse { .. }) && e.is_input_error());
/// let e = seigyo::freq::margins(&"s^2/(s+1)".parse()?).unwrap_err(); // improper: no margins
/// assert!(matches!(e, Error::Unsupported(_)) && !e.is_input_error());
/// # Ok::<(), seigyo::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A malformed expression, with the 1-based column where the problem was found.
    #[error("{message} at column {column} in \"{input}\"")]
    Parse {
        /// What was expected or what is wrong.
        message: String,
        /// 1-based character column.
        column: usize,
        /// The whole input, for the message.
        input: String,
    },
    /// Input that parses but does not describe a valid object (non-causal, zero denominator, non-finite, ...).
    #[error("{0}")]
    InvalidInput(String),
    /// A computation that cannot be done for this input (improper loop for a margin, not coprime, ...).
    #[error("{0}")]
    Unsupported(String),
    /// A numerical method that failed (no convergence, singular system).
    #[error("{0}")]
    Numerical(String),
    /// The computation was stopped by its cancellation token ([`crate::cancel::Cancel`]): cancelled, or past
    /// its deadline. No result is returned for it.
    #[error("{0}")]
    Cancelled(crate::cancel::CancelReason),
}

impl Error {
    /// True for errors caused by the user's input (CLI exit code 2), false for computations (exit code 1,
    /// also for a cancelled one).
    pub fn is_input_error(&self) -> bool {
        matches!(self, Error::Parse { .. } | Error::InvalidInput(_))
    }

    /// True for [`Error::Cancelled`]: a computation that treats a failure as "try something else" passes
    /// this one on (nothing else is to be computed).
    pub fn is_cancelled(&self) -> bool {
        matches!(self, Error::Cancelled(_))
    }

    /// The same error with `what` in front of its message (`design 'PI': ...`), its kind kept.
    pub fn context(self, what: &str) -> Error {
        match self {
            Error::Parse {
                message,
                column,
                input,
            } => Error::Parse {
                message: format!("{what}: {message}"),
                column,
                input,
            },
            Error::InvalidInput(m) => Error::InvalidInput(format!("{what}: {m}")),
            Error::Unsupported(m) => Error::Unsupported(format!("{what}: {m}")),
            Error::Numerical(m) => Error::Numerical(format!("{what}: {m}")),
            // a stop is the same stop wherever it happened
            Error::Cancelled(r) => Error::Cancelled(r),
        }
    }

    /// A short machine-readable kind, used in JSON error objects.
    pub fn kind(&self) -> &'static str {
        match self {
            Error::Parse { .. } => "parse",
            Error::InvalidInput(_) => "invalid_input",
            Error::Unsupported(_) => "unsupported",
            Error::Numerical(_) => "numerical",
            Error::Cancelled(_) => "cancelled",
        }
    }
}

/// Result alias of the core.
pub type Result<T> = core::result::Result<T, Error>;
