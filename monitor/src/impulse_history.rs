//! The joints' external impulse over an interval that another monitor chose: the base
//! sensor's contact ([`crate::ContactImpulse`]) gives the interval, the joint observer's running
//! impulse ([`crate::JointStatus::impulse`]) what the drives saw of it.

use crate::ring::Ring;
use crate::JointStatus;

/// The last `CAP` samples' running joint impulse, kept without allocation. It must reach back
/// to a base contact's `integrated_from` when the impulse is asked for: ask as soon as the
/// contact's impulse is final (`ContactImpulse::cleared`, or `impulse_window` after its
/// start), and `CAP` must hold the window, the lead-in and the release (`release_samples`)
/// in samples; at 1 kHz with the default settings (0.2 s, 5, 50) that is 256, and 512 leaves
/// room.
#[derive(Clone, Debug)]
pub struct ImpulseHistory<const N: usize, const CAP: usize> {
    /// (time, when the observer started, running impulse).
    entries: Ring<(f64, f64, [f64; N]), CAP>,
}

impl<const N: usize, const CAP: usize> Default for ImpulseHistory<N, CAP> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const CAP: usize> ImpulseHistory<N, CAP> {
    pub const fn new() -> Self {
        ImpulseHistory {
            entries: Ring::new((0.0, 0.0, [0.0; N])),
        }
    }

    /// Records an accepted sample's status (samples in time order).
    pub fn push(&mut self, t: f64, status: &JointStatus<N>) {
        (self.entries).push((t, status.impulse_since, status.impulse));
    }

    /// Forgets every sample.
    pub fn clear(&mut self) {
        self.entries.clear();
    }

    /// The joints' external impulse over the samples from `start` to `end` (inclusive, each
    /// with the step before it, as a [`crate::ContactImpulse`] integrates them from its
    /// `integrated_from` to its `end`): the running impulse at the last sample at or before
    /// `end` less that at the last sample before `start`. `None` if no sample lies between
    /// them, the history does not reach back before `start`, or the observer started again in
    /// between (a reset, a gap).
    pub fn between(&self, start: f64, end: f64) -> Option<[f64; N]> {
        let &(t, since, last) = self.entries.newest_first().find(|e| e.0 <= end)?;
        let &(_, since_before, before) = self.entries.newest_first().find(|e| e.0 < start)?;
        if t < start || since != since_before {
            return None;
        }
        Some(core::array::from_fn(|i| last[i] - before[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(impulse: f64, since: f64) -> JointStatus<1> {
        JointStatus {
            residual: [0.0],
            threshold: [1.0],
            in_contact: false,
            event: None,
            impulse: [impulse],
            impulse_since: since,
        }
    }

    #[test]
    fn the_impulse_over_an_interval_is_the_difference_of_the_running_sums() {
        let mut history = ImpulseHistory::<1, 4>::new();
        assert_eq!(history.between(0.0, 1.0), None);
        // Running impulse 0, 1, 3, 6, 10 at t = 0..4: the steps give 1, 2, 3, 4.
        for (k, sum) in [0.0, 1.0, 3.0, 6.0, 10.0].into_iter().enumerate() {
            history.push(k as f64, &status(sum, 0.0));
        }
        // Samples 2 and 3: the steps ending at t = 2 and t = 3.
        assert_eq!(history.between(2.0, 3.0), Some([5.0]));
        assert_eq!(history.between(2.0, 3.5), Some([5.0]));
        assert_eq!(history.between(4.0, 4.0), Some([4.0]));
        // t = 0 fell out of the four kept: nothing before t = 1 is known.
        assert_eq!(history.between(1.0, 4.0), None);
        assert_eq!(history.between(1.5, 4.0), Some([9.0]));
        // No sample between them, or the wrong way round.
        assert_eq!(history.between(2.5, 2.9), None);
        assert_eq!(history.between(3.0, 2.0), None);
        // The observer started again at t = 5.
        history.push(5.0, &status(0.0, 5.0));
        history.push(6.0, &status(2.0, 5.0));
        assert_eq!(history.between(4.0, 6.0), None);
        assert_eq!(history.between(6.0, 6.0), Some([2.0]));
        history.clear();
        assert_eq!(history.between(6.0, 6.0), None);
    }
}
