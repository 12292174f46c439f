//! Rust work without the GIL that Ctrl-C can stop.
//!
//! The work runs on a scoped worker thread with a [`Control`] whose cancellation flag this
//! module owns. The calling thread waits for it without the GIL, and every
//! [`CHECK_EVERY`] takes the GIL for a moment to run Python's signal handlers
//! (`PyErr_CheckSignals`): when one raises (`KeyboardInterrupt` for SIGINT), the flag is set,
//! the libraries' loops stop at their next check, and the exception is raised once the worker
//! has returned. Other Python threads run meanwhile, so threads can run coati in parallel.

use coati_model::Control;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::Duration;

/// How often the waiting thread looks for a signal.
const CHECK_EVERY: Duration = Duration::from_millis(100);

/// The worker's result, once there is one.
struct Slot<T> {
    result: Mutex<Option<T>>,
    ready: Condvar,
}

impl<T> Slot<T> {
    fn lock(&self) -> MutexGuard<'_, Option<T>> {
        // Nothing runs while the lock is held that could panic: a poisoned lock is still whole.
        self.result.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Waits up to [`CHECK_EVERY`] for the result; whether it is there.
    fn wait(&self) -> bool {
        let guard = self.lock();
        let (guard, _) =
            self.ready.wait_timeout_while(guard, CHECK_EVERY, |r| r.is_none()).unwrap_or_else(|e| e.into_inner());
        guard.is_some()
    }
}

/// Runs `work` on a worker thread and returns its result; a Python exception raised by a
/// signal handler meanwhile (`KeyboardInterrupt`) cancels it and is returned instead.
pub fn run<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&Control) -> T + Send,
{
    let cancel = AtomicBool::new(false);
    let slot = Slot { result: Mutex::new(None), ready: Condvar::new() };
    std::thread::scope(|scope| {
        let (cancel, slot) = (&cancel, &slot);
        let worker = scope.spawn(move || {
            let control = Control::NONE.with_cancel(cancel);
            let result = work(&control);
            *slot.lock() = Some(result);
            slot.ready.notify_all();
        });
        loop {
            if py.detach(|| slot.wait()) {
                let _ = py.detach(|| worker.join());
                return Ok(slot.lock().take().expect("the worker left its result"));
            }
            if worker.is_finished() && slot.lock().is_none() {
                // The worker panicked: a bug of coati's, said as such rather than a crash.
                let panic = py.detach(|| worker.join()).err();
                let what = panic
                    .as_ref()
                    .and_then(|p| {
                        p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    })
                    .unwrap_or_default();
                return Err(PyRuntimeError::new_err(format!("coati stopped on an internal error: {what}")));
            }
            if let Err(signal) = py.check_signals() {
                cancel.store(true, Ordering::SeqCst);
                let _ = py.detach(|| worker.join());
                return Err(signal);
            }
        }
    })
}
