//! The pattern vector (§7.3.2): a bounded store of the patterns that emerged, each with its
//! occurrence lag and whatever the action network learned for it; when full, a new pattern
//! overwrites the least recently used one, whose learned action is discarded.

use serde::{Deserialize, Serialize};

/// One stored pattern.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PatternSlot<T> {
    /// The pattern code (7.6).
    pub code: u64,
    /// The iteration at which it last emerged.
    pub last_seen: u64,
    /// How many times it emerged.
    pub count: u64,
    /// What the action network holds for it.
    pub data: T,
}

/// A bounded, least-recently-used store of patterns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PatternVector<T> {
    capacity: usize,
    slots: Vec<PatternSlot<T>>,
    /// Insertions so far (Pnew counts these).
    pub insertions: u64,
}

impl<T> PatternVector<T> {
    /// An empty store of `capacity` ≥ 1 patterns (the chapter gives no capacity; the SPARK
    /// controller's default is 64).
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity: capacity.max(1),
            slots: Vec::new(),
            insertions: 0,
        }
    }

    /// The capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The stored patterns.
    pub fn slots(&self) -> &[PatternSlot<T>] {
        &self.slots
    }

    /// Mutable access to a slot.
    pub fn slot_mut(&mut self, index: usize) -> &mut PatternSlot<T> {
        &mut self.slots[index]
    }

    /// Where `code` is stored, if it is.
    pub fn find(&self, code: u64) -> Option<usize> {
        self.slots.iter().position(|s| s.code == code)
    }

    /// Occurrence lag of slot `index` at iteration `now`: iterations since it last emerged.
    pub fn lag(&self, index: usize, now: u64) -> u64 {
        now.saturating_sub(self.slots[index].last_seen)
    }

    /// Record that `code` emerged at iteration `now`. Returns its slot and whether it was new;
    /// a new code gets `init()` as its data, overwriting the least recently used slot when full.
    pub fn observe(&mut self, code: u64, now: u64, init: impl FnOnce() -> T) -> (usize, bool) {
        if let Some(i) = self.find(code) {
            let s = &mut self.slots[i];
            s.last_seen = now;
            s.count += 1;
            return (i, false);
        }
        self.insertions += 1;
        let slot = PatternSlot {
            code,
            last_seen: now,
            count: 1,
            data: init(),
        };
        if self.slots.len() < self.capacity {
            self.slots.push(slot);
            return (self.slots.len() - 1, true);
        }
        // Highest lag = smallest last_seen; ties go to the lowest index.
        let lru = self
            .slots
            .iter()
            .enumerate()
            .min_by_key(|(_, s)| s.last_seen)
            .map(|(i, _)| i)
            .unwrap_or(0);
        self.slots[lru] = slot;
        (lru, true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_codes_are_counted_and_known_ones_refreshed() {
        let mut pv = PatternVector::new(4);
        assert_eq!(pv.observe(255, 0, || "a"), (0, true));
        assert_eq!(pv.observe(255, 3, || "x"), (0, false));
        assert_eq!(pv.slots()[0].data, "a");
        assert_eq!(pv.slots()[0].count, 2);
        assert_eq!(pv.lag(0, 10), 7);
        assert_eq!(pv.insertions, 1);
    }

    #[test]
    fn lru_eviction_discards_the_stalest_and_its_action() {
        let mut pv = PatternVector::new(3);
        pv.observe(1, 0, || 10);
        pv.observe(2, 1, || 20);
        pv.observe(3, 2, || 30);
        pv.observe(1, 3, || 0); // 1 refreshed: 2 is now the stalest
        let (i, new) = pv.observe(4, 4, || 40);
        assert!(new);
        assert_eq!(pv.slots()[i].data, 40);
        assert!(pv.find(2).is_none());
        assert_eq!(pv.slots().len(), 3);
        // Re-emerging 2 is new again, with a fresh action.
        let (j, new) = pv.observe(2, 5, || 21);
        assert!(new);
        assert_eq!(pv.slots()[j].data, 21);
        assert!(pv.find(3).is_none());
        assert_eq!(pv.insertions, 5);
    }
}
