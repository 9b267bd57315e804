//! Issue 6, bad input at the command line: every case exits with status 2 (README: "bad input
//! (usage, configuration, scenario, map)") and one `fonav:` line naming the file, key and value,
//! before anything is started or written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh, empty directory for one test.
fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fonav-bad-input-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `fonav` with `--out <dir>/runs` appended and returns its output.
fn fonav(dir: &Path, args: &[&str]) -> Output {
    let out = dir.join("runs");
    Command::new(env!("CARGO_BIN_EXE_fonav"))
        .args(args)
        .arg("--out")
        .arg(&out)
        .current_dir(dir)
        .output()
        .expect("fonav runs")
}

/// Asserts exit status 2, an empty stdout, nothing written under `--out`, and one stderr line
/// starting with `fonav: `; returns that line.
fn refused(dir: &Path, out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("fonav: "), "{err}");
    assert!(
        !dir.join("runs").exists(),
        "nothing written before the input is checked"
    );
    err.trim_end().to_string()
}

#[test]
fn eval_and_run_of_an_unknown_scenario_list_the_known_ones() {
    let dir = tmp("scenario");
    let expected = "fonav: scenario error: unknown scenario `nosuch`; known scenarios: s1, s2, \
                    s3, s4, group-vs-individual, long-term (or give a path to a scenario TOML file)";
    let err = refused(
        &dir,
        &fonav(&dir, &["eval", "--scenario", "nosuch", "--runs", "1"]),
    );
    assert_eq!(err, expected);
    let err = refused(&dir, &fonav(&dir, &["run", "--scenario", "nosuch"]));
    assert_eq!(err, expected);
}

#[test]
fn run_with_a_negative_deadline_names_key_value_and_range() {
    let dir = tmp("deadline");
    let expected =
        "fonav: config error: --set: key `mpc.deadline_s` = -1 is out of range; allowed: (0, 1] s";
    let err = refused(&dir, &fonav(&dir, &["run", "--set", "mpc.deadline_s=-1"]));
    assert_eq!(err, expected);
    let err = refused(
        &dir,
        &fonav(&dir, &["eval", "--runs", "1", "--set", "mpc.deadline_s=-1"]),
    );
    assert_eq!(err, expected);
}

#[test]
fn wrong_type_and_unknown_key_name_the_value() {
    let dir = tmp("type");
    let err = refused(
        &dir,
        &fonav(
            &dir,
            &["eval", "--runs", "1", "--set", "mpc.deadline_s=\"fast\""],
        ),
    );
    assert_eq!(
        err,
        "fonav: config error: --set: key `mpc.deadline_s` = \"fast\" has the wrong type: \
         expected f64, found string"
    );
    let err = refused(&dir, &fonav(&dir, &["run", "--set", "mpc.deadline=0.1"]));
    assert!(
        err.starts_with(
            "fonav: config error: --set: unknown key `mpc.deadline` = 0.1; expected one of: "
        ),
        "{err}"
    );
}

#[test]
fn config_file_syntax_error_names_file_line_and_text() {
    let dir = tmp("syntax");
    let file = dir.join("bad.toml");
    std::fs::write(&file, "[mpc]\ndeadline_s = = 0.1\n").unwrap();
    let err = refused(
        &dir,
        &fonav(
            &dir,
            &["eval", "--runs", "1", "--config", file.to_str().unwrap()],
        ),
    );
    assert_eq!(
        err,
        format!(
            "fonav: config error: {}: invalid TOML: line 2, column 14: extra `=`, expected \
             nothing; in `deadline_s = = 0.1`",
            file.display()
        )
    );
    let missing = dir.join("missing.toml");
    let err = refused(
        &dir,
        &fonav(&dir, &["run", "--config", missing.to_str().unwrap()]),
    );
    assert!(err.contains("missing.toml: cannot read file"), "{err}");
}

#[test]
fn scenario_on_a_self_intersecting_map_names_both_files_and_the_polygon() {
    let dir = tmp("map");
    std::fs::write(
        dir.join("z-map.toml"),
        "name = \"box\"\nresolution_m_px = 0.1\n\
         boundary = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]\n\
         obstacles = [[[5.0, 5.0], [6.0, 5.0], [5.0, 6.0], [6.0, 6.0]]]\n\
         [graph]\nnodes = { \"0\" = [0.5, 0.5], \"1\" = [9.5, 9.5] }\nedges = [[0, 1]]\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("z.toml"),
        "name = \"z\"\ndescription = \"z\"\nmap = \"z-map.toml\"\n\
         [[robots]]\nstart = [0.5, 0.5]\nheading_deg = 0.0\nroute = [0, 1]\n",
    )
    .unwrap();
    let err = refused(
        &dir,
        &fonav(&dir, &["eval", "--scenario", "z.toml", "--runs", "1"]),
    );
    assert_eq!(
        err,
        "fonav: scenario error: z.toml: key `map`: z-map.toml: key `obstacles[0]`: polygon is \
         self-intersecting: edge 1→2 crosses edge 3→0"
    );
}

#[test]
fn unknown_preset_and_malformed_set_are_usage_level_errors() {
    let dir = tmp("usage");
    let err = refused(
        &dir,
        &fonav(&dir, &["eval", "--runs", "1", "--preset", "ral2026"]),
    );
    assert_eq!(
        err,
        "fonav: config error: unknown preset `ral2026`; known presets: default, ral2025-table1, \
         ral2025-s4-longterm"
    );
    let err = refused(&dir, &fonav(&dir, &["run", "--set", "mpc.deadline_s"]));
    assert!(
        err.starts_with("fonav: usage: --set `mpc.deadline_s`"),
        "{err}"
    );
    // clap's own usage errors also exit 2 (their message spans several lines).
    let out = fonav(&dir, &["eval", "--bogus"]);
    assert_eq!(out.status.code(), Some(2));
}
