//! `trajectory.csv`: one row per sample, for streaming (e.g. over RSI at the sample period):
//! time, positions, velocities, accelerations, jerks (URDF joint values: rad, rad/s, rad/s²,
//! rad/s³) and the gripper state (1 = closed on a disc).

use super::{EventKind, PlanOutput};

/// The text of `trajectory.csv`.
pub fn render(plan: &PlanOutput) -> String {
    let names = &plan.joint_names;
    // (ASCII bytes, one check at the end)
    let mut out: Vec<u8> = Vec::with_capacity(340 * plan.points.len() + 200);
    out.extend_from_slice(b"time");
    for prefix in ["pos", "vel", "acc", "jrk"] {
        for n in names {
            out.push(b',');
            out.extend_from_slice(prefix.as_bytes());
            out.push(b'_');
            out.extend_from_slice(n.as_bytes());
        }
    }
    out.extend_from_slice(b",gripper_closed\n");
    let mut events = plan.events.iter().peekable();
    let mut closed = false;
    for p in &plan.points {
        while let Some(e) = events.next_if(|e| e.time <= p.time + 1e-12) {
            closed = e.kind == EventKind::Pick;
        }
        // (written in place: no string per value; a value that rounds to −0 is written 0)
        push_fixed(&mut out, p.time, 6);
        for values in [&p.positions, &p.velocities, &p.accelerations, &p.jerks] {
            for &v in values {
                out.push(b',');
                push_fixed(&mut out, v, 9);
            }
        }
        out.extend_from_slice(if closed { b",1\n" } else { b",0\n" });
    }
    String::from_utf8(out).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

/// Writes `v` with `decimals` (at most 9) decimals as `format!("{v:.decimals$}")` does (the
/// exact value rounded half to even), except that a value rounding to zero has no sign: for
/// a finite value below 1e9 in magnitude from its bits in integers (the standard formatting
/// took most of the writing), else through the standard formatting.
fn push_fixed(out: &mut Vec<u8>, v: f64, decimals: usize) {
    const SCALES: [u64; 10] = [
        1,
        10,
        100,
        1_000,
        10_000,
        100_000,
        1_000_000,
        10_000_000,
        100_000_000,
        1_000_000_000,
    ];
    debug_assert!(decimals <= 9);
    let decimals = decimals.min(9);
    if v.is_nan() || v.abs() >= 1e9 {
        // (not zero)
        out.extend_from_slice(format!("{v:.decimals$}").as_bytes());
        return;
    }
    let scale = SCALES[decimals];
    // v = ±m · 2^e with m below 2^53, e below −22 (|v| < 2^30): v · 10^d = m · 10^d / 2^−e
    let bits = v.to_bits();
    let (exponent, fraction) = (((bits >> 52) & 0x7ff) as i32, bits & ((1 << 52) - 1));
    let (m, e) = match exponent {
        0 => (fraction, -1074),
        _ => (fraction | 1 << 52, exponent - 1075),
    };
    let x = u128::from(m) * u128::from(scale); // below 2^83
    let shift = -e;
    let n = if shift > 100 {
        0 // below half a unit
    } else {
        let q = x >> shift;
        let rest = x - (q << shift);
        let half = 1u128 << (shift - 1);
        q + u128::from(rest > half || (rest == half && q & 1 == 1))
    };
    // below 10^18: in 64 bits; the digits from the last
    let n = n as u64;
    let (mut whole, mut part) = (n / scale, n % scale);
    let mut text = [0u8; 32];
    let mut at = text.len();
    if decimals > 0 {
        for _ in 0..decimals {
            at -= 1;
            text[at] = b'0' + (part % 10) as u8;
            part /= 10;
        }
        at -= 1;
        text[at] = b'.';
    }
    loop {
        at -= 1;
        text[at] = b'0' + (whole % 10) as u8;
        whole /= 10;
        if whole == 0 {
            break;
        }
    }
    if bits >> 63 == 1 && n != 0 {
        at -= 1;
        text[at] = b'-';
    }
    out.extend_from_slice(&text[at..]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_values_are_written_as_the_standard_formatting_writes_them() {
        let standard = |v: f64, d: usize| {
            let s = format!("{v:.d$}");
            match s.strip_prefix('-') {
                Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
                _ => s,
            }
        };
        // ties (0.0009765625 = 2^-10 is 976562.5 units of 1e-9), halves, signs, zeros, the
        // largest and smallest, the fallback's range
        let mut values = vec![
            0.0,
            -0.0,
            2f64.powi(-10),
            -2f64.powi(-10),
            3.0 * 2f64.powi(-10),
            0.5,
            2.5e-7,
            5e-10,
            -5e-10,
            4e-10,
            -4e-10,
            1e-9,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            999_999_999.999_999_9,
            1e9,
            -1e9,
            123_456_789_012.5,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
            95.520602280,
            -24.208340457,
        ];
        // and many bit patterns (a fixed linear congruential sequence) of every magnitude
        let mut state: u64 = 0x2545_f491_4f6c_dd1d;
        for _ in 0..100_000 {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let scale = 10f64.powi((state >> 59) as i32 - 12);
            values.push(f64::from_bits(state >> 1) % 1.0 * scale);
            values.push(f64::from_bits(state));
            // a multiple of 2^-k near a tie
            values.push(((state >> 20) as f64) * 2f64.powi(-((state % 40) as i32) - 10));
        }
        for v in values {
            for d in [6, 9] {
                let mut out = Vec::new();
                push_fixed(&mut out, v, d);
                assert_eq!(out, standard(v, d).as_bytes(), "{v:e} with {d} decimals");
            }
        }
    }
    use crate::export::tests::sample_plan;

    #[test]
    fn one_row_per_sample_with_gripper_state() {
        let plan = sample_plan();
        let text = render(&plan);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), plan.points.len() + 1);
        assert!(lines[0].starts_with("time,pos_a1,"));
        assert_eq!(lines[0].split(',').count(), 1 + 24 + 1);
        assert!(lines[1].starts_with("0.000000,0.000000000,-1.500000000,"));
        // pick at 0.2 s, place at 0.8 s
        assert!(lines[2].ends_with(",0") && lines[3].ends_with(",1"));
        assert!(lines[8].ends_with(",1") && lines[9].ends_with(",0"));
    }
}
