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
    /// The items in query order, before they are placed by heat.
    unsorted: Vec<T>,
    /// Per heat: the largest box number, and how many entries are placed.
    highest: Vec<usize>,
    filled: Vec<usize>,
}

impl<T> Default for ByHeat<T> {
    fn default() -> Self {
        Self {
            entries: Vec::new(),
            ranges: Vec::new(),
            unsorted: Vec::new(),
            highest: Vec::new(),
            filled: Vec::new(),
        }
    }
}

impl<T: Copy> ByHeat<T> {
    /// Refills from `items`, whose `(heat, box)` is `key` (unique per runner).
    ///
    /// The query order changes whenever runners change archetype (a runner
    /// leaving its box gains a marker), so the items come in no useful
    /// order. They are placed in one counting pass: a heat whose boxes are
    /// `1..=n` (every heat, unless a user removed a runner) puts box `b` at
    /// its slot `b − 1`; any other heat is sorted by box.
    pub fn rebuild(&mut self, items: impl Iterator<Item = T>, key: impl Fn(&T) -> (usize, usize)) {
        self.unsorted.clear();
        self.unsorted.extend(items);
        // Per heat: how many runners, and the largest box number.
        self.ranges.clear();
        self.highest.clear();
        for e in &self.unsorted {
            let (heat, number) = key(e);
            if self.ranges.len() <= heat {
                self.ranges.resize(heat + 1, 0..0);
                self.highest.resize(heat + 1, 0);
            }
            self.ranges[heat].end += 1;
            self.highest[heat] = self.highest[heat].max(number);
        }
        let mut start = 0;
        for r in &mut self.ranges {
            let count = r.end;
            *r = start..start + count;
            start += count;
        }
        self.entries.clear();
        self.entries.extend_from_slice(&self.unsorted);
        self.filled.clear();
        self.filled.resize(self.ranges.len(), 0);
        for e in &self.unsorted {
            let (heat, number) = key(e);
            let r = &self.ranges[heat];
            let slot = if self.highest[heat] == r.len() {
                r.start + number - 1
            } else {
                r.start + self.filled[heat]
            };
            self.filled[heat] += 1;
            self.entries[slot] = *e;
        }
        for (r, &highest) in self.ranges.iter().zip(&self.highest) {
            if highest != r.len() {
                self.entries[r.clone()].sort_unstable_by_key(|e| key(e).1);
            }
        }
    }
}

impl<T> ByHeat<T> {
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
        // Boxes 1..=n placed directly, a gap sorted.
        f.rebuild([(0, 3), (0, 1), (0, 2), (1, 7), (1, 2)].into_iter(), |&e| e);
        assert_eq!(f.heat(0), &[(0, 1), (0, 2), (0, 3)]);
        assert_eq!(f.heat(1), &[(1, 2), (1, 7)]);
        f.rebuild([(1, 1)].into_iter(), |&e| e);
        assert!(f.heat(0).is_empty() && f.heat(1) == [(1, 1)]);
        let mut slots = vec![1.0];
        *heat_slot(&mut slots, 3, -1.0) = 7.0;
        assert_eq!(slots, [1.0, -1.0, -1.0, 7.0]);
    }
}
