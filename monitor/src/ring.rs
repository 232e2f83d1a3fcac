//! The last `CAP` values, kept without allocation: what the monitors remember of recent
//! samples.

/// A ring of `CAP` slots, each holding a value or the fill value it was made (or cleared)
/// with. Clearing keeps the write position, so the slots' storage order, in which order-free
/// reductions such as sums run, does not depend on when the ring was cleared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Ring<T, const CAP: usize> {
    slots: [T; CAP],
    next: usize,
    len: usize,
    fill: T,
}

impl<T: Copy, const CAP: usize> Ring<T, CAP> {
    pub const fn new(fill: T) -> Self {
        Ring {
            slots: [fill; CAP],
            next: 0,
            len: 0,
            fill,
        }
    }

    /// Keeps `value`, forgetting the oldest once full.
    pub fn push(&mut self, value: T) {
        if CAP == 0 {
            return;
        }
        self.slots[self.next] = value;
        self.next = (self.next + 1) % CAP;
        self.len = (self.len + 1).min(CAP);
    }

    /// Forgets every value.
    pub fn clear(&mut self) {
        self.slots = [self.fill; CAP];
        self.len = 0;
    }

    /// Every slot in storage order, the fill value where nothing is kept.
    pub fn slots(&self) -> &[T; CAP] {
        &self.slots
    }

    /// The kept values from the newest back.
    pub fn newest_first(&self) -> impl Iterator<Item = &T> {
        (1..=self.len).map(move |k| &self.slots[(self.next + CAP - k) % CAP])
    }
}

#[cfg(test)]
mod tests {
    use super::Ring;

    #[test]
    fn keeps_the_last_values_newest_first() {
        let mut ring = Ring::<i32, 3>::new(0);
        assert_eq!(ring.newest_first().count(), 0);
        for v in 1..=4 {
            ring.push(v);
        }
        assert!(ring.newest_first().copied().eq([4, 3, 2]));
        assert_eq!(ring.slots(), &[4, 2, 3]);
        ring.clear();
        assert_eq!(ring.newest_first().count(), 0);
        assert_eq!(ring.slots(), &[0, 0, 0]);
        ring.push(5);
        assert_eq!(ring.slots(), &[0, 5, 0]);
    }
}
