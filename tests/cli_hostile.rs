//! No command-line value can panic or hang `survfuse`: every value-taking flag of the offline
//! verbs, given hostile values (negative, NaN, ±inf, 1e300, denormals, empty, a 2⁶⁴ integer,
//! text) and random ones (proptest), either runs (exit 0, or 3 for lost data) or fails with
//! exit 1 and an error that names the flag; an unknown flag is named too. The verbs run on
//! the smoke scenario (a few seconds each at most); the DDS ones are covered by
//! `tests/params.rs` through their node parameters.

mod common;

use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;
use std::time::Duration;

use proptest::prelude::*;

/// The smoke feed, simulated once.
fn smoke() -> &'static Path {
    static DIR: OnceLock<std::path::PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = common::scratch("cli-hostile");
        common::simulate(&dir, "smoke")
    })
}

/// Each verb: its arguments on the smoke feed, and its value-taking flags.
fn verbs(sim: &Path, out: &Path) -> Vec<(&'static str, Vec<String>, Vec<&'static str>)> {
    let s = |p: &Path| p.display().to_string();
    let ast = s(&sim.join("asterix.ast"));
    vec![
        (
            "decode",
            vec![ast.clone(), "--format".into(), "summary".into()],
            vec!["--category", "--port", "--idle-timeout", "--count"],
        ),
        (
            "simulate",
            vec![
                "--scenario".into(),
                "smoke".into(),
                "--out".into(),
                s(&out.join("sim")),
            ],
            vec!["--seed", "--duration-s"],
        ),
        (
            "estimate",
            vec!["--input".into(), ast.clone()],
            vec!["--port", "--adsb-bias"],
        ),
        (
            "eval",
            vec!["--input".into(), ast.clone()],
            vec![
                "--port",
                "--reference-sigma-accel",
                "--tracks-period",
                "--max-section-s",
            ],
        ),
        (
            "montecarlo",
            vec![
                "--scenario".into(),
                "smoke".into(),
                "--runs".into(),
                "2".into(),
            ],
            vec!["--runs", "--first-seed", "--min-coverage-s", "--threads"],
        ),
        (
            "viz",
            vec![ast, "--rrd".into(), s(&out.join("v.rrd"))],
            vec!["--trail-secs"],
        ),
    ]
}

const HOSTILE: &[&str] = &[
    "-1",
    "NaN",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "0",
    "-0",
    "5e-324",
    // found by the random variant: `eval --tracks-period` this small never ended
    "1.0197904472673695e-205",
    "",
    "18446744073709551616",
    "abc",
];

/// Runs `survfuse VERB ARGS FLAG=VALUE`; fails the case on a panic, a signal, a hang, or an
/// exit 1 whose message does not name the flag.
fn run(verb: &str, args: &[String], flag: &str, value: &str) -> Result<(), TestCaseError> {
    let mut cmd = Command::new(common::bin());
    cmd.arg(verb).args(args).arg(format!("{flag}={value}"));
    let out = common::spawn_drained(&mut cmd)
        .wait_for(Duration::from_secs(120))
        .map_err(|o| {
            TestCaseError::fail(format!(
                "{verb} {flag}={value:?} hung: {}",
                String::from_utf8_lossy(&o.stderr)
            ))
        })?;
    let err = String::from_utf8_lossy(&out.stderr);
    let code = out.status.code();
    prop_assert!(
        matches!(code, Some(0 | 1 | 3)),
        "{verb} {flag}={value:?}: exit {code:?}\n{err}"
    );
    if code == Some(1) {
        prop_assert!(
            err.contains(flag),
            "{verb} {flag}={value:?}: the error does not name {flag}:\n{err}"
        );
    }
    Ok(())
}

#[test]
fn hostile_values_of_every_flag_are_refused_by_name_or_run() {
    let sim = smoke();
    let out = common::scratch("cli-hostile-out");
    let mut n = 0;
    for (verb, args, flags) in verbs(sim, &out) {
        for flag in flags {
            for v in HOSTILE {
                let _ = std::fs::remove_dir_all(out.join("sim"));
                run(verb, &args, flag, v).unwrap();
                n += 1;
            }
        }
        // a flag the verb does not have
        let o = Command::new(common::bin())
            .arg(verb)
            .args(&args)
            .arg("--no-such-flag=1")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{verb}: {err}");
        assert!(err.contains("--no-such-flag"), "{verb}: {err}");
    }
    assert_eq!(n, 17 * HOSTILE.len());
}

/// A flag and a random value: any float (its shortest text), an integer of any size, or a
/// string of printable characters.
fn flag_and_value() -> impl Strategy<Value = (usize, usize, String)> {
    let value = prop_oneof![
        any::<f64>().prop_map(|x| x.to_string()),
        any::<i128>().prop_map(|x| x.to_string()),
        "[ -~]{0,12}",
    ];
    (0..6usize, 0..4usize, value)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_values_are_refused_by_name_or_run((v, f, value) in flag_and_value()) {
        let sim = smoke();
        let out = common::scratch("cli-random-out");
        let all = verbs(sim, &out);
        let (verb, args, flags) = &all[v];
        let flag = flags[f % flags.len()];
        // a valid random run count would start that many simulations
        prop_assume!(flag != "--runs");
        let _ = std::fs::remove_dir_all(out.join("sim"));
        run(verb, args, flag, &value)?;
    }
}

/// A missing input is one clear error: exit 1, the path named, the system's reason said
/// once (not once by the error and again by its cause).
#[test]
fn a_missing_input_is_named_and_its_cause_said_once() {
    let missing = "/nonexistent/survfuse-no-such-input.ast";
    for args in [
        vec!["decode", missing],
        vec!["estimate", "--input", missing],
        vec!["eval", "--input", missing],
    ] {
        let o = Command::new(common::bin()).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(missing), "{args:?}: {err}");
        let reason = "No such file or directory";
        assert_eq!(err.matches(reason).count(), 1, "{args:?}: {err}");
    }
}
