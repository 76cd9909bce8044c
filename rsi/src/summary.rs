//! What a stream did: how it ended, what it counted and how fast it answered.

use std::fmt;
use std::time::Duration;

use serde::Serialize;

use crate::{Cycle, LimitViolation, Mode};

/// Why the stream of samples ended (the server then held the last commanded sample).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum End {
    /// Every sample was sent, in order.
    Complete,
    /// The controller's `IPOC` jumped: `missed` cycles' datagrams never reached the server,
    /// and the robot held its correction meanwhile.
    Missed {
        /// The last sample sent.
        last_sample: usize,
        /// Cycles missed.
        missed: u64,
    },
    /// The controller counted replies as late (its `Delay` grew).
    ControllerLate {
        /// The last sample sent.
        last_sample: usize,
        /// By how much `Delay` grew.
        late: u64,
    },
    /// A reply took longer than the late threshold (by default the cycle).
    LateReply {
        /// The last sample sent (the late reply's).
        last_sample: usize,
        /// Its reply time \[µs\].
        reply_us: u64,
    },
    /// The next correction would have broken a limit; it was not sent.
    Limit {
        /// The step refused.
        violation: LimitViolation,
    },
    /// The stop flag was raised before the last sample.
    Stopped {
        /// The last sample sent.
        last_sample: usize,
    },
}

/// How the RSI session ended, after the stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SessionEnd {
    /// The controller sent nothing for the session timeout (RSI switched off).
    Silence,
    /// The stop flag was raised.
    StopFlag,
    /// The hold lasted its longest allowed time with the controller still sending.
    HoldLimit,
}

/// Reply times: from a datagram's arrival to the reply's sending.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplyTimes {
    /// Replies measured.
    pub count: u64,
    /// The slowest \[µs\].
    pub worst_us: u64,
    /// The mean \[µs\].
    pub mean_us: f64,
    /// The median \[µs\] (to 1 µs).
    pub p50_us: u64,
    /// The 99th percentile \[µs\].
    pub p99_us: u64,
    /// The 99.9th percentile \[µs\].
    pub p999_us: u64,
    /// How many replies took less than each bound (`below_us`), in bands; the last band
    /// (`below_us` null) holds the rest.
    pub bands: Vec<Band>,
}

/// One band of the reply-time distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Band {
    /// The band's upper bound \[µs\], exclusive; `None` for the last.
    pub below_us: Option<u64>,
    /// Replies in it.
    pub count: u64,
}

/// The bounds of the bands \[µs\].
const BANDS: [u64; 10] = [25, 50, 100, 200, 500, 1000, 2000, 4000, 12000, 100_000];

/// Reply times to 1 µs up to this \[µs\]; slower ones share the last bin.
const BINS: usize = 100_000;

/// Collects reply times in 1 µs bins (bounded memory, exact percentiles to 1 µs).
#[derive(Debug, Clone)]
pub(crate) struct Histogram {
    bins: Vec<u64>,
    count: u64,
    sum_us: f64,
    worst_us: u64,
}

impl Histogram {
    pub(crate) fn new() -> Self {
        Histogram {
            bins: vec![0; BINS + 1],
            count: 0,
            sum_us: 0.0,
            worst_us: 0,
        }
    }

    pub(crate) fn add(&mut self, time: Duration) {
        let us = u64::try_from(time.as_micros()).unwrap_or(u64::MAX);
        self.bins[(us as usize).min(BINS)] += 1;
        self.count += 1;
        self.sum_us += time.as_secs_f64() * 1e6;
        self.worst_us = self.worst_us.max(us);
    }

    fn percentile(&self, p: f64) -> u64 {
        if self.count == 0 {
            return 0;
        }
        let rank = ((p * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (us, n) in self.bins.iter().enumerate() {
            seen += n;
            if seen >= rank {
                return if us == BINS { self.worst_us } else { us as u64 };
            }
        }
        self.worst_us
    }

    pub(crate) fn summary(&self) -> ReplyTimes {
        let mut bands = Vec::with_capacity(BANDS.len() + 1);
        let mut from = 0usize;
        for bound in BANDS.iter().map(|&b| Some(b)).chain([None]) {
            let to = bound.map_or(BINS + 1, |b| b as usize);
            bands.push(Band {
                below_us: bound,
                count: self.bins[from..to].iter().sum(),
            });
            from = to;
        }
        ReplyTimes {
            count: self.count,
            worst_us: self.worst_us,
            mean_us: if self.count == 0 {
                0.0
            } else {
                self.sum_us / self.count as f64
            },
            p50_us: self.percentile(0.5),
            p99_us: self.percentile(0.99),
            p999_us: self.percentile(0.999),
            bands,
        }
    }
}

/// Everything a stream counted; serialisable for `--json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The correction mode.
    pub mode: Mode,
    /// The cycle.
    pub cycle: Cycle,
    /// The controller's address.
    pub controller: String,
    /// Samples planned.
    pub samples: usize,
    /// Samples sent, in order from the first; never more than one per cycle.
    pub samples_sent: usize,
    /// Whether every sample was sent.
    pub complete: bool,
    /// Why the stream ended.
    pub end: End,
    /// How the session ended.
    pub session_end: SessionEnd,
    /// Datagrams answered (cycles).
    pub cycles: u64,
    /// Of those, answered holding the last sample after the stream ended.
    pub hold_cycles: u64,
    /// Replies slower than the cycle.
    pub late_replies: u64,
    /// Cycles whose datagram never arrived (gaps in `IPOC`).
    pub missed_cycles: u64,
    /// Late replies the controller counted (growth of its `Delay`).
    pub controller_late: u64,
    /// Datagrams that were not a readable `<Rob>` (ignored).
    pub malformed: u64,
    /// Datagrams longer than the limit (ignored).
    pub oversized: u64,
    /// Datagrams from another address than the controller's (ignored).
    pub foreign: u64,
    /// Datagrams whose `IPOC` did not grow (repeated or old; ignored).
    pub stale: u64,
    /// Whether the server raised `Stop` to end the RSI context.
    pub stop_sent: bool,
    /// Reply times.
    pub reply_time: ReplyTimes,
    /// The session's length, first datagram to last \[s\].
    pub duration: f64,
}

impl fmt::Display for End {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            End::Complete => write!(f, "every sample sent"),
            End::Missed {
                last_sample,
                missed,
            } => write!(
                f,
                "stopped after sample {last_sample}: {missed} cycle(s) of the controller never \
                 arrived (IPOC gap); the last sample was held"
            ),
            End::ControllerLate { last_sample, late } => write!(
                f,
                "stopped after sample {last_sample}: the controller counted {late} late \
                 reply(ies); the last sample was held"
            ),
            End::LateReply {
                last_sample,
                reply_us,
            } => write!(
                f,
                "stopped after sample {last_sample}: a reply took {reply_us} µs, more than the \
                 cycle allows; the last sample was held"
            ),
            End::Limit { violation } => write!(
                f,
                "stopped before sending {violation}; the last sample was held"
            ),
            End::Stopped { last_sample } => {
                write!(f, "stopped by request after sample {last_sample}")
            }
        }
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = &self.reply_time;
        writeln!(
            f,
            "rsi: {} of {} samples sent to {} ({:?} mode, {} ms cycle): {}",
            self.samples_sent,
            self.samples,
            self.controller,
            self.mode,
            self.cycle.ipoc_step(),
            self.end
        )?;
        writeln!(
            f,
            "cycles: {} ({} holding), late replies: {}, missed cycles: {}, late counted by the \
             controller: {}",
            self.cycles,
            self.hold_cycles,
            self.late_replies,
            self.missed_cycles,
            self.controller_late
        )?;
        writeln!(
            f,
            "ignored datagrams: {} malformed, {} oversized, {} foreign, {} stale",
            self.malformed, self.oversized, self.foreign, self.stale
        )?;
        write!(
            f,
            "reply time: worst {} µs, mean {:.1} µs, median {} µs, 99% {} µs, 99.9% {} µs",
            r.worst_us, r.mean_us, r.p50_us, r.p99_us, r.p999_us
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_percentiles_and_bands() {
        let mut h = Histogram::new();
        for us in 1..=1000u64 {
            h.add(Duration::from_micros(us));
        }
        h.add(Duration::from_millis(500));
        let s = h.summary();
        assert_eq!(s.count, 1001);
        assert_eq!(s.worst_us, 500_000);
        assert_eq!(s.p50_us, 501);
        assert_eq!(s.p999_us, 1000);
        assert_eq!(
            s.bands[0],
            Band {
                below_us: Some(25),
                count: 24
            }
        );
        assert_eq!(s.bands.last().unwrap().count, 1);
        assert_eq!(s.bands.iter().map(|b| b.count).sum::<u64>(), 1001);
    }
}
