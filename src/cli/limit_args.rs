//! Command-line overrides of the joint limits, shared by every command that uses limits (`fk`,
//! `ik`, `plan`, `retime`, `reach`).
//!
//! Precedence: an explicit value on the command line replaces the cell's, which replaces the
//! robot file's; a scale on the command line replaces the cell's; the effective limit is the
//! explicit value times the scale. Units are those of the cell file and `tamp retime`'s input:
//! rad, rad/s, rad/s², rad/s³, or degrees with a `deg` suffix on the value (`A1=-90deg:90deg`,
//! `A1=180deg/s`).

use anyhow::{bail, Context};
use clap::{ArgAction, Args};
use planner::cell::Cell;
use planner::pipeline::{Axes, LimitOverride};
use robots::JointLimits;

/// Joint-limit overrides from the command line.
#[derive(Debug, Clone, Default, Args)]
#[command(next_help_heading = "Joint limits (override the cell and the robot file)")]
pub struct LimitArgs {
    /// Position limits `AXIS=MIN:MAX`, comma-separated or repeated, e.g. `A1=-1.5:1.5` [rad] or
    /// `A3=-90deg:120deg`.
    #[arg(
        long,
        value_name = "AXIS=MIN:MAX,…",
        action = ArgAction::Append,
        allow_hyphen_values = true
    )]
    pub position_limit: Vec<String>,
    /// Maximum joint speeds [rad/s, or deg/s with a `deg/s` suffix]: one value for every axis,
    /// six comma-separated (A1 … A6), or `AXIS=V` pairs such as `A1=2,A6=180deg/s`.
    #[arg(
        long,
        value_name = "V|V1,…,V6|AXIS=V,…",
        action = ArgAction::Append,
        allow_hyphen_values = true
    )]
    pub max_velocity: Vec<String>,
    /// Maximum joint accelerations [rad/s², or deg/s² with a `deg/s^2` suffix]: as
    /// `--max-velocity`.
    #[arg(
        long,
        value_name = "A|A1,…,A6|AXIS=A,…",
        action = ArgAction::Append,
        allow_hyphen_values = true
    )]
    pub max_acceleration: Vec<String>,
    /// Maximum joint jerks [rad/s³, or deg/s³ with a `deg/s^3` suffix]: as `--max-velocity`.
    #[arg(
        long,
        value_name = "J|J1,…,J6|AXIS=J,…",
        action = ArgAction::Append,
        allow_hyphen_values = true
    )]
    pub max_jerk: Vec<String>,
    /// Fraction of the maximum joint speeds used (0 < s ≤ 1), applied after the values.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub velocity_scale: Option<f64>,
    /// Fraction of the maximum joint accelerations used (0 < s ≤ 1).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub acceleration_scale: Option<f64>,
    /// Fraction of the maximum joint jerks used (0 < s ≤ 1).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub jerk_scale: Option<f64>,
}

/// One rate quantity: the flag, the field name, the SI unit and the time exponent of its unit.
struct Rate {
    flag: &'static str,
    field: &'static str,
    unit: &'static str,
    power: u8,
}

const VELOCITY: Rate = Rate {
    flag: "--max-velocity",
    field: "max_velocity",
    unit: "rad/s",
    power: 1,
};
const ACCELERATION: Rate = Rate {
    flag: "--max-acceleration",
    field: "max_acceleration",
    unit: "rad/s²",
    power: 2,
};
const JERK: Rate = Rate {
    flag: "--max-jerk",
    field: "max_jerk",
    unit: "rad/s³",
    power: 3,
};

/// Parses one number with an optional angle unit (`rad` or `deg`, followed by `/s`, `/s^2`,
/// `/s²`, `/s2` … as `power` says; `power` 0 for positions), returning radians-based SI.
fn number(text: &str, power: u8, flag: &str, axis: &str) -> anyhow::Result<f64> {
    let t = text.trim();
    // The unit starts at the first letter other than an exponent's `e`, if it reads rad or deg
    // ("nan" and "inf" stay numbers and fail the finiteness check below).
    let (num, unit) = match t.find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E') {
        Some(i) if t[i..].starts_with("deg") || t[i..].starts_with("rad") => t.split_at(i),
        _ => (t, ""),
    };
    let value: f64 = num
        .trim()
        .parse()
        .with_context(|| format!("{flag}: {axis} `{t}` is not a number"))?;
    let unit = unit.trim();
    let factor = if unit.is_empty() {
        1.0
    } else {
        let (angle, rest) = if let Some(r) = unit.strip_prefix("deg") {
            (1f64.to_radians(), r)
        } else if let Some(r) = unit.strip_prefix("rad") {
            (1.0, r)
        } else {
            bail!("{flag}: {axis} `{t}`: unknown unit `{unit}` (expected rad or deg)");
        };
        let ok = match power {
            0 => rest.is_empty(),
            1 => rest.is_empty() || rest == "/s",
            p => {
                let sup = if p == 2 { "²" } else { "³" };
                rest.is_empty()
                    || rest == format!("/s^{p}")
                    || rest == format!("/s{p}")
                    || rest == format!("/s{sup}")
            }
        };
        if !ok {
            let expected = match power {
                0 => "deg or rad".to_owned(),
                1 => "deg/s or rad/s".to_owned(),
                p => format!("deg/s^{p} or rad/s^{p}"),
            };
            bail!("{flag}: {axis} `{t}`: unknown unit `{unit}` (expected {expected})");
        }
        angle
    };
    if !value.is_finite() {
        bail!("{flag}: {axis} `{t}` is not a finite number");
    }
    Ok(value * factor)
}

/// The axis index of `A1` … `A6` (case-insensitive).
fn axis_index(name: &str, flag: &str, item: &str) -> anyhow::Result<usize> {
    let n = name.trim();
    let index = n
        .strip_prefix(['A', 'a'])
        .and_then(|d| d.parse::<usize>().ok())
        .filter(|i| (1..=6).contains(i));
    match index {
        Some(i) => Ok(i - 1),
        None => bail!("{flag}: unknown axis `{n}` in `{item}` (expected A1 … A6)"),
    }
}

/// Parses the values of one rate flag into `out`, checking each is finite and positive.
fn parse_rate(given: &[String], rate: &Rate, out: &mut Axes) -> anyhow::Result<()> {
    for text in given {
        let items: Vec<&str> = text.split(',').map(str::trim).collect();
        let named = items.iter().filter(|s| s.contains('=')).count();
        if named != 0 && named != items.len() {
            bail!(
                "{}: `{text}` mixes `AXIS=V` pairs and plain values (give 1 value, 6 values or AXIS=V pairs)",
                rate.flag
            );
        }
        let mut set = |i: usize, v: f64, t: &str| -> anyhow::Result<()> {
            if v <= 0.0 {
                bail!(
                    "{}: A{} {} {v} {} (`{t}`): expected a finite positive number",
                    rate.flag,
                    i + 1,
                    rate.field,
                    rate.unit
                );
            }
            out[i] = Some(v);
            Ok(())
        };
        if named > 0 {
            for item in &items {
                let (axis, value) = item.split_once('=').unwrap_or((item, ""));
                let i = axis_index(axis, rate.flag, item)?;
                let v = number(value, rate.power, rate.flag, &format!("A{}", i + 1))?;
                set(i, v, item)?;
            }
        } else {
            match items.len() {
                1 => {
                    let v = number(items[0], rate.power, rate.flag, "all axes")?;
                    for i in 0..6 {
                        set(i, v, items[0])?;
                    }
                }
                6 => {
                    for (i, item) in items.iter().enumerate() {
                        let v = number(item, rate.power, rate.flag, &format!("A{}", i + 1))?;
                        set(i, v, item)?;
                    }
                }
                n => bail!(
                    "{}: expected 1 or 6 values (one per axis) or AXIS=V pairs, got {n} in `{text}`",
                    rate.flag
                ),
            }
        }
    }
    Ok(())
}

fn parse_scale(flag: &str, value: Option<f64>) -> anyhow::Result<Option<f64>> {
    match value {
        Some(s) if !(s.is_finite() && s > 0.0 && s <= 1.0) => {
            bail!("{flag} {s}: expected a fraction 0 < s ≤ 1")
        }
        other => Ok(other),
    }
}

impl LimitArgs {
    /// Parses and validates the flags.
    ///
    /// # Errors
    /// A message naming the flag, the axis and the value: unknown axes, values that are not
    /// finite or not positive, MIN ≥ MAX, scales outside (0, 1].
    pub fn parse(&self) -> anyhow::Result<LimitOverride> {
        let mut o = LimitOverride::default();
        let flag = "--position-limit";
        for text in &self.position_limit {
            for item in text.split(',').map(str::trim) {
                let Some((axis, range)) = item.split_once('=') else {
                    bail!("{flag}: `{item}` is not AXIS=MIN:MAX (e.g. A1=-1.5:1.5)");
                };
                let i = axis_index(axis, flag, item)?;
                let name = format!("A{}", i + 1);
                let Some((lo, hi)) = range.split_once(':') else {
                    bail!("{flag}: {name} `{range}` is not MIN:MAX (e.g. A1=-1.5:1.5)");
                };
                let (lo, hi) = (number(lo, 0, flag, &name)?, number(hi, 0, flag, &name)?);
                if lo >= hi {
                    bail!("{flag}: {name} = {range}: expected MIN < MAX, got {lo} rad ≥ {hi} rad");
                }
                o.lower[i] = Some(lo);
                o.upper[i] = Some(hi);
            }
        }
        parse_rate(&self.max_velocity, &VELOCITY, &mut o.max_velocity)?;
        parse_rate(
            &self.max_acceleration,
            &ACCELERATION,
            &mut o.max_acceleration,
        )?;
        parse_rate(&self.max_jerk, &JERK, &mut o.max_jerk)?;
        o.velocity_scale = parse_scale("--velocity-scale", self.velocity_scale)?;
        o.acceleration_scale = parse_scale("--acceleration-scale", self.acceleration_scale)?;
        o.jerk_scale = parse_scale("--jerk-scale", self.jerk_scale)?;
        Ok(o)
    }

    /// Applies the flags to limits that have no scale of their own (a robot file's, or a
    /// retime input's): values replace, then the scales multiply ([`LimitOverride::apply`]).
    ///
    /// # Errors
    /// As [`LimitArgs::parse`], and when a narrowed range leaves a lower limit at or above the
    /// upper one.
    pub fn apply(&self, limits: &mut JointLimits) -> anyhow::Result<()> {
        let o = self.parse()?;
        if o.is_empty() {
            return Ok(());
        }
        o.apply(limits)
            .context("the joint limits after the command-line overrides")
    }

    /// Writes the flags into the cell's limit overrides, on top of the cell's own values and
    /// the robot file's ([`LimitOverride::apply_to_cell`]).
    ///
    /// # Errors
    /// As [`LimitArgs::parse`], when the cell's robot does not load, and when the cell's limits
    /// are no longer valid.
    pub fn apply_to_cell(&self, cell: &mut Cell) -> anyhow::Result<()> {
        self.parse()?
            .apply_to_cell(cell)
            .context("the cell's limits after the command-line overrides")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(f: impl FnOnce(&mut LimitArgs)) -> LimitArgs {
        let mut a = LimitArgs::default();
        f(&mut a);
        a
    }

    #[test]
    fn values_units_and_axes_parse() {
        let o = args(|a| {
            a.position_limit = vec!["A1=-90deg:90deg,a3=-1:2".into()];
            a.max_velocity = vec!["A6=180deg/s".into(), "A2=1.5".into()];
            a.max_acceleration = vec!["1,2,3,4,5,6".into()];
            a.max_jerk = vec!["90deg/s^3".into()];
            a.velocity_scale = Some(0.5);
        })
        .parse()
        .unwrap();
        assert!((o.lower[0].unwrap() + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!((o.lower[2], o.upper[2]), (Some(-1.0), Some(2.0)));
        assert_eq!(o.lower[1], None);
        assert!((o.max_velocity[5].unwrap() - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(o.max_velocity[1], Some(1.5));
        assert_eq!(o.max_velocity[0], None);
        assert_eq!(o.max_acceleration[3], Some(4.0));
        assert!(o
            .max_jerk
            .iter()
            .all(|j| (j.unwrap() - 90f64.to_radians()).abs() < 1e-15));
        assert_eq!(o.velocity_scale, Some(0.5));
    }

    #[test]
    fn bad_values_name_the_axis_and_the_value() {
        let cases: [(LimitArgs, &str); 9] = [
            (
                args(|a| a.max_velocity = vec!["A7=1".into()]),
                "unknown axis `A7`",
            ),
            (
                args(|a| a.max_velocity = vec!["A2=-1".into()]),
                "A2 max_velocity -1",
            ),
            (
                args(|a| a.max_jerk = vec!["A4=nan".into()]),
                "A4 `nan` is not a finite",
            ),
            (
                args(|a| a.max_jerk = vec!["A4=inf".into()]),
                "A4 `inf` is not a finite",
            ),
            (
                args(|a| a.max_acceleration = vec!["1,2".into()]),
                "expected 1 or 6",
            ),
            (
                args(|a| a.max_velocity = vec!["A1=2deg/s^2".into()]),
                "unknown unit",
            ),
            (
                args(|a| a.position_limit = vec!["A3=1:0.5".into()]),
                "A3 = 1:0.5",
            ),
            (
                args(|a| a.position_limit = vec!["A3=1".into()]),
                "A3 `1` is not MIN:MAX",
            ),
            (
                args(|a| a.velocity_scale = Some(1.5)),
                "--velocity-scale 1.5",
            ),
        ];
        for (a, expect) in cases {
            let e = format!("{:#}", a.parse().unwrap_err());
            assert!(e.contains(expect), "expected {expect:?} in {e:?}");
        }
    }
}
