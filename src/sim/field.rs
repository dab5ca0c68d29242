//! [`ByHeat`]: the runners of a world grouped by heat, each heat's in box
//! order, for the systems that look at a runner's rivals.
//!
//! Query order is not guaranteed, so a system that sums or pairs over the
//! field first sorts it by `(heat, box)`; the group of each heat is then
//! one contiguous slice, found without a search. [`heat_slot`] is the
//! per-heat list the lure and sense systems keep (a leader, a lure).

use std::ops::Range;

/// Per-runner entries sorted by `(heat, box)`, with each heat's range.
#[derive(Debug, Clone)]
pub struct ByHeat<T> {
    entries: Vec<T>,
    /// `ranges[h]`: the entries of heat `h` (empty for a heat without runners).
    ranges: Vec<Range<usize>>,
}

impl<T> Default for ByHeat<T> {
    fn default() -> Self {
        Self {
            entries: Vec::new(),
            ranges: Vec::new(),
        }
    }
}

impl<T> ByHeat<T> {
    /// Refills from `items`, whose `(heat, box)` is `key` (unique per runner).
    pub fn rebuild(&mut self, items: impl Iterator<Item = T>, key: impl Fn(&T) -> (usize, usize)) {
        self.entries.clear();
        self.entries.extend(items);
        self.entries.sort_unstable_by_key(&key);
        self.ranges.clear();
        for (i, e) in self.entries.iter().enumerate() {
            let heat = key(e).0;
            if self.ranges.len() <= heat {
                self.ranges.resize(heat + 1, i..i);
            }
            self.ranges[heat].end = i + 1;
        }
    }

    /// The entries of heat `heat`, in box order.
    pub fn heat(&self, heat: usize) -> &[T] {
        self.ranges.get(heat).map_or(&[], |r| &self.entries[r.clone()])
    }

    /// Every heat's entries, in heat order (heats without runners skipped).
    pub fn heats(&self) -> impl Iterator<Item = &[T]> {
        self.ranges
            .iter()
            .filter(|r| !r.is_empty())
            .map(|r| &self.entries[r.clone()])
    }
}

/// The slot of heat `heat` in a per-heat list, grown with `empty` as
/// needed (heats are small indices, so a list beats a map).
pub fn heat_slot<T: Clone>(list: &mut Vec<T>, heat: usize, empty: T) -> &mut T {
    if list.len() <= heat {
        list.resize(heat + 1, empty);
    }
    &mut list[heat]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_are_sorted_and_contiguous_whatever_the_input_order() {
        let mut f = ByHeat::default();
        // (heat, box), heat 1 without runners.
        let items = [(2, 3), (0, 2), (2, 1), (0, 1), (3, 5), (0, 3)];
        f.rebuild(items.into_iter(), |&e| e);
        assert_eq!(f.heat(0), &[(0, 1), (0, 2), (0, 3)]);
        assert!(f.heat(1).is_empty());
        assert_eq!(f.heat(2), &[(2, 1), (2, 3)]);
        assert_eq!(f.heat(3), &[(3, 5)]);
        assert!(f.heat(9).is_empty());
        assert_eq!(f.heats().count(), 3);
        f.rebuild([(1, 1)].into_iter(), |&e| e);
        assert!(f.heat(0).is_empty() && f.heat(1) == [(1, 1)]);
        let mut slots = vec![1.0];
        *heat_slot(&mut slots, 3, -1.0) = 7.0;
        assert_eq!(slots, [1.0, -1.0, -1.0, 7.0]);
    }
}
