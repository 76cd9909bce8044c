//! End-to-end tests of `tamp learn`.

use std::process::Command;

use serde_json::Value;

fn tamp(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .output()
        .expect("runs tamp")
}

fn json(args: &[&str]) -> Value {
    let out = tamp(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn two_discs_json_is_figure_9() {
    let v = json(&["learn", "--discs", "2", "--goal-bar", "2", "--json"]);
    assert_eq!(v["discs"], 2);
    assert_eq!(v["states"], 9);
    assert!(v["episodes"].as_u64().unwrap() >= 1);
    assert!(v["steps"].as_u64().unwrap() >= 48);
    let moves: Vec<(u64, u64)> = v["optimised_moves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| (m[0].as_u64().unwrap(), m[1].as_u64().unwrap()))
        .collect();
    assert_eq!(moves, vec![(1, 3), (1, 2), (3, 2)]);
    // snake_case like the rest of the JSON: statuses and task steps too
    assert_eq!(v["status"], "covered");
    assert_eq!(
        v["program"]["steps"][0],
        serde_json::json!({"move": {"bar": 1, "level": 1, "purpose": "pick"}})
    );
    assert_eq!(v["program"]["steps"][1]["pick"]["disc"], 1);
    // Figure 9, ninth iteration, as printed (two decimals, truncated); rows by the bars of the
    // (small, big) disc; None = −∞ (null in the JSON).
    let n = None;
    let s = Some;
    let figure9: [([u64; 2], [Option<f64>; 6]); 9] = [
        ([1, 1], [s(0.51), s(0.64), n, n, n, n]),
        ([2, 1], [n, s(0.51), s(0.51), s(0.64), n, n]),
        ([2, 3], [n, n, s(0.64), s(0.51), s(0.51), n]),
        ([3, 1], [s(0.8), n, n, n, s(0.51), s(0.51)]),
        ([1, 3], [s(0.51), s(0.51), n, n, n, s(0.8)]),
        ([3, 3], [n, n, n, n, s(0.64), s(0.51)]),
        ([3, 2], [n, n, s(0.64), n, s(0.8), s(1.0)]),
        ([1, 2], [s(1.0), s(0.8), n, s(0.64), n, n]),
        ([2, 2], [s(0.0); 6]),
    ];
    let rows = v["q_matrix"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    for (bars, expected) in figure9 {
        let row = rows
            .iter()
            .find(|r| r["state"] == serde_json::json!(bars))
            .unwrap_or_else(|| panic!("state {bars:?} in q_matrix"));
        let q = row["q"].as_array().unwrap();
        assert_eq!(q.len(), 6);
        for (a, e) in expected.iter().enumerate() {
            match e {
                None => assert!(q[a].is_null(), "{bars:?} action {a}: {}", q[a]),
                Some(x) => {
                    let got = q[a].as_f64().unwrap();
                    assert!((got - x).abs() < 0.005, "{bars:?} action {a}: {got}");
                }
            }
        }
    }
}

#[test]
fn same_seed_same_bytes_and_summary_mentions_the_figures() {
    let args = ["learn", "--discs", "4", "--seed", "3", "--json"];
    let a = tamp(&args);
    let b = tamp(&args);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    let v: Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(v["optimised_moves"].as_array().unwrap().len(), 15);
    assert_eq!(v["q_matrix"].as_array().unwrap().len(), 81);
    let big = json(&["learn", "--discs", "7", "--json"]);
    assert!(
        big.get("q_matrix").is_none(),
        "no Q-matrix by default for n > 6"
    );
    let out = tamp(&["learn", "--discs", "3"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("27 states"), "{text}");
    assert!(text.contains("7 after post-optimisation"), "{text}");
}

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    for (args, message) in [
        (vec!["--discs", "0"], "at least 1"),
        (vec!["--discs", "14"], "at most 13"),
        (vec!["--discs", "3", "--goal-bar", "1"], "must differ"),
        (
            vec!["--discs", "3", "--start-bar", "4"],
            "start bar must be 1, 2 or 3",
        ),
        (
            vec!["--discs", "3", "--goal-bar", "0"],
            "goal bar must be 1, 2 or 3",
        ),
        (
            vec!["--discs", "3", "--gamma", "1"],
            "gamma must lie in (0, 1)",
        ),
        (
            vec!["--discs", "3", "--gamma", "0"],
            "gamma must lie in (0, 1)",
        ),
        (
            vec!["--discs", "3", "--alpha", "0"],
            "alpha must lie in (0, 1]",
        ),
        (
            vec!["--discs", "3", "--alpha", "1.5"],
            "alpha must lie in (0, 1]",
        ),
        (
            vec!["--discs", "3", "--stop", "never"],
            "not a stop criterion",
        ),
        (vec!["--discs", "3", "--stop", "steps:2"], "no plan"),
    ] {
        let mut all = vec!["learn"];
        all.extend(&args);
        let out = tamp(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{args:?}: {err}");
    }
}
