//! Must-show 6 of the core: bad input → exit code 2 and a message naming the key, file or
//! line; never a panic.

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
