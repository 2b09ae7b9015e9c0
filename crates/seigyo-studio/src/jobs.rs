//! The compute pool: every computation (an evaluation, "calculation optimize", a save's evaluation, a
//! comparison, an export) runs on a blocking thread with a cancellation token of the core
//! ([`seigyo::cancel::Cancel`]) that its long loops check, at most one per worker at a time. A
//! computation is cancelled — its worker freed within one outer iteration of the core — when its
//! deadline passes, when a newer request of the same kind comes from the same tab (`X-Seigyo-Tab`), when
//! the tab asks for it (`POST /api/cancel`, the Cancel button), when its client goes away, and when the
//! server stops. Storage, listing and the health check never wait here: they run beside the pool.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU8, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use seigyo::cancel::Cancel;
use tokio::sync::{Notify, Semaphore};

/// What a computation is for: a newer request from the same tab replaces an older one of the same kind
/// ([`Kind::Design`]: the design screen's evaluations and "calculation optimize"); the others run to
/// their end unless cancelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `POST /api/evaluate`, `POST /api/optimize`.
    Design,
    /// A save's evaluation (the list's key figures).
    Save,
    /// `POST /api/compare`.
    Compare,
    /// An export (a report, runtime code).
    Export,
}

/// Why a computation was stopped before its answer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Stopped {
    /// A newer request of the same kind from the same tab.
    Superseded,
    /// The tab asked for it (the Cancel button).
    Cancelled,
    /// The deadline passed.
    Deadline,
    /// No worker became free before the deadline.
    Busy,
    /// The server is stopping.
    Shutdown,
    /// The computation panicked (a bug: its message).
    Failed(String),
}

const NONE: u8 = 0;

impl Stopped {
    fn code(&self) -> u8 {
        match self {
            Stopped::Superseded => 1,
            Stopped::Cancelled => 2,
            Stopped::Deadline => 3,
            Stopped::Busy => 4,
            Stopped::Shutdown => 5,
            Stopped::Failed(_) => 6,
        }
    }
    fn of(code: u8) -> Option<Stopped> {
        Some(match code {
            1 => Stopped::Superseded,
            2 => Stopped::Cancelled,
            3 => Stopped::Deadline,
            4 => Stopped::Busy,
            5 => Stopped::Shutdown,
            _ => return None,
        })
    }
}

/// One computation's handle: its token, why it was stopped, and the waker of its request.
struct Job {
    tab: Option<String>,
    kind: Kind,
    cancel: Cancel,
    why: Arc<AtomicU8>,
    wake: Arc<Notify>,
}

impl Job {
    fn stop(&self, why: Stopped) {
        // the first reason stays
        let _ = self
            .why
            .compare_exchange(NONE, why.code(), Ordering::SeqCst, Ordering::SeqCst);
        self.cancel.cancel();
        self.wake.notify_one();
    }
}

/// The pool and the computations it runs.
pub struct Jobs {
    permits: Arc<Semaphore>,
    workers: usize,
    /// Computations on a worker now (from their start to their return: a cancelled one counts until its
    /// worker is free).
    running: Arc<AtomicUsize>,
    /// Requests waiting for a worker.
    queued: AtomicUsize,
    /// Computations started, and stopped before their answer, since the server started.
    started: AtomicU64,
    stopped: AtomicU64,
    next: AtomicU64,
    table: Mutex<HashMap<u64, Job>>,
}

/// How long a computation may run past its deadline without checking its token before its request is
/// answered anyway (the core checks at every outer iteration; this is a backstop).
const GRACE: Duration = Duration::from_secs(2);

/// The pool's counters (`GET /api/health`).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Counts {
    /// Computations on a worker now.
    pub running: usize,
    /// Requests waiting for a worker.
    pub queued: usize,
    /// The pool's size.
    pub workers: usize,
    /// Computations started since the server started.
    pub started: u64,
    /// Of those, stopped before their answer (deadline, superseded, cancelled, client gone).
    pub stopped: u64,
}

/// Decrements a counter when dropped (also on a panic).
struct Counted(Arc<AtomicUsize>);

impl Drop for Counted {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

impl Jobs {
    /// A pool of `workers` threads at a time.
    pub fn new(workers: usize) -> Jobs {
        Jobs {
            permits: Arc::new(Semaphore::new(workers)),
            workers,
            running: Arc::new(AtomicUsize::new(0)),
            queued: AtomicUsize::new(0),
            started: AtomicU64::new(0),
            stopped: AtomicU64::new(0),
            next: AtomicU64::new(1),
            table: Mutex::new(HashMap::new()),
        }
    }

    fn table(&self) -> std::sync::MutexGuard<'_, HashMap<u64, Job>> {
        self.table.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The counters.
    pub fn counts(&self) -> Counts {
        Counts {
            running: self.running.load(Ordering::SeqCst),
            queued: self.queued.load(Ordering::SeqCst),
            workers: self.workers,
            started: self.started.load(Ordering::SeqCst),
            stopped: self.stopped.load(Ordering::SeqCst),
        }
    }

    /// Cancels every computation of `tab` (the Cancel button); returns how many.
    pub fn cancel_tab(&self, tab: &str) -> usize {
        let t = self.table();
        let mut n = 0;
        for j in t.values().filter(|j| j.tab.as_deref() == Some(tab)) {
            j.stop(Stopped::Cancelled);
            n += 1;
        }
        n
    }

    /// Cancels every computation (the server stops).
    pub fn cancel_all(&self) {
        for j in self.table().values() {
            j.stop(Stopped::Shutdown);
        }
    }

    /// Runs `f` on the pool under a token with the deadline `deadline` from now; `tab` and `kind` say
    /// which older computation it replaces. Returns `f`'s value, or why it was stopped (a computation
    /// cancelled while it ran never returns its value, whatever it was).
    pub async fn run<T: Send + 'static>(
        self: &Arc<Self>,
        tab: Option<&str>,
        kind: Kind,
        deadline: Duration,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> Result<T, Stopped> {
        let due = Instant::now() + deadline;
        let cancel = Cancel::with_deadline(due);
        let why = Arc::new(AtomicU8::new(NONE));
        let wake = Arc::new(Notify::new());
        let id = self.next.fetch_add(1, Ordering::SeqCst);
        {
            let mut t = self.table();
            if let (Some(tab), Kind::Design) = (tab, kind) {
                for j in t
                    .values()
                    .filter(|j| j.kind == kind && j.tab.as_deref() == Some(tab))
                {
                    j.stop(Stopped::Superseded);
                }
            }
            t.insert(
                id,
                Job {
                    tab: tab.map(str::to_string),
                    kind,
                    cancel: cancel.clone(),
                    why: why.clone(),
                    wake: wake.clone(),
                },
            );
        }
        // the request's end, however it ends (an answer, or its client gone: the future dropped): out of the
        // table, and its computation cancelled if it still runs
        struct Leave<'a> {
            jobs: &'a Jobs,
            id: u64,
            cancel: Cancel,
        }
        impl Drop for Leave<'_> {
            fn drop(&mut self) {
                self.cancel.cancel();
                self.jobs.table().remove(&self.id);
            }
        }
        let _leave = Leave {
            jobs: self,
            id,
            cancel: cancel.clone(),
        };
        let stopped = |why: &AtomicU8| Stopped::of(why.load(Ordering::SeqCst));
        let deadline_sleep = tokio::time::sleep_until(due.into());
        tokio::pin!(deadline_sleep);
        // a worker
        let permit = {
            // counted while waiting, however the wait ends
            struct Waiting<'a>(&'a AtomicUsize);
            impl Drop for Waiting<'_> {
                fn drop(&mut self) {
                    self.0.fetch_sub(1, Ordering::SeqCst);
                }
            }
            self.queued.fetch_add(1, Ordering::SeqCst);
            let _waiting = Waiting(&self.queued);
            tokio::select! {
                p = self.permits.clone().acquire_owned() => p.map_err(|_| Stopped::Shutdown),
                _ = wake.notified() => Err(stopped(&why).unwrap_or(Stopped::Cancelled)),
                _ = &mut deadline_sleep => Err(Stopped::Busy),
            }
        };
        let permit = match permit {
            Ok(p) => p,
            Err(e) => {
                self.stopped.fetch_add(1, Ordering::SeqCst);
                return Err(e);
            }
        };
        self.started.fetch_add(1, Ordering::SeqCst);
        let running = self.running.clone();
        running.fetch_add(1, Ordering::SeqCst);
        let token = cancel.clone();
        let task = tokio::task::spawn_blocking(move || {
            let _busy = Counted(running);
            let _permit = permit;
            if token.is_cancelled() {
                return None;
            }
            let v = token.scope(f);
            // a computation cancelled while it ran: its value may be partial
            (!token.is_cancelled()).then_some(v)
        });
        let backstop = tokio::time::sleep_until((due + GRACE).into());
        tokio::pin!(backstop);
        let out = tokio::select! {
            r = task => match r {
                Ok(Some(v)) => Ok(v),
                Ok(None) => Err(stopped(&why).unwrap_or(Stopped::Deadline)),
                Err(e) => Err(Stopped::Failed(e.to_string())),
            },
            _ = wake.notified() => Err(stopped(&why).unwrap_or(Stopped::Cancelled)),
            _ = &mut backstop => Err(Stopped::Deadline),
        };
        if out.is_err() {
            self.stopped.fetch_add(1, Ordering::SeqCst);
        }
        out
    }
}
