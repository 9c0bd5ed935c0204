//! Keeping a long-lived viewer usable after a panic. In the browser a panic aborts the call
//! where it is (wasm does not unwind): a `RefCell` borrowed by that call would stay borrowed and
//! every later call would fail. Instead a call takes the session out of a [`Slot`] and puts it
//! back when done; the panic hook records what failed ([`record_panic`]); and the next call
//! finds the slot empty and rebuilds the session from the last scene that worked
//! ([`GuardedSession::restore`]).

use super::Session;
use super::slot::Slot;
use crate::error::{Error, Result};
use crate::sim::Clock;
use crate::sim::scenario::Scenario;
use std::cell::RefCell;

thread_local! {
    /// What the call in progress does (for the panic message).
    static CALL: RefCell<String> = const { RefCell::new(String::new()) };
    /// The message of a panic that aborted a call, until the next call recovers from it.
    static PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Name the call in progress (`""` when none), for [`record_panic`].
pub fn set_call(what: &str) {
    CALL.with(|c| {
        if let Ok(mut c) = c.try_borrow_mut() {
            c.clear();
            c.push_str(what);
        }
    });
}

/// Record a panic (from the panic hook) with the call it aborted; the next call recovers.
pub fn record_panic(message: &str) {
    let call = CALL.with(|c| c.try_borrow().map(|c| c.clone()).unwrap_or_default());
    let message = if call.is_empty() {
        message.to_string()
    } else {
        format!("{call} failed: {message}")
    };
    PANIC.with(|p| {
        if let Ok(mut p) = p.try_borrow_mut() {
            *p = Some(message);
        }
    });
}

/// The recorded panic message, if a call panicked since the last time this was asked.
pub fn take_panic() -> Option<String> {
    PANIC.with(|p| p.try_borrow_mut().ok().and_then(|mut p| p.take()))
}

/// A session in a slot, with the last scene that worked.
pub struct GuardedSession {
    slot: Slot<Session>,
    last_good: RefCell<Option<Scenario>>,
    clock: Option<Clock>,
}

impl GuardedSession {
    /// Guard `session`, whose re-plans are timed by `clock`.
    pub fn new(session: Session, clock: Option<Clock>) -> Self {
        let scenario = session.current_scenario();
        GuardedSession {
            slot: Slot::new(session),
            last_good: RefCell::new(Some(scenario)),
            clock,
        }
    }

    /// Take the session for a call (`None` while another call has it, or after a call that
    /// never returned it).
    pub fn take(&self) -> Option<Box<Session>> {
        self.slot.take()
    }

    /// Put the session back after a call; with `remember`, its scene becomes the last that
    /// worked.
    pub fn put(&self, session: Box<Session>, remember: bool) {
        if remember && let Ok(mut last) = self.last_good.try_borrow_mut() {
            *last = Some(session.current_scenario());
        }
        self.slot.put(session);
    }

    /// If a call left the session taken (it panicked), start a new session on the last scene
    /// that worked. Returns whether it did.
    pub fn restore(&self) -> Result<bool> {
        if !self.slot.is_empty() {
            return Ok(false);
        }
        let scenario = self
            .last_good
            .try_borrow()
            .ok()
            .and_then(|s| s.clone())
            .ok_or_else(|| Error::InvalidArgument("no scene to restart from".into()))?;
        self.slot.put(Box::new(Session::new(scenario, self.clock)?));
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    #[test]
    fn a_call_that_never_returns_the_session_is_recovered_from_the_last_good_scene() {
        let g = GuardedSession::new(
            Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap(),
            None,
        );
        // A call that works: its edit is remembered.
        let mut s = g.take().unwrap();
        s.set_param("formation.distances[2][2]", "0.4").unwrap();
        g.put(s, true);
        assert!(!g.restore().unwrap(), "nothing to restore");
        // A call that dies half-way (as a panic in wasm does): the session is never put back.
        set_call("set_param(control.k_leader, 2)");
        std::mem::forget(g.take().unwrap());
        record_panic("boom");
        set_call("");
        assert!(
            g.take().is_none(),
            "the slot is empty, not borrowed for ever"
        );
        let message = take_panic().unwrap();
        assert_eq!(message, "set_param(control.k_leader, 2) failed: boom");
        assert!(take_panic().is_none());
        assert!(g.restore().unwrap());
        let s = g.take().unwrap();
        assert_eq!(s.sim.scenario().formation.distances[2].2, 0.4);
        assert_eq!(s.sim.scenario().control.k_leader, 1.0);
        g.put(s, false);
    }

    #[test]
    fn a_real_panic_inside_a_call_leaves_the_slot_to_restore() {
        let g = GuardedSession::new(
            Session::new(presets::preset("corridor").unwrap(), None).unwrap(),
            None,
        );
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let s = g.take();
            if s.is_some() {
                panic!("a bug in a call");
            }
        }));
        assert!(result.is_err());
        assert!(g.restore().unwrap());
        assert!(g.take().is_some());
    }
}
