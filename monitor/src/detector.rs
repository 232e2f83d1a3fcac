//! Debounce and hysteresis, the detector both monitors share: a contact is raised after
//! `raise` samples in a row above threshold and cleared after `release` samples in a row
//! below the release level, so that single noisy samples neither raise nor clear one.

use crate::error::MonitorError;

/// How many samples in a row raise and clear a contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Debounce {
    pub raise: u32,
    pub release: u32,
}

/// Where a detector is between samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum Detector {
    /// Nothing above threshold.
    #[default]
    Quiet,
    /// This many samples in a row above threshold, fewer than the debounce.
    Rising { samples: u32 },
    /// A contact is raised; this many samples in a row have been quiet.
    Contact { quiet_samples: u32 },
}

/// What one sample was to the detector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Sample {
    /// Not above threshold, and no contact: what a monitor may learn drift from.
    Quiet,
    /// Above threshold with no contact raised before it: the `first` of its run, and `raised`
    /// when the debounce completed on it.
    Run { first: bool, raised: bool },
    /// A contact was raised before this sample; `released` when it cleared on it.
    Contact { released: bool },
}

impl Detector {
    pub fn in_contact(self) -> bool {
        matches!(self, Detector::Contact { .. })
    }

    /// One sample: `above` its threshold, or `quiet` (below the release level, which only a
    /// raised contact reads).
    pub fn step(&mut self, above: bool, quiet: bool, debounce: Debounce) -> Sample {
        match *self {
            Detector::Contact { quiet_samples } => {
                let quiet_samples = if quiet { quiet_samples + 1 } else { 0 };
                let released = quiet_samples >= debounce.release;
                *self = match released {
                    true => Detector::Quiet,
                    false => Detector::Contact { quiet_samples },
                };
                Sample::Contact { released }
            }
            phase if above => {
                let (first, before) = match phase {
                    Detector::Rising { samples } => (false, samples),
                    _ => (true, 0),
                };
                let samples = before + 1;
                let raised = samples >= debounce.raise;
                *self = match raised {
                    true => Detector::Contact { quiet_samples: 0 },
                    false => Detector::Rising { samples },
                };
                Sample::Run { first, raised }
            }
            _ => {
                *self = Detector::Quiet;
                Sample::Quiet
            }
        }
    }
}

/// The debounce settings both monitors' configurations share, checked alike.
pub(crate) fn validate_debounce(
    debounce_samples: u32,
    release_samples: u32,
    release_ratio: f64,
) -> Result<(), MonitorError> {
    if debounce_samples == 0 || release_samples == 0 {
        return Err(MonitorError::InvalidConfig(
            "debounce_samples and release_samples must be >= 1",
        ));
    }
    if !(release_ratio > 0.0 && release_ratio <= 1.0) {
        return Err(MonitorError::InvalidConfig(
            "release_ratio must be in (0, 1]",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const THREE_TWO: Debounce = Debounce {
        raise: 3,
        release: 2,
    };

    #[test]
    fn raises_after_the_debounce_and_clears_after_the_release() {
        let mut d = Detector::default();
        let first = Sample::Run {
            first: true,
            raised: false,
        };
        assert_eq!(d.step(true, false, THREE_TWO), first);
        // A quiet sample in between starts the run again.
        assert_eq!(d.step(false, true, THREE_TWO), Sample::Quiet);
        assert_eq!(d.step(true, false, THREE_TWO), first);
        let rising = Sample::Run {
            first: false,
            raised: false,
        };
        assert_eq!(d.step(true, false, THREE_TWO), rising);
        let raised = Sample::Run {
            first: false,
            raised: true,
        };
        assert_eq!(d.step(true, false, THREE_TWO), raised);
        assert!(d.in_contact());
        // Neither above nor quiet (between the release level and the threshold) holds it.
        let held = Sample::Contact { released: false };
        assert_eq!(d.step(false, false, THREE_TWO), held);
        assert_eq!(d.step(false, true, THREE_TWO), held);
        assert_eq!(d.step(false, false, THREE_TWO), held);
        assert_eq!(d.step(false, true, THREE_TWO), held);
        assert_eq!(
            d.step(false, true, THREE_TWO),
            Sample::Contact { released: true }
        );
        assert!(!d.in_contact());
    }

    #[test]
    fn a_debounce_of_one_raises_on_the_first_sample() {
        let mut d = Detector::default();
        let one = Debounce {
            raise: 1,
            release: 1,
        };
        let both = Sample::Run {
            first: true,
            raised: true,
        };
        assert_eq!(d.step(true, false, one), both);
        assert_eq!(d.step(true, true, one), Sample::Contact { released: true });
    }
}
