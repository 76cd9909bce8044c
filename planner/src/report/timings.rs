//! Planning time per stage, on request: `tamp plan --timings FILE` writes the wall-clock time
//! of each pipeline stage and their total to FILE (JSON), and `tamp report … --timings FILE` /
//! `tamp plan --report --timings FILE` show them on the page as a table in ms.
//!
//! They live in a file of their own because they change from run to run: `trajectory.json`
//! holds no wall-clock figure, so two identical `tamp plan` runs write identical files, and the
//! page `tamp report` rebuilds from it alone is byte for byte the same too. Without a timings
//! file the page says that the times were not recorded and how to record them.
//!
//! The file:
//! ```json
//! {"format": "tamp-timings", "format_version": 1, "total_ms": 812.4,
//!  "stages": [{"stage": "cell", "ms": 1.1}, {"stage": "task", "ms": 20.3}]}
//! ```
//!
//! ```
//! use planner::report::Timings;
//! let t = Timings::parse(r#"{"format": "tamp-timings", "format_version": 1, "total_ms": 3.5,
//!     "stages": [{"stage": "cell", "ms": 1.0}, {"stage": "timing", "ms": 2.5}]}"#).unwrap();
//! assert_eq!(t.stages[1].stage, "timing");
//! assert_eq!(Timings::parse(&t.to_json()).unwrap(), t);
//! ```

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::esc;
use crate::export::Summary;

/// The `format` of a timings file.
pub const TIMINGS_FORMAT: &str = "tamp-timings";

/// The version of the timings file this tamp writes and reads.
pub const TIMINGS_VERSION: u32 = 1;

/// Most stages a timings file may list (the pipeline has about ten).
const MAX_STAGES: usize = 1000;

/// Longest stage name kept \[characters\] (a longer one is cut when shown).
const MAX_NAME: usize = 60;

/// One stage's wall-clock time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageMs {
    /// The stage (`cell`, `task`, `timing`, …).
    pub stage: String,
    /// Its wall-clock time \[ms\].
    pub ms: f64,
}

/// The planning time of one `tamp plan` run, per stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timings {
    /// Always [`TIMINGS_FORMAT`].
    pub format: String,
    /// [`TIMINGS_VERSION`].
    pub format_version: u32,
    /// The whole planning time \[ms\] (all stages and what lies between them).
    pub total_ms: f64,
    /// The stages in the order they ran.
    pub stages: Vec<StageMs>,
}

/// Why a timings file was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TimingsError {
    /// Not the JSON of a timings file.
    #[error(
        "not a tamp timings file ({0}); expected the JSON that `tamp plan --timings FILE` writes"
    )]
    Parse(#[from] serde_json::Error),
    /// Another format or a newer version.
    #[error(
        "format {format:?} version {version}: expected format \"{TIMINGS_FORMAT}\" version \
         {TIMINGS_VERSION} or less"
    )]
    Format {
        /// The file's `format`.
        format: String,
        /// Its `format_version`.
        version: u32,
    },
    /// A time that is not a finite number of ms from 0 to a day.
    #[error("{what} = {value} ms: expected 0 … 86400000 ms")]
    Time {
        /// Which time (`total_ms`, or the stage's name).
        what: String,
        /// Its value.
        value: f64,
    },
    /// Too many stages.
    #[error("{0} stages: expected at most {MAX_STAGES}")]
    Stages(usize),
}

impl Timings {
    /// The wall-clock times of a plan's summary (not written to `trajectory.json`).
    pub fn from_summary(summary: &Summary) -> Timings {
        Timings {
            format: TIMINGS_FORMAT.into(),
            format_version: TIMINGS_VERSION,
            total_ms: 1e3 * summary.planning_time,
            stages: summary
                .stages
                .iter()
                .map(|s| StageMs {
                    stage: s.stage.clone(),
                    ms: 1e3 * s.seconds,
                })
                .collect(),
        }
    }

    /// The file's text: pretty JSON and a final newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Reads a timings file's text.
    ///
    /// # Errors
    /// [`TimingsError`]: not its JSON, another format or a newer version, a time outside
    /// 0 … 1 day, more than 1000 stages.
    pub fn parse(text: &str) -> Result<Timings, TimingsError> {
        let t: Timings = serde_json::from_str(text)?;
        if t.format != TIMINGS_FORMAT || t.format_version > TIMINGS_VERSION {
            return Err(TimingsError::Format {
                format: t.format,
                version: t.format_version,
            });
        }
        if t.stages.len() > MAX_STAGES {
            return Err(TimingsError::Stages(t.stages.len()));
        }
        let day = 86_400_000.0;
        let named = std::iter::once(("total_ms".to_owned(), t.total_ms))
            .chain(t.stages.iter().map(|s| (s.stage.clone(), s.ms)));
        for (what, value) in named {
            if !(0.0..=day).contains(&value) {
                let what: String = what.chars().take(MAX_NAME).collect();
                return Err(TimingsError::Time { what, value });
            }
        }
        Ok(t)
    }
}

/// The page's section on planning time: the table of stages in ms with their share of the
/// total, or, without timings, how to record them.
pub(super) fn render(timings: Option<&Timings>) -> String {
    let mut h = String::from("<section id=\"timings\">\n<h2>Planning time per stage</h2>\n");
    let Some(t) = timings else {
        h.push_str(
            "<p class=\"not-recorded\">Not recorded: planning times are wall-clock figures that \
             change from run to run, so <code>trajectory.json</code> (and this page, rebuilt \
             from it byte for byte) holds none. Record them with <code>tamp plan --timings \
             timings.json</code> and show them with <code>tamp plan --report --timings \
             timings.json</code> or <code>tamp report trajectory.json --timings \
             timings.json</code>.</p>\n</section>\n",
        );
        return h;
    };
    h.push_str(
        "<table class=\"stages\">\n<tr><th>stage</th><th>time [ms]</th><th>share</th></tr>\n",
    );
    for s in &t.stages {
        let name: String = s.stage.chars().take(MAX_NAME).collect();
        let share = if t.total_ms > 0.0 {
            format!("{:.1} %", 100.0 * s.ms / t.total_ms)
        } else {
            "—".into()
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"ms\">{:.1}</td><td class=\"ms\">{share}</td></tr>",
            esc(&name),
            s.ms
        );
    }
    let _ = writeln!(
        h,
        "<tr class=\"total\"><th>total</th><td class=\"ms\">{:.1}</td><td></td></tr>",
        t.total_ms
    );
    h.push_str("</table>\n<p class=\"hint\">Wall-clock times of one run (recorded with <code>tamp plan --timings</code>).</p>\n</section>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Timings {
        Timings {
            format: TIMINGS_FORMAT.into(),
            format_version: 1,
            total_ms: 40.0,
            stages: vec![
                StageMs {
                    stage: "cell".into(),
                    ms: 10.0,
                },
                StageMs {
                    stage: "<timing>".into(),
                    ms: 30.0,
                },
            ],
        }
    }

    #[test]
    fn the_table_lists_each_stage_in_ms_with_its_share() {
        let h = render(Some(&sample()));
        assert!(
            h.contains(
                "<tr><td>cell</td><td class=\"ms\">10.0</td><td class=\"ms\">25.0 %</td></tr>"
            ),
            "{h}"
        );
        assert!(h.contains(
            "<td>&lt;timing&gt;</td><td class=\"ms\">30.0</td><td class=\"ms\">75.0 %</td>"
        ));
        assert!(h.contains("<th>total</th><td class=\"ms\">40.0</td>"));
        assert!(!h.contains("Not recorded"));
    }

    #[test]
    fn without_timings_the_page_says_how_to_record_them() {
        let h = render(None);
        assert!(h.contains("Not recorded"));
        assert!(h.contains("tamp plan --timings"));
        assert!(!h.contains("<table"));
    }

    #[test]
    fn a_file_round_trips_and_bad_ones_are_refused_by_name() {
        let t = sample();
        assert_eq!(Timings::parse(&t.to_json()).unwrap(), t);
        let e = Timings::parse("{}").unwrap_err();
        assert!(matches!(e, TimingsError::Parse(_)), "{e}");
        let newer = t
            .to_json()
            .replace("\"format_version\": 1", "\"format_version\": 2");
        let e = Timings::parse(&newer).unwrap_err();
        assert!(e.to_string().contains("version 2"), "{e}");
        let negative = t.to_json().replace("10.0", "-10.0");
        let e = Timings::parse(&negative).unwrap_err();
        assert_eq!(e.to_string(), "cell = -10 ms: expected 0 … 86400000 ms");
        let other = t.to_json().replace("tamp-timings", "other");
        assert!(matches!(
            Timings::parse(&other),
            Err(TimingsError::Format { .. })
        ));
    }
}
