//! Cancellation of long computations: a token ([`Cancel`]) that the core's long loops check — the
//! optimisers' evaluations, the sweeps' values, the root searches' attempts and candidates, the
//! simulations' and the argument integrations' steps — so that a front end can stop a computation it no
//! longer needs (a deadline passed, a newer request, a Cancel button) and free the thread it runs on.
//!
//! The core does no I/O and has no async: the token is a shared flag with an optional deadline. A
//! computation is given one explicitly — [`crate::design::Context::cancel`], [`crate::pid::Problem::cancel`],
//! [`crate::time::StepRequest::cancel`], or [`Cancel::run`] around any call — and the loops underneath
//! check it through [`check`], which reads the tokens of the calls the current thread is inside (so that the
//! token reaches every loop without a parameter on every function in between). A token that is never
//! cancelled ([`Cancel::never`], the default of every options struct) costs nothing: there is nothing to
//! check.
//!
//! Once cancelled, a token stays cancelled, and an entry point that was given it returns
//! [`Error::Cancelled`] — never a result computed partly, even where a loop underneath treats a failed
//! evaluation as "try another point". The checks are made once per outer iteration (an objective
//! evaluation, a root candidate, 1024 simulation steps, 4096 argument-integration steps), so they cost
//! nothing measurable, and a cancelled computation stops within one such iteration.
//!
//! ```
//! use std::time::{Duration, Instant};
//! use seigyo::cancel::{Cancel, CancelReason};
//! use seigyo::Error;
//!
//! // a computation that checks its token: here a loop that would run for a minute
//! let long = || -> seigyo::Result<u64> {
//!     let t0 = Instant::now();
//!     let mut n = 0;
//!     while t0.elapsed() < Duration::from_secs(60) {
//!         seigyo::cancel::check()?;
//!         n += 1;
//!     }
//!     Ok(n)
//! };
//! let t0 = Instant::now();
//! let r = Cancel::after(Duration::from_millis(20)).run(long);
//! assert_eq!(r, Err(Error::Cancelled(CancelReason::Deadline)));
//! assert!(t0.elapsed() < Duration::from_secs(5));
//!
//! // cancelled from elsewhere (another thread holds a clone)
//! let c = Cancel::new();
//! let c2 = c.clone();
//! let stopper = std::thread::spawn(move || {
//!     std::thread::sleep(Duration::from_millis(20));
//!     c2.cancel();
//! });
//! assert_eq!(c.run(long), Err(Error::Cancelled(CancelReason::Requested)));
//! stopper.join().unwrap();
//!
//! // never cancelled: the computation's own result
//! assert_eq!(Cancel::never().run(|| Ok(1)), Ok(1));
//! ```

use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use crate::error::{Error, Result};

/// Why a computation was stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CancelReason {
    /// [`Cancel::cancel`] was called (a front end no longer needs the answer).
    Requested,
    /// The token's deadline passed.
    Deadline,
}

impl core::fmt::Display for CancelReason {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            CancelReason::Requested => "the computation was cancelled",
            CancelReason::Deadline => "the computation ran past its time limit and was stopped",
        })
    }
}

#[derive(Debug)]
struct Inner {
    flag: AtomicBool,
    deadline: Option<Instant>,
    /// Checks made so far.
    checks: AtomicU64,
    /// Cancelled at this check (a deterministic stop for tests: [`Cancel::after_checks`]).
    at_check: Option<u64>,
}

impl Inner {
    fn reason(&self) -> Option<CancelReason> {
        if self.flag.load(Ordering::Relaxed) {
            return Some(CancelReason::Requested);
        }
        match self.deadline {
            Some(d) if Instant::now() >= d => Some(CancelReason::Deadline),
            _ => None,
        }
    }

    fn check(&self) -> Result<()> {
        let n = self.checks.fetch_add(1, Ordering::Relaxed) + 1;
        if self.at_check.is_some_and(|k| n >= k) {
            self.flag.store(true, Ordering::Relaxed);
        }
        match self.reason() {
            Some(r) => Err(Error::Cancelled(r)),
            None => Ok(()),
        }
    }
}

/// A cancellation token: cloneable (every clone is the same token), cancelled by [`Cancel::cancel`] from
/// any thread or by its deadline. `Cancel::default()` is [`Cancel::never`].
#[derive(Clone, Debug, Default)]
pub struct Cancel {
    inner: Option<Arc<Inner>>,
}

impl Cancel {
    /// A token that is never cancelled (the default of every options struct; checking it costs nothing).
    pub const fn never() -> Cancel {
        Cancel { inner: None }
    }

    fn make(deadline: Option<Instant>, at_check: Option<u64>) -> Cancel {
        Cancel {
            inner: Some(Arc::new(Inner {
                flag: AtomicBool::new(false),
                deadline,
                checks: AtomicU64::new(0),
                at_check,
            })),
        }
    }

    /// A token cancelled only by [`Cancel::cancel`].
    pub fn new() -> Cancel {
        Cancel::make(None, None)
    }

    /// A token cancelled at `deadline` (or earlier by [`Cancel::cancel`]).
    pub fn with_deadline(deadline: Instant) -> Cancel {
        Cancel::make(Some(deadline), None)
    }

    /// A token cancelled `limit` from now (or earlier by [`Cancel::cancel`]).
    pub fn after(limit: Duration) -> Cancel {
        match Instant::now().checked_add(limit) {
            Some(d) => Cancel::with_deadline(d),
            None => Cancel::new(),
        }
    }

    /// A token that cancels itself at its `n`-th check (`n >= 1`): where a computation stops, without
    /// timing (tests).
    pub fn after_checks(n: u64) -> Cancel {
        Cancel::make(None, Some(n.max(1)))
    }

    /// Cancels the token (every clone of it): computations checking it stop at their next check.
    pub fn cancel(&self) {
        if let Some(i) = &self.inner {
            i.flag.store(true, Ordering::Relaxed);
        }
    }

    /// True for [`Cancel::never`].
    pub fn is_never(&self) -> bool {
        self.inner.is_none()
    }

    /// Why the token is cancelled, if it is (does not count as a check).
    pub fn reason(&self) -> Option<CancelReason> {
        self.inner.as_ref().and_then(|i| i.reason())
    }

    /// True once cancelled (by [`Cancel::cancel`] or the deadline).
    pub fn is_cancelled(&self) -> bool {
        self.reason().is_some()
    }

    /// The deadline, if the token has one.
    pub fn deadline(&self) -> Option<Instant> {
        self.inner.as_ref().and_then(|i| i.deadline)
    }

    /// `Err(Error::Cancelled(reason))` once the token is cancelled.
    pub fn check(&self) -> Result<()> {
        match &self.inner {
            Some(i) => i.check(),
            None => Ok(()),
        }
    }

    /// How many checks were made of this token (by [`Cancel::check`] and by the loops of the computations
    /// run under it): a measure of the work done, for tests.
    pub fn checks(&self) -> u64 {
        self.inner
            .as_ref()
            .map_or(0, |i| i.checks.load(Ordering::Relaxed))
    }

    /// Runs `f` with this token checked by every [`check`] on this thread (in addition to the tokens of the
    /// calls it is inside). Returns `f`'s value as it is; see [`Cancel::run`] for a result that is never a
    /// cancelled computation's.
    pub fn scope<R>(&self, f: impl FnOnce() -> R) -> R {
        let Some(inner) = &self.inner else {
            return f();
        };
        // already checked by an enclosing call (a design's token handed to its optimiser): once is enough
        if ACTIVE.with(|a| a.borrow().iter().any(|x| Arc::ptr_eq(x, inner))) {
            return f();
        }
        struct Pop;
        impl Drop for Pop {
            fn drop(&mut self) {
                ACTIVE.with(|a| {
                    a.borrow_mut().pop();
                });
            }
        }
        ACTIVE.with(|a| a.borrow_mut().push(inner.clone()));
        let _pop = Pop;
        f()
    }

    /// Runs `f` under this token ([`Cancel::scope`]) and returns [`Error::Cancelled`] if the token was
    /// cancelled by the time it returns, whatever `f` returned (a loop that treats a failed evaluation as
    /// "try another point" may have gone on with less): the result of a cancelled computation is never
    /// returned. Fails at once, without calling `f`, when the token is already cancelled.
    pub fn run<T>(&self, f: impl FnOnce() -> Result<T>) -> Result<T> {
        let Some(inner) = &self.inner else {
            return f();
        };
        // inside a call under the same token: that call checks before and after
        if ACTIVE.with(|a| a.borrow().iter().any(|x| Arc::ptr_eq(x, inner))) {
            return f();
        }
        self.check()?;
        let r = self.scope(f);
        match self.reason() {
            Some(reason) => Err(Error::Cancelled(reason)),
            None => r,
        }
    }
}

/// The token that is never cancelled, for options that hold a reference ([`crate::design::Context`]).
pub static NEVER: Cancel = Cancel::never();

thread_local! {
    /// The tokens of the calls the current thread is inside ([`Cancel::scope`]), outermost first.
    static ACTIVE: RefCell<Vec<Arc<Inner>>> = const { RefCell::new(Vec::new()) };
}

/// `Err(Error::Cancelled(..))` if any token the current thread runs under ([`Cancel::scope`]) is
/// cancelled. The core's long loops call it once per outer iteration; without a token it is one
/// thread-local read.
pub fn check() -> Result<()> {
    ACTIVE.with(|a| {
        let a = a.borrow();
        for i in a.iter() {
            i.check()?;
        }
        Ok(())
    })
}

/// True if any token the current thread runs under is cancelled (does not count as a check).
pub fn cancelled() -> bool {
    ACTIVE.with(|a| a.borrow().iter().any(|i| i.reason().is_some()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn never_cancelled_costs_nothing_and_checks_nothing() {
        let c = Cancel::never();
        assert!(c.is_never() && !c.is_cancelled());
        c.cancel();
        assert!(c.check().is_ok() && c.checks() == 0);
        assert_eq!(c.scope(check), Ok(()));
        assert!(check().is_ok() && !cancelled());
    }

    #[test]
    fn clones_share_the_flag_and_scopes_nest() {
        let outer = Cancel::new();
        let inner = Cancel::new();
        let r = outer.scope(|| {
            inner.scope(|| {
                assert!(check().is_ok());
                outer.clone().cancel();
                // the outer token stops the inner computation too
                check()
            })
        });
        assert_eq!(r, Err(Error::Cancelled(CancelReason::Requested)));
        assert!(!inner.is_cancelled());
        // out of both scopes: nothing to check
        assert!(check().is_ok());
        // a never-cancelled scope inside a cancelled one does not hide it
        let r = outer.scope(|| Cancel::never().scope(check));
        assert!(r.is_err());
    }

    #[test]
    fn deadline_and_counted_checks() {
        let c = Cancel::with_deadline(Instant::now());
        assert_eq!(c.check(), Err(Error::Cancelled(CancelReason::Deadline)));
        assert_eq!(c.reason(), Some(CancelReason::Deadline));
        let c = Cancel::after_checks(3);
        assert!(c.check().is_ok() && c.check().is_ok());
        assert_eq!(c.check(), Err(Error::Cancelled(CancelReason::Requested)));
        assert_eq!(c.checks(), 3);
        // already cancelled: run does not call f
        let mut called = false;
        let r: Result<()> = c.run(|| {
            called = true;
            Ok(())
        });
        assert!(r.is_err() && !called);
        // cancelled while f runs, f's Ok is not returned
        let c = Cancel::new();
        let r = c.run(|| {
            c.cancel();
            Ok(5)
        });
        assert_eq!(r, Err(Error::Cancelled(CancelReason::Requested)));
        assert!(Cancel::after(Duration::from_secs(3600)).check().is_ok());
        assert!(Cancel::after(Duration::MAX).check().is_ok());
    }

    #[test]
    fn a_panic_inside_a_scope_leaves_no_token_behind() {
        let c = Cancel::new();
        c.cancel();
        let r = std::panic::catch_unwind(|| c.scope(|| panic!("boom")));
        assert!(r.is_err());
        assert!(check().is_ok());
    }
}
