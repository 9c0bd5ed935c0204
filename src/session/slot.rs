//! A value a call takes out and puts back: the browser entry keeps its session and renderer in
//! slots, so that a call a panic aborted (wasm does not unwind) leaves a visibly empty slot to
//! rebuild, instead of a `RefCell` borrowed for ever.

use std::cell::Cell;

/// A value taken out for the length of one call and put back after it.
pub struct Slot<T>(Cell<Option<Box<T>>>);

impl<T> Slot<T> {
    /// A slot holding `value`.
    pub fn new(value: T) -> Self {
        Slot(Cell::new(Some(Box::new(value))))
    }

    /// Take the value out (`None` while it is out).
    pub fn take(&self) -> Option<Box<T>> {
        self.0.take()
    }

    /// Put a value (back) in.
    pub fn put(&self, value: Box<T>) {
        self.0.set(Some(value));
    }

    /// Whether the value is out.
    pub fn is_empty(&self) -> bool {
        let v = self.0.take();
        let empty = v.is_none();
        self.0.set(v);
        empty
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slot_is_empty_while_taken_and_refills() {
        let s = Slot::new(3);
        let v = s.take().unwrap();
        assert!(s.is_empty() && s.take().is_none());
        s.put(v);
        assert!(!s.is_empty());
        // A call that never puts its value back (aborted) leaves the slot empty to rebuild.
        std::mem::forget(s.take());
        assert!(s.is_empty());
        s.put(Box::new(4));
        assert_eq!(*s.take().unwrap(), 4);
    }
}
