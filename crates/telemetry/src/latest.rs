//! The hand-off from the control loop to a slower consumer: one slot holding the
//! newest value. The loop never waits: when the consumer happens to be copying
//! the slot out, the loop's value is dropped (drop-newest); otherwise it
//! replaces whatever the consumer has not taken yet (keep-latest). Nothing ever
//! queues, so a slow or absent consumer costs the loop one uncontended lock and
//! one copy into reused storage.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, TryLockError};

/// What became of an offered value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Offer {
    /// It is in the slot now.
    Stored,
    /// It replaced a value the consumer never took.
    Replaced,
    /// The consumer held the slot: the value was dropped.
    Busy,
}

struct Slot<T> {
    value: T,
    fresh: bool,
}

/// A one-value, never-blocking hand-off.
pub struct Latest<T> {
    slot: Mutex<Slot<T>>,
    busy: AtomicU64,
    replaced: AtomicU64,
}

impl<T: Clone> Latest<T> {
    /// A slot holding `initial`, marked as already taken.
    pub fn new(initial: T) -> Self {
        Self {
            slot: Mutex::new(Slot {
                value: initial,
                fresh: false,
            }),
            busy: AtomicU64::new(0),
            replaced: AtomicU64::new(0),
        }
    }

    fn guard(&self) -> Option<MutexGuard<'_, Slot<T>>> {
        match self.slot.try_lock() {
            Ok(g) => Some(g),
            // A consumer that panicked mid-copy left a whole value: still usable.
            Err(TryLockError::Poisoned(p)) => Some(p.into_inner()),
            Err(TryLockError::WouldBlock) => None,
        }
    }

    /// The producer's side: never waits. `clone_from` reuses the slot's storage,
    /// so a value with vectors costs no allocation once they have grown.
    pub fn offer(&self, value: &T) -> Offer {
        let Some(mut g) = self.guard() else {
            self.busy.fetch_add(1, Ordering::Relaxed);
            return Offer::Busy;
        };
        g.value.clone_from(value);
        if std::mem::replace(&mut g.fresh, true) {
            self.replaced.fetch_add(1, Ordering::Relaxed);
            Offer::Replaced
        } else {
            Offer::Stored
        }
    }

    /// The consumer's side: copies the newest value into `out` if there is one it
    /// has not taken; never waits for the producer (which never holds the slot
    /// for longer than a copy either).
    pub fn take(&self, out: &mut T) -> bool {
        let mut g = match self.slot.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        };
        if !g.fresh {
            return false;
        }
        g.fresh = false;
        out.clone_from(&g.value);
        true
    }

    /// Offers dropped because the consumer held the slot.
    pub fn busy_drops(&self) -> u64 {
        self.busy.load(Ordering::Relaxed)
    }

    /// Offers overwritten before the consumer took them.
    pub fn replaced(&self) -> u64 {
        self.replaced.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn keeps_only_the_newest_and_counts_the_rest() {
        let l = Latest::new(0u32);
        let mut out = 0;
        assert!(!l.take(&mut out), "nothing offered yet");
        assert_eq!(l.offer(&1), Offer::Stored);
        assert_eq!(l.offer(&2), Offer::Replaced);
        assert_eq!(l.offer(&3), Offer::Replaced);
        assert!(l.take(&mut out));
        assert_eq!(out, 3);
        assert!(!l.take(&mut out), "taken once");
        assert_eq!(l.replaced(), 2);
        assert_eq!(l.busy_drops(), 0);
    }

    #[test]
    fn a_held_slot_drops_the_offer_instead_of_waiting() {
        let l = Arc::new(Latest::new(vec![0u8; 4]));
        let g = l.slot.lock().unwrap();
        let producer = {
            let l = Arc::clone(&l);
            std::thread::spawn(move || l.offer(&vec![9; 4]))
        };
        // The producer returns while the consumer still holds the slot.
        assert_eq!(producer.join().unwrap(), Offer::Busy);
        drop(g);
        assert_eq!(l.busy_drops(), 1);
        let mut out = Vec::new();
        assert!(!l.take(&mut out), "the dropped value never arrives");
    }

    #[test]
    fn a_poisoned_slot_still_hands_values_over() {
        let l = Arc::new(Latest::new(1u32));
        let l2 = Arc::clone(&l);
        let _ = std::thread::spawn(move || {
            let _g = l2.slot.lock().unwrap();
            panic!("consumer dies holding the slot");
        })
        .join();
        assert_eq!(l.offer(&5), Offer::Stored);
        let mut out = 0;
        assert!(l.take(&mut out));
        assert_eq!(out, 5);
    }
}
