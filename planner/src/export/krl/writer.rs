//! The text of a [`Program`]: `NAME.src`/`NAME.dat` (settings, HOME, the module calls) and one
//! `NAME_Mnn.src`/`.dat` pair per module.

use std::fmt::Write;

use super::program::{Approx, Frame, Program, Step, Target, Wait};

/// A number with `digits` decimals, never `-0`.
pub(crate) fn num(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// An angle with 5 decimals in (−180°, 180°]: −180° (a rounding away from 180°) is 180°.
fn angle(x: f64) -> String {
    num(if x < -180.0 + 0.5e-5 { x + 360.0 } else { x }, 5)
}

/// A FRAME aggregate: mm with 4 decimals, degrees with 5.
pub(crate) fn frame(f: &Frame) -> String {
    format!(
        "X {},Y {},Z {},A {},B {},C {}",
        num(f.xyz[0], 4),
        num(f.xyz[1], 4),
        num(f.xyz[2], 4),
        angle(f.abc[0]),
        angle(f.abc[1]),
        angle(f.abc[2])
    )
}

fn e6axis(q: &[f64; 6]) -> String {
    format!(
        "{{A1 {},A2 {},A3 {},A4 {},A5 {},A6 {},E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}}",
        num(q[0], 4),
        num(q[1], 4),
        num(q[2], 4),
        num(q[3], 4),
        num(q[4], 4),
        num(q[5], 4)
    )
}

fn target(t: &Target) -> (&'static str, String) {
    match t {
        Target::Axis(q) => ("E6AXIS", e6axis(q)),
        Target::Pos { frame: f, s, t } => (
            "E6POS",
            format!(
                "{{{},S {s},T {t},E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}}",
                frame(f)
            ),
        ),
    }
}

const ACCESS: &str = "&ACCESS RVP\n&REL 1\n";

/// The module name of module `k` (0-based) of program `name`: the name cut so that
/// `_Mnn` fits in 24 characters.
pub fn module_name(name: &str, k: usize) -> String {
    let suffix = format!("_M{:02}", k + 1);
    let keep = super::settings::MAX_NAME - suffix.len();
    format!("{}{suffix}", &name[..name.len().min(keep)])
}

/// The values last written in a module (as written), so that each is written again only
/// when its text changes.
#[derive(Default)]
struct Written {
    vel_axis: [Option<String>; 6],
    vel_cp: Option<String>,
    cptp: Option<String>,
    cdis: Option<String>,
}

fn set(src: &mut String, last: &mut Option<String>, name: &str, value: f64, digits: usize) {
    let v = num(value, digits);
    if last.as_deref() != Some(v.as_str()) {
        let _ = writeln!(src, "{name} = {v}");
        *last = Some(v);
    }
}

const VEL_AXIS: [&str; 6] = [
    "$VEL_AXIS[1]",
    "$VEL_AXIS[2]",
    "$VEL_AXIS[3]",
    "$VEL_AXIS[4]",
    "$VEL_AXIS[5]",
    "$VEL_AXIS[6]",
];

fn step_text(src: &mut String, dat: &mut String, w: &mut Written, step: &Step, n: &mut usize) {
    match step {
        Step::Move {
            lin,
            on_line,
            target: t,
            approx,
            vel_axis,
            vel_cp,
        } => {
            *n += 1;
            let (kind, value) = target(t);
            let point = if *on_line { "XL" } else { "XP" };
            let _ = writeln!(dat, "DECL {kind} {point}{n}={value}");
            if *lin {
                set(src, &mut w.vel_cp, "$VEL.CP", *vel_cp, 4);
            } else {
                for (i, v) in vel_axis.iter().enumerate() {
                    set(src, &mut w.vel_axis[i], VEL_AXIS[i], *v, 0);
                }
            }
            let c = match approx {
                Approx::Exact => "",
                Approx::Ptp(c) => {
                    set(src, &mut w.cptp, "$APO.CPTP", *c, 0);
                    " C_PTP"
                }
                Approx::Dis(d) => {
                    set(src, &mut w.cdis, "$APO.CDIS", *d, 2);
                    " C_DIS"
                }
            };
            let _ = writeln!(src, "{} {point}{n}{c}", if *lin { "LIN" } else { "PTP" });
        }
        Step::Gripper {
            output,
            close,
            wait,
        } => {
            let value = if *close { "TRUE" } else { "FALSE" };
            let _ = writeln!(src, "$OUT[{output}] = {value}");
            match wait {
                Wait::Sec(s) => {
                    let _ = writeln!(src, "WAIT SEC {}", num(*s, 3));
                }
                Wait::Input {
                    input,
                    timeout,
                    timer,
                } => {
                    let _ = write!(
                        src,
                        "$TIMER_STOP[{timer}] = TRUE\n$TIMER[{timer}] = -{}\n$TIMER_STOP[{timer}] = FALSE\nWAIT FOR $IN[{input}] OR $TIMER_FLAG[{timer}]\n$TIMER_STOP[{timer}] = TRUE\nIF NOT $IN[{input}] THEN\n HALT\nENDIF\n",
                        (timeout * 1e3).round() as i64
                    );
                }
            }
        }
    }
}

/// Every file of `program`, by name, the main program first; `header` are comment lines (each
/// without its `;`) for the top of the main program.
pub fn render(program: &Program, header: &[String]) -> Vec<(String, String)> {
    let mut out = render_main(program, header);
    out.extend(render_modules(program));
    out
}

/// The main program's two files, `NAME.src` (with the `header` comment lines) and `NAME.dat`:
/// the first two of [`render`].
pub fn render_main(program: &Program, header: &[String]) -> Vec<(String, String)> {
    let name = &program.name;
    let mut main = format!("{ACCESS}DEF {name}( )\n");
    for h in header {
        let _ = writeln!(main, "; {h}");
    }
    main.push_str(";FOLD INI\nBAS(#INITMOV, 0)\n;ENDFOLD\n");
    let l = &program.load;
    let _ = write!(
        main,
        "$BASE = {{{}}}\n$TOOL = {{{}}}\n$LOAD.M = {}\n$LOAD.CM = {{{}}}\n$LOAD.J = {{X {},Y {},Z {}}}\n$ORI_TYPE = #CONSTANT\n$ACC.CP = {}\n",
        frame(&program.base),
        frame(&program.tool),
        num(l.mass, 3),
        frame(&l.center),
        num(l.inertia[0], 6),
        num(l.inertia[1], 6),
        num(l.inertia[2], 6),
        num(program.acc_cp, 3),
    );
    for i in 1..=6 {
        let _ = writeln!(main, "$VEL_AXIS[{i}] = {}", num(program.home_vel, 0));
    }
    main.push_str("PTP XHOME\n");
    let mut main_dat = format!("{ACCESS}DEFDAT {name} PUBLIC\n");
    let _ = writeln!(main_dat, "DECL E6AXIS XHOME={}", e6axis(&program.home));
    for (module, _) in &program.modules {
        let _ = writeln!(main, "{module}( )");
    }
    main.push_str("END\n");
    main_dat.push_str("ENDDAT\n");
    vec![
        (format!("{name}.src"), main),
        (format!("{name}.dat"), main_dat),
    ]
}

/// The modules' files, `NAME_Mnn.src` and `.dat` of each: the files of [`render`] after the
/// main program's (they do not depend on its header).
pub fn render_modules(program: &Program) -> Vec<(String, String)> {
    let name = &program.name;
    let mut files = Vec::new();
    for (module, steps) in &program.modules {
        let mut src = format!("{ACCESS}DEF {module}( )\n; A module of {name}, called from it.\n");
        let mut dat = format!("{ACCESS}DEFDAT {module} PUBLIC\n");
        let mut w = Written::default();
        let mut n = 0;
        for s in steps {
            step_text(&mut src, &mut dat, &mut w, s, &mut n);
        }
        src.push_str("END\n");
        dat.push_str("ENDDAT\n");
        files.push((format!("{module}.src"), src));
        files.push((format!("{module}.dat"), dat));
    }
    files
}
