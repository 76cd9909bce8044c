//! `tamp completions bash|zsh|fish`: a completion script naming every subcommand.

use std::process::Command;

fn completions(shell: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(["completions", shell])
        .output()
        .expect("tamp runs")
}

#[test]
fn every_shell_gets_a_script_with_the_subcommands_and_their_options() {
    for (shell, marker) in [
        ("bash", "complete -F _tamp"),
        ("zsh", "#compdef tamp"),
        ("fish", "complete -c tamp"),
    ] {
        let out = completions(shell);
        assert!(out.status.success(), "{shell}");
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains(marker), "{shell}: {marker}");
        for word in [
            "plan",
            "reach",
            "retime",
            "completions",
            "--ros2",
            "--timing",
        ] {
            // fish names a long option `-l NAME`
            let fish = word
                .strip_prefix("--")
                .is_some_and(|long| shell == "fish" && text.contains(&format!("-l {long} ")));
            assert!(text.contains(word) || fish, "{shell} script names {word}");
        }
    }
}

#[test]
fn an_unknown_shell_is_refused_with_exit_code_2() {
    let out = completions("powershell-9");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("bash") && err.contains("fish"), "{err}");
}
