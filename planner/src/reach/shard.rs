//! Sweeps split into shards: the K-th of N interleaved parts of a sweep's grid
//! ([`sweep_shard`]), written as a part file ([`SweepPart::to_csv`]), and the merge of the N
//! parts back into the whole sweep ([`merge`]), whose CSV and maps are byte for byte those of
//! the sweep done whole.
//!
//! Shard K of N holds the layouts whose grid index k (row by row: y outer, x inner) has
//! k mod N = K − 1, so that every shard gets a share of every region of the grid (an
//! unreachable corner is not one slow shard). A part file is a CSV with `#` header lines that
//! name the shard, the grid, the bar, the cycle-time option and the resolved cell (as one line
//! of JSON), then one row per layout with every figure at full precision (floats printed so
//! that they read back to the same bits). [`merge`] refuses parts of different sweeps, a
//! missing or repeated shard, and a part whose rows are not its shard's.

use std::fmt::Write as _;
use std::time::Instant;

use rayon::prelude::*;
use robots::Robot;

use super::sweep::{check_point, GridAxis, SweepPoint, SweepReason, SweepResult, SweepSpec};
use super::{ReachError, ReachOptions};
use crate::cell::Cell;
use crate::feasibility::TaskCosts;

/// The most shards a sweep may be split into.
pub const MAX_SHARDS: u64 = 100_000;

/// One of `count` interleaved parts of a grid, numbered from 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which part, 1 … `count`.
    pub index: u64,
    /// Into how many parts the grid is split (1 … [`MAX_SHARDS`]).
    pub count: u64,
}

/// Why a shard, a part file or a merge was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ShardError {
    /// `--shard` text that is not K/N with 1 ≤ K ≤ N ≤ [`MAX_SHARDS`].
    #[error("cannot read the shard `{text}`: expected K/N with 1 ≤ K ≤ N ≤ {MAX_SHARDS} (the K-th of N parts)")]
    BadShard {
        /// The text given.
        text: String,
    },
    /// A part file that does not read as one.
    #[error("{name}, line {line}: {what}")]
    BadPart {
        /// The file's name.
        name: String,
        /// The line (1-based).
        line: usize,
        /// What is wrong, and what was expected.
        what: String,
    },
    /// Parts that do not make one sweep.
    #[error("cannot merge the parts: {0}")]
    Mismatch(String),
    /// The sweep itself.
    #[error(transparent)]
    Reach(#[from] ReachError),
}

impl Shard {
    /// Parses `K/N`.
    ///
    /// # Errors
    /// [`ShardError::BadShard`] unless 1 ≤ K ≤ N ≤ [`MAX_SHARDS`].
    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let bad = || ShardError::BadShard {
            text: text.to_owned(),
        };
        let (k, n) = text.trim().split_once('/').ok_or_else(bad)?;
        let shard = Shard {
            index: k.trim().parse().map_err(|_| bad())?,
            count: n.trim().parse().map_err(|_| bad())?,
        };
        shard.validate().map_err(|_| bad())?;
        Ok(shard)
    }

    /// Checks 1 ≤ index ≤ count ≤ [`MAX_SHARDS`].
    ///
    /// # Errors
    /// [`ShardError::BadShard`].
    pub fn validate(&self) -> Result<(), ShardError> {
        if (1..=self.count).contains(&self.index) && self.count <= MAX_SHARDS {
            Ok(())
        } else {
            Err(ShardError::BadShard {
                text: format!("{}/{}", self.index, self.count),
            })
        }
    }

    /// The grid indices of this shard among `total` layouts, in order.
    pub fn indices(&self, total: u64) -> impl Iterator<Item = u64> {
        (self.index - 1..total).step_by(self.count.max(1) as usize)
    }
}

/// The layouts of one shard of a sweep, with what the merge needs to rebuild the whole.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPart {
    /// What was swept.
    pub spec: SweepSpec,
    /// Which part.
    pub shard: Shard,
    /// The task costs of the cycle times predicted, if any.
    pub cycle_time: Option<TaskCosts>,
    /// The cell as given (resolved).
    pub cell: Cell,
    /// The shard's layouts, each with its grid index, in grid order.
    pub points: Vec<(u64, SweepPoint)>,
    /// Wall-clock time \[s\] (not written into the part file).
    pub seconds: f64,
}

/// Checks the layouts of shard `shard` of the sweep `spec`, in parallel, in grid order; each is
/// the same [`SweepPoint`] as in the whole [`super::sweep()`]. `progress` is called once per
/// layout checked.
///
/// # Errors
/// As [`SweepSpec::validate`] and [`Shard::validate`].
pub fn sweep_shard(
    cell: &Cell,
    robot: &Robot,
    spec: &SweepSpec,
    shard: Shard,
    options: &ReachOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepPart, ShardError> {
    spec.validate_for(cell)?;
    shard.validate()?;
    let start = Instant::now();
    let total = spec.x.count() * spec.y.count();
    let indices: Vec<u64> = shard.indices(total).collect();
    let points = indices
        .into_par_iter()
        .map(|k| {
            let p = check_point(cell, robot, spec, options, k);
            progress();
            (k, p)
        })
        .collect();
    Ok(SweepPart {
        spec: *spec,
        shard,
        cycle_time: options.cycle_time,
        cell: cell.clone(),
        points,
        seconds: start.elapsed().as_secs_f64(),
    })
}

const MAGIC: &str = "# tamp reach sweep part ";
const COLUMNS: &str =
    "index,x_m,y_m,workable,worst_limit_margin_rad,cycle_time_s,moves,reason,cycle_time_error";

fn costs_name(c: Option<TaskCosts>) -> &'static str {
    match c {
        None => "none",
        Some(TaskCosts::Moves) => "moves",
        Some(TaskCosts::Time) => "time",
    }
}

fn field(s: &Option<String>) -> String {
    match s {
        None => String::new(),
        // quoted always, so that an empty reason differs from none
        Some(s) => format!("\"{}\"", s.replace('"', "\"\"")),
    }
}

fn grid_text(spec: &SweepSpec) -> String {
    let a = |g: &GridAxis| format!("{}:{}:{}", g.min, g.max, g.step);
    format!("x={},y={}", a(&spec.x), a(&spec.y))
}

impl SweepPart {
    /// The part file: `#` header lines (shard, grid, bar, cycle time, cell), the column names,
    /// one row per layout. Same part, same bytes.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "{MAGIC}{}/{}", self.shard.index, self.shard.count);
        let _ = writeln!(out, "# grid {}", grid_text(&self.spec));
        let _ = writeln!(
            out,
            "# bar {}",
            self.spec.bar.map_or("row".to_owned(), |b| b.to_string())
        );
        let _ = writeln!(out, "# cycle_time {}", costs_name(self.cycle_time));
        let _ = writeln!(
            out,
            "# cell {}",
            serde_json::to_string(&self.cell).unwrap_or_default()
        );
        out.push_str(COLUMNS);
        out.push('\n');
        for (k, p) in &self.points {
            let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
            let _ = writeln!(
                out,
                "{k},{},{},{},{},{},{},{},{}",
                p.x,
                p.y,
                u8::from(p.workable),
                num(p.worst_limit_margin),
                num(p.cycle_time),
                p.moves.map_or(String::new(), |m| m.to_string()),
                field(&p.reason.as_ref().map(|r| r.text().to_owned())),
                field(&p.cycle_time_error)
            );
        }
        out
    }

    /// Reads a part file; `name` names it in errors.
    ///
    /// # Errors
    /// [`ShardError::BadPart`] naming the line and what was expected there.
    pub fn from_csv(name: &str, text: &str) -> Result<SweepPart, ShardError> {
        let bad = |line: usize, what: String| ShardError::BadPart {
            name: name.to_owned(),
            line,
            what,
        };
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
        let mut header = |key: &str| {
            let (n, l) = lines.next().unwrap_or((0, ""));
            l.strip_prefix(key)
                .map(|v| (n, v.to_owned()))
                .ok_or_else(|| {
                    bad(
                        n.max(1),
                        format!(
                            "expected `{}…` (a part file written by `tamp reach --shard`)",
                            key.trim_end()
                        ),
                    )
                })
        };
        let (n, shard) = header(MAGIC)?;
        let shard = Shard::parse(&shard).map_err(|e| bad(n, e.to_string()))?;
        let (n, grid) = header("# grid ")?;
        let (x, y) = super::parse_grid(&grid).map_err(|e| bad(n, e.to_string()))?;
        let (bar_line, bar_text) = header("# bar ")?;
        // a Hanoi cell's bar is 1 … 3, a stacking cell's place one of its places: checked
        // with the cell below
        let bar = match bar_text.as_str() {
            "row" => None,
            b => b.parse::<u8>().ok(),
        };
        let (n, costs) = header("# cycle_time ")?;
        let cycle_time = match costs.as_str() {
            "none" => None,
            "moves" => Some(TaskCosts::Moves),
            "time" => Some(TaskCosts::Time),
            c => {
                return Err(bad(
                    n,
                    format!("cycle_time `{c}`: expected none, moves or time"),
                ))
            }
        };
        let (n, cell) = header("# cell ")?;
        let cell: Cell =
            serde_json::from_str(&cell).map_err(|e| bad(n, format!("the cell: {e}")))?;
        let places = if cell.is_stacking() {
            cell.place_count()
        } else {
            3
        };
        if bar_text != "row" && !bar.is_some_and(|b| (1..=places).contains(&usize::from(b))) {
            return Err(bad(
                bar_line,
                format!("bar `{bar_text}`: expected row or 1 … {places}"),
            ));
        }
        let spec = SweepSpec { x, y, bar };
        spec.validate_for(&cell)
            .map_err(|e| bad(n, e.to_string()))?;
        match lines.next() {
            Some((_, l)) if l == COLUMNS => {}
            other => {
                let n = other.map_or(n + 1, |o| o.0);
                return Err(bad(n, format!("expected the columns `{COLUMNS}`")));
            }
        }
        let (nx, total) = (spec.x.count(), spec.x.count() * spec.y.count());
        let mut expected = shard.indices(total);
        let mut points = Vec::new();
        for (n, line) in lines {
            let row = parse_row(line).map_err(|e| bad(n, e.to_string()))?;
            let want = expected.next();
            if want != Some(row.0) {
                return Err(bad(
                    n,
                    match want {
                        Some(w) => format!(
                            "grid index {}: expected {w}, the next of shard {}/{}",
                            row.0, shard.index, shard.count
                        ),
                        None => format!("grid index {}: the shard has no more layouts", row.0),
                    },
                ));
            }
            let (gx, gy) = (spec.x.value(row.0 % nx), spec.y.value(row.0 / nx));
            if row.1.x.to_bits() != gx.to_bits() || row.1.y.to_bits() != gy.to_bits() {
                return Err(bad(
                    n,
                    format!(
                        "x {} m, y {} m: expected the grid point x {gx} m, y {gy} m",
                        row.1.x, row.1.y
                    ),
                ));
            }
            points.push(row);
        }
        if let Some(missing) = expected.next() {
            return Err(bad(
                text.lines().count(),
                format!("ends before grid index {missing}: the part is incomplete"),
            ));
        }
        Ok(SweepPart {
            spec,
            shard,
            cycle_time,
            cell,
            points,
            seconds: 0.0,
        })
    }
}

/// Why a row of a part file does not read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum RowError {
    #[error("a quoted field is not closed")]
    Unclosed,
    #[error("`{0}` after a closing quote")]
    AfterQuote(char),
    #[error("{0} fields: expected 9 ({COLUMNS})")]
    Fields(usize),
    #[error("{column} `{text}` is not a number")]
    NotANumber { column: &'static str, text: String },
    #[error("index `{0}` is not a grid index")]
    Index(String),
    #[error("workable `{0}`: expected 0 or 1")]
    Workable(String),
    #[error("moves `{0}` is not a count")]
    Moves(String),
}

/// Splits a CSV line at commas outside double quotes; a quoted field keeps its quotes off and
/// its doubled quotes single, and says it was quoted.
fn split(line: &str) -> Result<Vec<(String, bool)>, RowError> {
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        let mut f = String::new();
        let quoted = chars.peek() == Some(&'"');
        if quoted {
            chars.next();
            loop {
                match chars.next() {
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        f.push('"');
                    }
                    Some('"') => break,
                    Some(c) => f.push(c),
                    None => return Err(RowError::Unclosed),
                }
            }
        }
        loop {
            match chars.next() {
                Some(',') => break,
                Some(c) if !quoted => f.push(c),
                Some(c) => return Err(RowError::AfterQuote(c)),
                None => {
                    out.push((f, quoted));
                    return Ok(out);
                }
            }
        }
        out.push((f, quoted));
    }
}

fn parse_row(line: &str) -> Result<(u64, SweepPoint), RowError> {
    let f = split(line)?;
    if f.len() != 9 {
        return Err(RowError::Fields(f.len()));
    }
    let num = |i: usize, what: &'static str| -> Result<f64, RowError> {
        f[i].0.parse::<f64>().map_err(|_| RowError::NotANumber {
            column: what,
            text: f[i].0.clone(),
        })
    };
    let opt_num = |i: usize, what: &'static str| -> Result<Option<f64>, RowError> {
        if f[i].0.is_empty() {
            Ok(None)
        } else {
            num(i, what).map(Some)
        }
    };
    let text = |i: usize| (f[i].1 || !f[i].0.is_empty()).then(|| f[i].0.clone());
    let index = f[0]
        .0
        .parse::<u64>()
        .map_err(|_| RowError::Index(f[0].0.clone()))?;
    let workable = match f[3].0.as_str() {
        "1" => true,
        "0" => false,
        w => return Err(RowError::Workable(w.to_owned())),
    };
    let moves = match f[6].0.as_str() {
        "" => None,
        m => Some(
            m.parse::<usize>()
                .map_err(|_| RowError::Moves(m.to_owned()))?,
        ),
    };
    Ok((
        index,
        SweepPoint {
            x: num(1, "x_m")?,
            y: num(2, "y_m")?,
            workable,
            worst_limit_margin: opt_num(4, "worst_limit_margin_rad")?,
            cycle_time: opt_num(5, "cycle_time_s")?,
            moves,
            reason: text(7).map(SweepReason::from_text),
            cycle_time_error: text(8),
        },
    ))
}

/// Joins the parts of one sweep (every shard 1 … N once, in any order) into the whole sweep:
/// its CSV and maps are byte for byte those of [`super::sweep()`] done whole. `seconds` is the
/// sum of the parts'.
///
/// # Errors
/// [`ShardError::Mismatch`] for no part, parts of different sweeps (grid, bar, cycle time,
/// cell, number of shards), or a shard missing or given twice.
pub fn merge(parts: &[SweepPart]) -> Result<SweepResult, ShardError> {
    let first = parts
        .first()
        .ok_or_else(|| ShardError::Mismatch("no part given".to_owned()))?;
    let n = first.shard.count;
    let mut seen = vec![false; n as usize];
    for p in parts {
        let differs = if p.shard.count != n {
            Some(format!("{} shards, not {n}", p.shard.count))
        } else if p.spec != first.spec {
            Some(format!(
                "grid {}, not {}",
                grid_text(&p.spec),
                grid_text(&first.spec)
            ))
        } else if p.cycle_time != first.cycle_time {
            Some(format!(
                "cycle_time {}, not {}",
                costs_name(p.cycle_time),
                costs_name(first.cycle_time)
            ))
        } else if p.cell != first.cell {
            Some("another cell".to_owned())
        } else {
            None
        };
        if let Some(d) = differs {
            return Err(ShardError::Mismatch(format!(
                "part {}/{} is of another sweep than part {}/{}: {d}",
                p.shard.index, p.shard.count, first.shard.index, n
            )));
        }
        let slot = &mut seen[(p.shard.index - 1) as usize];
        if *slot {
            return Err(ShardError::Mismatch(format!(
                "part {}/{n} is given twice",
                p.shard.index
            )));
        }
        *slot = true;
    }
    if let Some(k) = seen.iter().position(|s| !s) {
        return Err(ShardError::Mismatch(format!(
            "part {}/{n} is missing ({} of {n} given)",
            k + 1,
            parts.len()
        )));
    }
    let spec = first.spec;
    let (nx, ny) = (spec.x.count(), spec.y.count());
    let mut points: Vec<Option<SweepPoint>> = vec![None; (nx * ny) as usize];
    for part in parts {
        for (k, p) in &part.points {
            if let Some(slot) = points.get_mut(*k as usize) {
                *slot = Some(p.clone());
            }
        }
    }
    let points = points
        .into_iter()
        .enumerate()
        .map(|(k, p)| {
            p.ok_or_else(|| ShardError::Mismatch(format!("grid index {k} is in no part")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SweepResult {
        spec,
        nx,
        ny,
        workable: points.iter().filter(|p| p.workable).count(),
        points,
        seconds: parts.iter().map(|p| p.seconds).sum(),
        cycle_time: first.cycle_time,
        cell: first.cell.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reach::{parse_grid, robot_for_cell, sweep};

    #[test]
    fn shards_parse_and_bad_ones_say_why() {
        assert_eq!(Shard::parse(" 2/5 ").unwrap(), Shard { index: 2, count: 5 });
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "1/100001", "-1/3", "1/3/4"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("`{bad}`")) && e.contains("K/N"), "{e}");
        }
        let s = Shard { index: 2, count: 3 };
        assert_eq!(s.indices(8).collect::<Vec<_>>(), [1, 4, 7]);
        assert_eq!(Shard { index: 5, count: 5 }.indices(3).count(), 0);
    }

    /// A sweep over a grid with workable and unworkable layouts, whole and in 1, 2, 3 and 7
    /// shards (7 leaves shards with one layout and, on a 12-layout grid, none): each part goes
    /// through its file, the merge of the parts in any order is byte for byte the whole sweep's
    /// CSV and maps.
    #[test]
    fn the_merge_of_any_number_of_shards_is_the_whole_sweep() {
        let cell = Cell::default();
        let robot = robot_for_cell(&cell).unwrap();
        let (x, y) = parse_grid("x=0.3:0.9:0.2,y=-0.4:0.4:0.4").unwrap();
        let spec = SweepSpec { x, y, bar: Some(3) };
        let options = ReachOptions::default();
        let whole = sweep(&cell, &robot, &spec, &options, &|| {}).unwrap();
        assert!(whole.workable > 0 && whole.workable < whole.points.len());
        for n in [1, 2, 3, 7, 13] {
            let mut parts: Vec<SweepPart> = (1..=n)
                .map(|k| {
                    let part = sweep_shard(
                        &cell,
                        &robot,
                        &spec,
                        Shard { index: k, count: n },
                        &options,
                        &|| {},
                    )
                    .unwrap();
                    let text = part.to_csv();
                    let read = SweepPart::from_csv("part.csv", &text).unwrap();
                    assert_eq!(read.to_csv(), text, "a part file reads back whole");
                    read
                })
                .collect();
            parts.reverse();
            let merged = merge(&parts).unwrap();
            assert_eq!(merged.points, whole.points, "{n} shards");
            assert_eq!(merged.csv(), whole.csv(), "{n} shards");
            assert_eq!(merged.svg(), whole.svg(), "{n} shards");
            assert_eq!(merged.workable, whole.workable);
        }
    }

    fn point(k: u64) -> (u64, SweepPoint) {
        (
            k,
            SweepPoint {
                x: 0.1 * k as f64,
                y: 0.0,
                workable: k % 3 != 1,
                worst_limit_margin: Some(1.0 / 3.0 + k as f64),
                reason: (k % 3 == 1).then(|| {
                    SweepReason::Unworkable("bar 3, \"level 0\": unreachable, at 1,2".to_owned())
                }),
                cycle_time: (k % 3 != 1).then_some(21.123_456_789_012_34),
                moves: (k % 3 != 1).then_some(7),
                cycle_time_error: (k == 2).then(String::new),
            },
        )
    }

    fn part(k: u64, n: u64) -> SweepPart {
        let (x, y) = parse_grid("x=0:0.5:0.1,y=0:0:1").unwrap();
        let shard = Shard { index: k, count: n };
        SweepPart {
            spec: SweepSpec { x, y, bar: None },
            shard,
            cycle_time: Some(TaskCosts::Time),
            cell: Cell::default().resolved(),
            points: shard.indices(6).map(point).collect(),
            seconds: 1.5,
        }
    }

    #[test]
    fn a_part_file_keeps_every_figure_to_the_bit_and_quotes_its_texts() {
        let p = part(1, 2);
        let text = p.to_csv();
        assert!(text.starts_with("# tamp reach sweep part 1/2\n# grid x=0:0.5:0.1,y=0:0:1\n# bar row\n# cycle_time time\n# cell {"));
        assert!(text.contains("\"bar 3, \"\"level 0\"\": unreachable, at 1,2\""));
        let read = SweepPart::from_csv("p.csv", &text).unwrap();
        assert_eq!(read.points, p.points);
        assert_eq!(read.points[1].1.cycle_time_error, Some(String::new()));
        assert_eq!(read.points[0].1.cycle_time_error, None);
        assert_eq!(
            (read.spec, read.shard, read.cycle_time),
            (p.spec, p.shard, p.cycle_time)
        );
        assert_eq!(read.cell, p.cell);
    }

    #[test]
    fn bad_part_files_name_the_file_the_line_and_what_was_expected() {
        let good = part(2, 3).to_csv();
        let cases: Vec<(String, &str)> = vec![
            (
                "x,y\n1,2\n".to_owned(),
                "p.csv, line 1: expected `# tamp reach sweep part",
            ),
            (
                good.replacen("part 2/3", "part 4/3", 1),
                "line 1: cannot read the shard `4/3`",
            ),
            (
                good.replacen("# bar row", "# bar 9", 1),
                "line 3: bar `9`: expected row or 1 … 3",
            ),
            (
                good.replacen("# cycle_time time", "# cycle_time fast", 1),
                "line 4: cycle_time `fast`",
            ),
            (
                good.replacen("# cell {", "# cell [", 1),
                "line 5: the cell:",
            ),
            (
                good.replacen("\n1,0.1,", "\n2,0.1,", 1),
                "line 7: grid index 2: expected 1",
            ),
            (
                good.replacen("\n1,0.1,", "\n1,0.15,", 1),
                "line 7: x 0.15 m, y 0 m: expected the grid point x 0.1 m",
            ),
            (
                good.replacen("\n1,0.1,0,0,", "\n1,0.1,0,yes,", 1),
                "line 7: workable `yes`",
            ),
            (
                good.lines().take(7).collect::<Vec<_>>().join("\n"),
                "ends before grid index 4",
            ),
        ];
        for (text, want) in cases {
            let e = SweepPart::from_csv("p.csv", &text).unwrap_err().to_string();
            assert!(e.contains(want), "{want}: {e}");
            assert!(e.starts_with("p.csv, line "), "{e}");
        }
    }

    #[test]
    fn parts_of_different_sweeps_or_a_missing_shard_are_refused() {
        let e = |parts: &[SweepPart]| merge(parts).unwrap_err().to_string();
        assert!(e(&[part(1, 2)]).contains("part 2/2 is missing (1 of 2 given)"));
        assert!(e(&[part(1, 2), part(1, 2)]).contains("part 1/2 is given twice"));
        assert!(e(&[part(1, 2), part(2, 3)]).contains("3 shards, not 2"));
        let mut other = part(2, 2);
        other.spec.bar = Some(1);
        assert!(e(&[part(1, 2), other.clone()]).contains("of another sweep"));
        other = part(2, 2);
        other.cell.discs.count = 4;
        assert!(e(&[part(1, 2), other]).contains("another cell"));
        other = part(2, 2);
        other.cycle_time = None;
        assert!(e(&[part(1, 2), other]).contains("cycle_time none, not time"));
        assert!(e(&[]).contains("no part"));
        let merged = merge(&[part(2, 2), part(1, 2)]).unwrap();
        assert_eq!(merged.points.len(), 6);
        assert_eq!(merged.points[3], point(3).1);
        assert_eq!(merged.workable, 4);
        assert_eq!(merged.seconds, 3.0);
    }
}
