//! What a trajectory of sections laid end to end in time shares: its duration and its sample
//! at a time, from each section's start time, duration and state ([`Sections`]);
//! [`timed_by_sections`] implements both traits for a type with fields `starts` and
//! `sections` (each with `duration()` and `state(t)`) and a method `locate(t)`.

use crate::sample::Sample;
use crate::Joints;

/// Sections one after the other in time, each with its own clock from 0.
pub(crate) trait Sections {
    /// Start time of each section `[s]`, in order.
    fn starts(&self) -> &[f64];
    /// Duration of section `k` `[s]` (a valid index).
    fn section_duration(&self, k: usize) -> f64;
    /// Position, velocity, acceleration and jerk of section `k` at its local time `t`.
    fn section_state(&self, k: usize, t: f64) -> [Joints; 4];
    /// Index of the section running at `t`.
    fn locate(&self, t: f64) -> usize;
}

/// The end of the last section `[s]` (0 without sections).
pub(crate) fn duration<S: Sections>(sections: &S) -> f64 {
    match sections.starts().last() {
        Some(s) => s + sections.section_duration(sections.starts().len() - 1),
        None => 0.0,
    }
}

/// The state at `t` of the section running then (all zero without sections).
pub(crate) fn sample_at<S: Sections>(sections: &S, t: f64) -> Sample {
    let k = sections.locate(t);
    let st = match sections.starts().get(k) {
        Some(start) => sections.section_state(k, t - start),
        None => [[0.0; 6]; 4],
    };
    Sample {
        time: t,
        positions: st[0],
        velocities: st[1],
        accelerations: st[2],
        jerks: st[3],
    }
}

/// Implements [`Sections`] and [`crate::sample::Timed`] for a trajectory type with fields
/// `starts: Vec<f64>` and `sections: Vec<_>` (each with `duration()` and `state(t)`) and a
/// method `locate(t)`.
macro_rules! timed_by_sections {
    ($t:ty) => {
        impl $crate::timing::sections::Sections for $t {
            fn starts(&self) -> &[f64] {
                &self.starts
            }
            fn section_duration(&self, k: usize) -> f64 {
                self.sections[k].duration()
            }
            fn section_state(&self, k: usize, t: f64) -> [$crate::Joints; 4] {
                self.sections[k].state(t)
            }
            fn locate(&self, t: f64) -> usize {
                <$t>::locate(self, t)
            }
        }

        impl $crate::sample::Timed for $t {
            fn duration(&self) -> f64 {
                $crate::timing::sections::duration(self)
            }
            fn sample_at(&self, t: f64) -> $crate::sample::Sample {
                $crate::timing::sections::sample_at(self, t)
            }
        }
    };
}
pub(crate) use timed_by_sections;
