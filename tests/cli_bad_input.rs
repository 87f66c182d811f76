//! Must-show 6 of the core: bad input → exit code 2 and a message naming the key, file or
//! line; never a panic. Also: the progress bars of long runs leave stdout as it was.

use std::process::Command;

fn aerodeck(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_aerodeck"))
        .args(args)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "panic on {args:?}: {stderr}");
    (out.status.code().unwrap_or(-1), stderr)
}

fn expect_bad(args: &[&str], must_name: &[&str]) {
    let (code, stderr) = aerodeck(args);
    assert_eq!(code, 2, "{args:?} → exit {code}, stderr: {stderr}");
    for needle in must_name {
        assert!(
            stderr.contains(needle),
            "{args:?}: message does not name `{needle}`: {stderr}"
        );
    }
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn negative_or_nan_mass() {
    expect_bad(
        &["equilibrium", "--set", "structure.mass=-1"],
        &["structure.mass"],
    );
    expect_bad(
        &["equilibrium", "--set", "structure.mass=nan"],
        &["structure.mass"],
    );
}

#[test]
fn non_positive_dt() {
    expect_bad(
        &["simulate", "--set", "run.dt=0", "--duration", "1"],
        &["run.dt"],
    );
    expect_bad(
        &["simulate", "--set", "run.dt=-0.01", "--duration", "1"],
        &["run.dt"],
    );
}

#[test]
fn unknown_config_key_in_file_names_key_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_aerodeck"))
        .args(["cases", "--export"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(dir.path().join("bb3t-c1-test1-3.toml")).unwrap();
    let bad = text.replacen("[wind]\n", "[wind]\nmean_sped = 3.0\n", 1);
    let line = bad
        .lines()
        .position(|l| l.starts_with("mean_sped"))
        .unwrap()
        + 1;
    let path = write(&dir, "bad.toml", &bad);
    expect_bad(
        &["simulate", "--config", &path, "--duration", "1"],
        &["mean_sped", &path, &format!(":{line}:")],
    );
    expect_bad(
        &["equilibrium", "--set", "wind.mean_sped=3"],
        &["mean_sped"],
    );
}

#[test]
fn non_monotonic_angle_table() {
    let dir = tempfile::tempdir().unwrap();
    Command::new(env!("CARGO_BIN_EXE_aerodeck"))
        .args(["cases", "--export"])
        .arg(dir.path())
        .output()
        .unwrap();
    let ds = std::fs::read_to_string(dir.path().join("datasets/bb3t.toml")).unwrap();
    // swap the first two angles of the static table
    let key = "angle_deg = [";
    let start = ds.find(key).unwrap() + key.len();
    let end = start + ds[start..].find(']').unwrap();
    let mut angles: Vec<String> = ds[start..end]
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    angles.swap(0, 1);
    let bad = format!("{}{}{}", &ds[..start], angles.join(", "), &ds[end..]);
    let path = write(&dir, "bad-dataset.toml", &bad);
    expect_bad(
        &["equilibrium", "--set", &format!("aero.dataset={path:?}")],
        &["angle_deg", "bad-dataset.toml"],
    );
}

#[test]
fn wind_csv_missing_column_or_non_numeric_cell() {
    let dir = tempfile::tempdir().unwrap();
    let missing = write(&dir, "missing.csv", "time,u\n0,0\n1,0\n");
    expect_bad(
        &["simulate", "--wind", &missing, "--duration", "1"],
        &["`w`", "missing.csv"],
    );
    let cell = write(&dir, "cell.csv", "time,u,w\n0,0,0\n0.5,0,abc\n1,0,0\n");
    expect_bad(
        &["simulate", "--wind", &cell, "--duration", "1"],
        &["cell.csv:3", "`w`"],
    );
}

// ---------------------------------------------------------------------------------------
// Issue 20: what a new user typed

fn wind_csv(dir: &tempfile::TempDir, name: &str, v: Option<f64>, end: f64) -> String {
    let mut text = String::from(if v.is_some() {
        "time,u,w,V\n"
    } else {
        "time,u,w\n"
    });
    let n = (end / 0.1).round() as usize;
    for k in 0..=n {
        let t = k as f64 * 0.1;
        match v {
            Some(v) => text.push_str(&format!("{t},0,0.1,{v}\n")),
            None => text.push_str(&format!("{t},0,0.1\n")),
        }
    }
    write(dir, name, &text)
}

#[test]
fn wind_csv_with_negative_speed_names_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    for v in [-5.0, -0.1] {
        let path = wind_csv(&dir, "neg.csv", Some(v), 2.0);
        expect_bad(
            &[
                "simulate",
                "--wind",
                &path,
                "--duration",
                "1",
                "--out",
                dir.path().to_str().unwrap(),
            ],
            &["neg.csv:2", "`V`", "negative", "m/s"],
        );
    }
}

#[test]
fn wind_csv_speed_other_than_the_config_mean_speed_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let speed = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE)
        .unwrap()
        .wind
        .mean_speed;
    for v in [8.0, 0.5 * speed, speed * 1.01] {
        let path = wind_csv(&dir, "v.csv", Some(v), 2.0);
        expect_bad(
            &[
                "simulate",
                "--wind",
                &path,
                "--duration",
                "1",
                "--out",
                dir.path().to_str().unwrap(),
            ],
            &[
                "v.csv",
                "wind.mean_speed",
                "equilibrium",
                &format!("--set wind.mean_speed={v}"),
            ],
        );
    }
    // the same speed in the record and the config runs
    let path = wind_csv(&dir, "same.csv", Some(speed), 2.0);
    let (code, stderr) = aerodeck(&[
        "simulate",
        "--wind",
        &path,
        "--duration",
        "1",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn wind_record_shorter_than_the_run_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let path = wind_csv(&dir, "short.csv", None, 0.5);
    let (code, stderr) = aerodeck(&[
        "simulate",
        "--wind",
        &path,
        "--duration",
        "2",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("warning")
            && stderr.contains("short.csv")
            && stderr.contains("ends at 0.5 s"),
        "{stderr}"
    );
    let long = wind_csv(&dir, "long.csv", None, 2.5);
    let (code, stderr) = aerodeck(&[
        "simulate",
        "--wind",
        &long,
        "--duration",
        "2",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(!stderr.contains("ends at"), "{stderr}");
}

#[test]
fn runs_that_cannot_fit_in_memory_are_refused_at_once() {
    for (duration, dt) in [("1e9", "0.01"), ("1e6", "0.001"), ("3e5", "0.1")] {
        let started = std::time::Instant::now();
        expect_bad(
            &[
                "simulate",
                "--duration",
                duration,
                "--set",
                &format!("run.dt={dt}"),
            ],
            &["run.duration", "run.dt", "output samples", "MB"],
        );
        // refused before any work: well under a second even on a loaded host
        assert!(started.elapsed().as_secs_f64() < 10.0);
    }
}

#[test]
fn implausible_values_name_the_unit() {
    expect_bad(
        &["equilibrium", "--set", "structure.damping_ratio.z=37"],
        &[
            "structure.damping_ratio.z",
            "37",
            "ratio",
            "0.37 %",
            "percentage",
        ],
    );
    expect_bad(
        &["equilibrium", "--set", "structure.damping_ratio.theta=1.5"],
        &["structure.damping_ratio.theta"],
    );
    expect_bad(
        &["simulate", "--set", "run.dt=10", "--duration", "5"],
        &["run.dt", "10", "s", "run.duration = 5 s"],
    );
}

#[test]
fn negative_and_nan_arguments_are_values_with_messages_in_the_users_terms() {
    for d in ["-1", "-0.5", "nan", "NaN", "inf", "0"] {
        expect_bad(
            &["simulate", "--duration", d],
            &["--duration", "seconds > 0"],
        );
    }
    let (_, stderr) = aerodeck(&["simulate", "--duration", "nan"]);
    assert!(!stderr.contains("run.duration=NaN"), "{stderr}");
    assert!(!stderr.contains("unexpected argument"), "{stderr}");
    for cmd in ["modal", "flutter"] {
        expect_bad(
            &[cmd, "--speeds", "-4:1:2"],
            &["-4:1:2", "0 <= A <= B", "m/s"],
        );
    }
    expect_bad(
        &["equilibrium", "--set", "wind.mean_speed=abc"],
        &["--set `wind.mean_speed=abc`", "\"abc\" is not a number"],
    );
    // with several --set, the message names the bad one only
    let (code, stderr) = aerodeck(&[
        "equilibrium",
        "--set",
        "structure.mass=2",
        "--set",
        "wind.mean_speed=abc",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("`wind.mean_speed=abc`") && !stderr.contains("structure.mass=2"),
        "{stderr}"
    );
}

#[test]
fn bad_rm_parameter_file_is_named_once_without_its_contents() {
    let dir = tempfile::tempdir().unwrap();
    let secret = write(&dir, "secret.txt", "password: hunter2-Very-Secret\n");
    let missing = dir.path().join("missing.toml").display().to_string();
    // the file and line as `file:line:`, as every error that points into a file
    let secret_at = format!("{secret}:1:");
    for (path, reason) in [(&secret, secret_at.as_str()), (&missing, "No such file")] {
        let set = format!("aero.rm.parameters={path:?}");
        let (code, stderr) = aerodeck(&["equilibrium", "--set", &set]);
        assert_eq!(code, 2, "{stderr}");
        assert_eq!(
            stderr.matches(path.as_str()).count(),
            1,
            "path once: {stderr}"
        );
        assert!(stderr.contains(reason), "{stderr}");
        for debug in ["os error", "hunter2", "password", "  |", "^"] {
            assert!(!stderr.contains(debug), "`{debug}` in: {stderr}");
        }
    }
}

#[test]
fn flutter_with_z_and_theta_restrained_says_why() {
    expect_bad(
        &[
            "flutter",
            "--set",
            "structure.restrained.z=true",
            "--set",
            "structure.restrained.theta=true",
        ],
        &[
            "structure.restrained.z",
            "structure.restrained.theta",
            "flutter",
        ],
    );
}

/// stdout of `args` with `--quiet` and without, stderr a pipe (not a terminal) both times.
fn with_and_without_quiet(args: &[&str]) -> [(String, String); 2] {
    [vec![], vec!["--quiet"]].map(|quiet| {
        let out = Command::new(env!("CARGO_BIN_EXE_aerodeck"))
            .args(quiet.iter().chain(args))
            .output()
            .expect("runs");
        assert!(out.status.success(), "{args:?}: {out:?}");
        let stderr = String::from_utf8_lossy(&out.stderr).to_string();
        // a drawn bar leaves carriage returns or terminal escapes behind
        assert!(
            !stderr.contains('\r') && !stderr.contains('\u{1b}'),
            "{quiet:?} {args:?} drew on a piped stderr: {stderr:?}"
        );
        (String::from_utf8_lossy(&out.stdout).to_string(), stderr)
    })
}

#[test]
fn progress_bars_leave_stdout_unchanged_and_draw_nothing_on_a_pipe() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().display().to_string();
    for args in [
        vec!["modal", "--speeds", "0.1:2:12.1", "--out", &out],
        vec!["flutter", "--speeds", "10:0.5:20"],
    ] {
        let [plain, quiet] = with_and_without_quiet(&args);
        assert_eq!(plain.0, quiet.0, "{args:?}");
        assert!(!plain.0.is_empty());
    }
    // simulate prints its own wall time: equal apart from that figure
    let wall = |s: &str| {
        s.lines()
            .map(|l| match (l.find(" in "), l.find(" s wall")) {
                (Some(a), Some(b)) if a < b => format!("{}{}", &l[..a], &l[b..]),
                _ => l.to_string(),
            })
            .collect::<Vec<_>>()
    };
    let args = ["simulate", "--duration", "2", "--out", &out];
    let [plain, quiet] = with_and_without_quiet(&args);
    assert_eq!(wall(&plain.0), wall(&quiet.0));
    assert!(plain.0.contains("s wall"), "{}", plain.0);
}
