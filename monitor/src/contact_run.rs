//! A contact's run as the base monitors keep it, for localisation: the unfiltered wrench
//! integrated from a few samples before the run above threshold until the contact is quiet
//! again (at most a window after its onset), and the joint positions averaged with the force's
//! magnitude as weight, the pose at which to place the capsules ([`ContactImpulse`]).

use crate::input::all_finite;
use crate::ring::Ring;
use crate::{ContactImpulse, Wrench};
use dh_core::math::sqrt;

/// A contact's impulse starts this many samples before its run above threshold: the filter and
/// the threshold let the first milliseconds of a contact pass, and what they held is part of
/// the contact's impulse like the rest.
const LEAD_SAMPLES: usize = 5;

/// The current (or last) run above threshold and what it integrated.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContactRun<const N: usize> {
    /// First sample of the run above threshold, s.
    pub(crate) onset: f64,
    impulse: [f64; 6],
    impulse_until_loud: [f64; 6],
    /// The last samples' wrench times their time step, and their times (zero and infinite
    /// where no sample is held yet).
    recent: Ring<([f64; 6], f64), LEAD_SAMPLES>,
    /// The earliest sample in the run's integral, s.
    integrated_from: f64,
    pose_sum: [f64; N],
    weight_sum: f64,
    last_loud: f64,
    /// Whether the run raised a contact.
    has_contact: bool,
}

impl<const N: usize> ContactRun<N> {
    pub(crate) const fn new() -> Self {
        ContactRun {
            onset: 0.0,
            impulse: [0.0; 6],
            impulse_until_loud: [0.0; 6],
            recent: Ring::new(([0.0; 6], f64::INFINITY)),
            integrated_from: 0.0,
            pose_sum: [0.0; N],
            weight_sum: 0.0,
            last_loud: 0.0,
            has_contact: false,
        }
    }

    pub(crate) fn is_finite(&self) -> bool {
        all_finite(&self.impulse)
            && all_finite(&self.impulse_until_loud)
            && self.recent.slots().iter().all(|(r, _)| all_finite(r))
            && all_finite(&self.pose_sum)
            && self.weight_sum.is_finite()
    }

    /// Forgets the last contact and the samples before it (a reset, a gap).
    pub(crate) fn clear(&mut self) {
        self.has_contact = false;
        self.recent.clear();
    }

    /// A run above threshold starts at `t`, with the samples before it as its lead-in
    /// ([`accumulate`](Self::accumulate) adds this one).
    pub(crate) fn start(&mut self, t: f64) {
        self.onset = t;
        let mut lead = [0.0; 6];
        for (sample, _) in self.recent.slots() {
            for (l, x) in lead.iter_mut().zip(sample) {
                *l += x;
            }
        }
        self.impulse = lead;
        let times = self.recent.slots().iter().map(|(_, t)| *t);
        self.integrated_from = times.fold(self.onset, f64::min);
        self.impulse_until_loud = [0.0; 6];
        self.pose_sum = [0.0; N];
        self.weight_sum = 0.0;
        self.has_contact = false;
    }

    /// Adds a sample of a run (its wrench `sample`, held over `dt` up to `t`, at positions `q`)
    /// to its impulse and pose, up to `window` after the onset.
    pub(crate) fn accumulate(
        &mut self,
        window: f64,
        sample: &[f64; 6],
        (t, dt): (f64, f64),
        q: &[f64; N],
        quiet: bool,
    ) {
        if t - self.onset > window {
            return;
        }
        for (i, c) in self.impulse.iter_mut().zip(sample) {
            *i += c * dt;
        }
        let weight = sqrt(sample[0] * sample[0] + sample[1] * sample[1] + sample[2] * sample[2]);
        for (p, x) in self.pose_sum.iter_mut().zip(q) {
            *p += weight * x;
        }
        self.weight_sum += weight;
        if !quiet {
            self.impulse_until_loud = self.impulse;
            self.last_loud = t;
        }
    }

    /// The run raised a contact.
    pub(crate) fn raise(&mut self) {
        self.has_contact = true;
    }

    /// Keeps a sample for the lead-in of a later run.
    pub(crate) fn remember(&mut self, sample: &[f64; 6], (t, dt): (f64, f64)) {
        self.recent.push((sample.map(|c| c * dt), t));
    }

    /// The impulse of the last contact, `cleared` or not; `None` if no run raised one.
    pub(crate) fn contact_impulse(&self, cleared: bool) -> Option<ContactImpulse<N>> {
        if !self.has_contact || self.weight_sum <= 0.0 {
            return None;
        }
        Some(ContactImpulse {
            start: self.onset,
            integrated_from: self.integrated_from,
            end: self.last_loud,
            impulse: Wrench::from_array(self.impulse_until_loud),
            pose: self.pose_sum.map(|p| p / self.weight_sum),
            cleared,
        })
    }
}
