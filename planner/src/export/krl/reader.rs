//! Reads back the subset of KRL that [`super::writer`] emits into a [`Program`], refusing any
//! line it does not know: what the checker checks is what the files say.

use std::collections::HashMap;

use super::program::{Approx, Frame, Load, Program, Step, Target, Wait};

/// A line the reader does not accept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file} line {line}: {message}")]
pub struct ReadError {
    /// The file.
    pub file: String,
    /// The line (1-based; 0: the whole file).
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// The named fields of an aggregate `{A1 0.0,A2 1.0,...}` in order, none twice (an aggregate
/// has at most 14: a scan is cheaper than a map).
fn aggregate(text: &str) -> Option<Vec<(&str, &str)>> {
    let inner = text.trim().strip_prefix('{')?.strip_suffix('}')?;
    let fields = inner
        .split(',')
        .map(|f| {
            let (k, v) = f.trim().split_once(' ')?;
            Some((k, v.trim()))
        })
        .collect::<Option<Vec<_>>>()?;
    if (1..fields.len()).any(|i| fields[..i].iter().any(|f| f.0 == fields[i].0)) {
        return None;
    }
    Some(fields)
}

/// The values of `keys` among `fields`, each finite.
fn values(fields: &[(&str, &str)], keys: &[&str]) -> Option<Vec<f64>> {
    keys.iter()
        .map(|k| {
            let (_, v) = fields.iter().find(|f| f.0 == *k)?;
            v.parse::<f64>().ok().filter(|v| v.is_finite())
        })
        .collect()
}

fn numbers(text: &str, keys: &[&str]) -> Option<Vec<f64>> {
    values(&aggregate(text)?, keys)
}

fn frame(text: &str) -> Option<Frame> {
    let fields = aggregate(text)?;
    let v = values(&fields, &["X", "Y", "Z", "A", "B", "C"])?;
    (fields.len() == 6).then(|| Frame {
        xyz: [v[0], v[1], v[2]],
        abc: [v[3], v[4], v[5]],
    })
}

const EXTERNAL: [&str; 6] = ["E1", "E2", "E3", "E4", "E5", "E6"];

fn target(kind: &str, text: &str) -> Option<Target> {
    let fields = aggregate(text)?;
    let ext = values(&fields, &EXTERNAL)?;
    if ext.iter().any(|e| *e != 0.0) {
        return None;
    }
    match kind {
        "E6AXIS" => {
            let v = values(&fields, &["A1", "A2", "A3", "A4", "A5", "A6"])?;
            (fields.len() == 12).then(|| Target::Axis([v[0], v[1], v[2], v[3], v[4], v[5]]))
        }
        "E6POS" => {
            let v = values(&fields, &["X", "Y", "Z", "A", "B", "C", "S", "T"])?;
            let int = |x: f64| (x.fract() == 0.0 && (0.0..=63.0).contains(&x)).then_some(x as u32);
            (fields.len() == 14).then_some(Target::Pos {
                frame: Frame {
                    xyz: [v[0], v[1], v[2]],
                    abc: [v[3], v[4], v[5]],
                },
                s: int(v[6])?,
                t: int(v[7])?,
            })
        }
        _ => None,
    }
}

/// A data list: its points by name.
fn read_dat(file: &str, text: &str, name: &str) -> Result<HashMap<String, Target>, ReadError> {
    let err = |line: usize, message: String| ReadError {
        file: file.into(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    let head: Vec<&str> = lines.by_ref().take(3).map(|(_, l)| l).collect();
    if head != ["&ACCESS RVP", "&REL 1", &format!("DEFDAT {name} PUBLIC")] {
        return Err(err(1, format!("expected the header of data list {name}")));
    }
    let mut points = HashMap::new();
    let mut ended = false;
    for (i, line) in lines {
        let l = line.trim();
        if ended {
            return Err(err(i + 1, "text after ENDDAT".into()));
        }
        if l.starts_with(';') {
            continue;
        }
        if l == "ENDDAT" {
            ended = true;
            continue;
        }
        let parsed = l.strip_prefix("DECL ").and_then(|rest| {
            let (kind, rest) = rest.split_once(' ')?;
            let (pname, value) = rest.split_once('=')?;
            Some((pname.to_string(), target(kind, value)?))
        });
        match parsed {
            Some((p, t)) if !points.contains_key(&p) => {
                points.insert(p, t);
            }
            _ => return Err(err(i + 1, format!("not a point declaration: {l:?}"))),
        }
    }
    if !ended {
        return Err(err(0, "no ENDDAT".into()));
    }
    Ok(points)
}

/// The values of the system variables while reading.
#[derive(Debug, Clone, Default)]
struct State {
    vel_axis: [Option<f64>; 6],
    vel_cp: Option<f64>,
    cptp: Option<f64>,
    cdis: Option<f64>,
}

fn value(v: &str) -> Option<f64> {
    v.parse::<f64>().ok().filter(|x| x.is_finite())
}

/// Reads one module's body into steps.
fn read_module(
    file: &str,
    text: &str,
    name: &str,
    points: &HashMap<String, Target>,
) -> Result<Vec<Step>, ReadError> {
    let err = |line: usize, message: String| ReadError {
        file: file.into(),
        line,
        message,
    };
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 4 || lines[..3] != ["&ACCESS RVP", "&REL 1", &format!("DEF {name}( )")] {
        return Err(err(1, format!("expected the header of module {name}")));
    }
    if lines.last() != Some(&"END") {
        return Err(err(lines.len(), "expected END".into()));
    }
    let mut st = State::default();
    let mut steps = Vec::new();
    let mut i = 3;
    while i < lines.len() - 1 {
        let l = lines[i].trim();
        let at = i + 1;
        i += 1;
        if l.starts_with(';') {
            continue;
        }
        let bad = || err(at, format!("unexpected: {l:?}"));
        if let Some((lhs, rhs)) = l.split_once(" = ") {
            if let Some(out) = lhs.strip_prefix("$OUT[").and_then(|r| r.strip_suffix(']')) {
                let output: u32 = out.parse().map_err(|_| bad())?;
                let close = match rhs {
                    "TRUE" => true,
                    "FALSE" => false,
                    _ => return Err(bad()),
                };
                let (wait, used) = read_wait(&lines[i..]).ok_or_else(|| {
                    err(
                        at + 1,
                        "expected WAIT SEC or the input wait after $OUT".into(),
                    )
                })?;
                i += used;
                steps.push(Step::Gripper {
                    output,
                    close,
                    wait,
                });
                continue;
            }
            let v = value(rhs).ok_or_else(bad)?;
            let slot = match lhs {
                "$VEL.CP" => &mut st.vel_cp,
                "$APO.CPTP" => &mut st.cptp,
                "$APO.CDIS" => &mut st.cdis,
                _ => {
                    let k = lhs
                        .strip_prefix("$VEL_AXIS[")
                        .and_then(|r| r.strip_suffix(']'))
                        .and_then(|k| k.parse::<usize>().ok())
                        .filter(|k| (1..=6).contains(k))
                        .ok_or_else(bad)?;
                    &mut st.vel_axis[k - 1]
                }
            };
            *slot = Some(v);
            continue;
        }
        steps.push(read_motion(file, at, l, &st, points)?);
    }
    Ok(steps)
}

/// A motion line (`PTP XPn`, `LIN XPn C_DIS`, …) at line `at` of `file`, with the system
/// variables set before it.
fn read_motion(
    file: &str,
    at: usize,
    l: &str,
    st: &State,
    points: &HashMap<String, Target>,
) -> Result<Step, ReadError> {
    let err = |line: usize, message: String| ReadError {
        file: file.into(),
        line,
        message,
    };
    let bad = || err(at, format!("unexpected: {l:?}"));
    let mut words = l.split(' ');
    let (kind, point, approx) = (words.next(), words.next(), words.next());
    if words.next().is_some() {
        return Err(bad());
    }
    let lin = match kind {
        Some("LIN") => true,
        Some("PTP") => false,
        _ => return Err(bad()),
    };
    let target = *point
        .and_then(|p| points.get(p))
        .ok_or_else(|| err(at, format!("no point {point:?} in the data list")))?;
    let unset = |what: &str| err(at, format!("{what} is not set before this motion"));
    let approx = match (lin, approx) {
        (_, None) => Approx::Exact,
        (false, Some("C_PTP")) => Approx::Ptp(st.cptp.ok_or_else(|| unset("$APO.CPTP"))?),
        (true, Some("C_DIS")) => Approx::Dis(st.cdis.ok_or_else(|| unset("$APO.CDIS"))?),
        _ => return Err(bad()),
    };
    let on_line = point.is_some_and(|p| p.starts_with("XL"));
    if on_line && (lin || approx != Approx::Exact) {
        return Err(err(
            at,
            "a line's segment (XLn) is an exact-stop PTP".into(),
        ));
    }
    if lin != matches!(target, Target::Pos { .. }) {
        return Err(err(
            at,
            "LIN needs an E6POS point, PTP an E6AXIS point".into(),
        ));
    }
    let mut vel_axis = [0.0; 6];
    if !lin {
        for (k, v) in vel_axis.iter_mut().enumerate() {
            *v = st.vel_axis[k].ok_or_else(|| unset("$VEL_AXIS"))?;
        }
    }
    let vel_cp = if lin {
        st.vel_cp.ok_or_else(|| unset("$VEL.CP"))?
    } else {
        0.0
    };
    Ok(Step::Move {
        lin,
        on_line,
        target,
        approx,
        vel_axis,
        vel_cp,
    })
}

/// The wait after a gripper output and how many lines it takes.
fn read_wait(lines: &[&str]) -> Option<(Wait, usize)> {
    let first = lines.first()?.trim();
    if let Some(s) = first.strip_prefix("WAIT SEC ") {
        return Some((Wait::Sec(value(s)?), 1));
    }
    let t = first
        .strip_prefix("$TIMER_STOP[")?
        .strip_suffix("] = TRUE")?
        .parse::<u32>()
        .ok()?;
    let ms = lines
        .get(1)?
        .trim()
        .strip_prefix(&format!("$TIMER[{t}] = -"))?
        .parse::<u32>()
        .ok()?;
    let wait = lines.get(3)?.trim();
    let input = wait
        .strip_prefix("WAIT FOR $IN[")?
        .strip_suffix(&format!("] OR $TIMER_FLAG[{t}]"))?
        .parse::<u32>()
        .ok()?;
    let expected = [
        format!("$TIMER_STOP[{t}] = FALSE"),
        format!("$TIMER_STOP[{t}] = TRUE"),
        format!("IF NOT $IN[{input}] THEN"),
        "HALT".into(),
        "ENDIF".into(),
    ];
    let got = [2, 4, 5, 6, 7].map(|k| lines.get(k).map(|l| l.trim()));
    (got.iter()
        .zip(&expected)
        .all(|(g, e)| *g == Some(e.as_str())))
    .then_some((
        Wait::Input {
            input,
            timeout: f64::from(ms) * 1e-3,
            timer: t,
        },
        8,
    ))
}

/// Reads the program `name` from `files` (file name → text): the main program, then every
/// module it calls, in order.
///
/// # Errors
/// [`ReadError`] naming the file and line of the first thing it does not accept.
pub fn read(files: &[(String, String)], name: &str) -> Result<Program, ReadError> {
    read_reusing(files, name, None)
}

/// The text of file `f` among `files`.
fn text_of<'a>(files: &'a [(String, String)], f: &str) -> Option<&'a str> {
    files.iter().find(|(n, _)| n == f).map(|(_, t)| t.as_str())
}

/// [`read`], given files read before and what they read as (`before`: the files and
/// `read(files)` of them): a module whose `.src` and `.dat` are the same text as there reads
/// as it did (the reader is a function of the text), and is not parsed again.
///
/// # Errors
/// As [`read`].
pub fn read_reusing(
    files: &[(String, String)],
    name: &str,
    before: Option<(&[(String, String)], &Program)>,
) -> Result<Program, ReadError> {
    let get = |f: &str| {
        text_of(files, f).ok_or_else(|| ReadError {
            file: f.into(),
            line: 0,
            message: "missing".into(),
        })
    };
    // the steps a module read as before, when its two files are the same text
    let read_before = |module: &str, src: &str, dat: &str| -> Option<Vec<Step>> {
        let (old, program) = before?;
        let same = |f: String, t: &str| text_of(old, &f) == Some(t);
        if !(same(format!("{module}.src"), src) && same(format!("{module}.dat"), dat)) {
            return None;
        }
        let (_, steps) = program.modules.iter().find(|(m, _)| m == module)?;
        Some(steps.clone())
    };
    let src_name = format!("{name}.src");
    let src = get(&src_name)?;
    let dat = read_dat(&format!("{name}.dat"), get(&format!("{name}.dat"))?, name)?;
    let err = |line: usize, message: String| ReadError {
        file: src_name.clone(),
        line,
        message,
    };
    let lines: Vec<&str> = src.lines().collect();
    if lines.len() < 3 || lines[..3] != ["&ACCESS RVP", "&REL 1", &format!("DEF {name}( )")] {
        return Err(err(1, "expected the program header".into()));
    }
    let body: Vec<(usize, &str)> = lines
        .iter()
        .enumerate()
        .skip(3)
        .filter(|(_, l)| !l.starts_with(';') || l.starts_with(";FOLD") || l.starts_with(";ENDFOLD"))
        .map(|(i, l)| (i + 1, l.trim()))
        .collect();
    let expect = |k: usize, prefix: &str| -> Result<&str, ReadError> {
        let (at, l) = body.get(k).copied().unwrap_or((lines.len(), ""));
        l.strip_prefix(prefix)
            .ok_or_else(|| err(at, format!("expected {prefix:?}, found {l:?}")))
    };
    let at = |k: usize| body.get(k).map(|b| b.0).unwrap_or(lines.len());
    expect(0, ";FOLD INI")?;
    expect(1, "BAS(#INITMOV, 0)")?;
    expect(2, ";ENDFOLD")?;
    let base = frame_of(expect(3, "$BASE = ")?).ok_or_else(|| err(at(3), "bad $BASE".into()))?;
    let tool = frame_of(expect(4, "$TOOL = ")?).ok_or_else(|| err(at(4), "bad $TOOL".into()))?;
    let mass = value(expect(5, "$LOAD.M = ")?).ok_or_else(|| err(at(5), "bad $LOAD.M".into()))?;
    let center =
        frame_of(expect(6, "$LOAD.CM = ")?).ok_or_else(|| err(at(6), "bad $LOAD.CM".into()))?;
    let j = numbers(expect(7, "$LOAD.J = ")?, &["X", "Y", "Z"])
        .ok_or_else(|| err(at(7), "bad $LOAD.J".into()))?;
    expect(8, "$ORI_TYPE = #CONSTANT")?;
    let acc_cp = value(expect(9, "$ACC.CP = ")?).ok_or_else(|| err(at(9), "bad $ACC.CP".into()))?;
    let mut home_vel = None;
    for k in 0..6 {
        let v = value(expect(10 + k, &format!("$VEL_AXIS[{}] = ", k + 1))?)
            .ok_or_else(|| err(at(10 + k), "bad $VEL_AXIS".into()))?;
        if home_vel.is_some_and(|h| h != v) {
            return Err(err(
                at(10 + k),
                "the HOME motion's axis speeds differ".into(),
            ));
        }
        home_vel = Some(v);
    }
    expect(16, "PTP XHOME")?;
    let home = match dat.get("XHOME") {
        Some(Target::Axis(q)) => *q,
        _ => return Err(err(at(16), "no E6AXIS XHOME in the data list".into())),
    };
    let mut modules = Vec::new();
    let mut k = 17;
    while let Some(&(line, l)) = body.get(k) {
        if l == "END" && k + 1 == body.len() {
            break;
        }
        let module = l
            .strip_suffix("( )")
            .filter(|m| super::settings::is_krl_name(m, super::settings::MAX_NAME))
            .ok_or_else(|| err(line, format!("expected a module call, found {l:?}")))?;
        let file = format!("{module}.src");
        let dat_file = format!("{module}.dat");
        let dat = get(&dat_file)?;
        let reused = text_of(files, &file).and_then(|src| read_before(module, src, dat));
        let steps = match reused {
            Some(steps) => steps,
            None => {
                let points = read_dat(&dat_file, dat, module)?;
                read_module(&file, get(&file)?, module, &points)?
            }
        };
        modules.push((module.to_string(), steps));
        k += 1;
    }
    if body.last().map(|b| b.1) != Some("END") {
        return Err(err(lines.len(), "expected END".into()));
    }
    Ok(Program {
        name: name.into(),
        base,
        tool,
        load: Load {
            mass,
            center,
            inertia: [j[0], j[1], j[2]],
        },
        acc_cp,
        home,
        home_vel: home_vel.unwrap_or(0.0),
        modules,
    })
}

fn frame_of(text: &str) -> Option<Frame> {
    frame(text)
}
