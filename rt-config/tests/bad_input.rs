//! Issue 6, bad input: each kind of configuration mistake — out of range, wrong type, unknown
//! key, TOML syntax — gives one line that names the file, the key and the value, from a file and
//! from `--set` alike.

use fonav_rt_config::{Config, Error};

/// Builds from a TOML text with origin `bad.toml`.
fn from_file(text: &str) -> Error {
    Config::builder()
        .toml_str("bad.toml", text)
        .build()
        .unwrap_err()
}

/// Builds with one `--set key=value`.
fn from_set(key: &str, value: &str) -> Error {
    Config::builder().set(key, value).build().unwrap_err()
}

/// Asserts the message is one line naming origin, key and value, and exits 2.
fn names_all(err: &Error, origin: &str, key: &str, value: &str) {
    let msg = err.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    assert!(
        msg.starts_with(&format!("config error: {origin}: ")),
        "{msg}"
    );
    assert!(msg.contains(&format!("`{key}`")), "{msg}");
    assert!(msg.contains(value), "{msg}");
    assert_eq!(err.exit_code(), 2);
}

#[test]
fn negative_deadline_is_out_of_range_from_file_and_set() {
    let err = from_file("[mpc]\ndeadline_s = -1\n");
    assert_eq!(
        err.to_string(),
        "config error: bad.toml: key `mpc.deadline_s` = -1 is out of range; allowed: (0, 1] s"
    );
    assert_eq!(
        (err.origin().as_deref(), err.key(), err.value()),
        (Some("bad.toml"), Some("mpc.deadline_s"), Some("-1"))
    );
    let err = from_set("mpc.deadline_s", "-1");
    assert_eq!(
        err.to_string(),
        "config error: --set: key `mpc.deadline_s` = -1 is out of range; allowed: (0, 1] s"
    );
    // 1.5 s is above the (0, 1] range; the value is printed as written in TOML.
    let err = from_set("mpc.deadline_s", "1.5");
    assert!(matches!(&err, Error::OutOfRange { value, .. } if value == "1.5"));
}

#[test]
fn wrong_types_name_the_value_and_both_types() {
    let err = from_file("[mpc]\ndeadline_s = \"fast\"\n");
    assert_eq!(
        err.to_string(),
        "config error: bad.toml: key `mpc.deadline_s` = \"fast\" has the wrong type: \
         expected f64, found string"
    );
    for (value, shown, found) in [
        ("[0.1]", "[0.1]", "sequence"),
        ("true", "true", "boolean"),
        ("{ s = 1 }", "{ s = 1 }", "map"),
    ] {
        let err = from_set("mpc.deadline_s", value);
        names_all(&err, "--set", "mpc.deadline_s", shown);
        assert!(
            matches!(&err, Error::WrongType { value: v, message, .. }
                if v == shown && message == &format!("expected f64, found {found}")),
            "{value}: {err:?}"
        );
    }
    // An integer key given a float.
    let err = from_set("mpc.max_sqp_iterations", "2.5");
    assert_eq!(
        err.to_string(),
        "config error: --set: key `mpc.max_sqp_iterations` = 2.5 has the wrong type: \
         expected usize, found floating point"
    );
    // A whole table replaced by a number.
    let err = from_set("mpc", "3");
    assert!(
        matches!(&err, Error::WrongType { key, value, message, .. }
            if key == "mpc" && value == "3" && message == "expected struct MpcConfig, found integer"),
        "{err:?}"
    );
}

#[test]
fn unknown_keys_name_the_value_given() {
    let err = from_file("[mpc]\ndeadline = 0.1\n");
    names_all(&err, "bad.toml", "mpc.deadline", "= 0.1");
    assert!(
        matches!(&err, Error::UnknownKey { key, value, expected, .. }
            if key == "mpc.deadline" && value == "0.1" && expected.contains("deadline_s")),
        "{err:?}"
    );
    // Top-level unknown table: its whole (inline) value is shown.
    let err = from_set("mcp.deadline_s", "0.1");
    assert!(
        matches!(&err, Error::UnknownKey { key, value, file, .. }
            if key == "mcp" && value == "{ deadline_s = 0.1 }" && file == "--set"),
        "{err:?}"
    );
    // A long value is cut to 60 characters.
    let long = format!("\"{}\"", "x".repeat(100));
    let err = from_set("mpc.deadline", &long);
    let Error::UnknownKey { value, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(value.chars().count(), 60);
    assert!(value.ends_with('…'), "{value}");
}

#[test]
fn syntax_errors_quote_the_line_with_key_and_value() {
    let err = from_file("[mpc]\nq_rpd = 1.0\ndeadline_s = = 1\n");
    assert_eq!(
        err.to_string(),
        "config error: bad.toml: invalid TOML: line 3, column 14: extra `=`, expected nothing; \
         in `deadline_s = = 1`"
    );
    let err = from_file("[mpc]\ndeadline_s = 0.1\ndeadline_s = 0.2\n");
    assert!(
        matches!(&err, Error::Parse { message, .. }
            if message == "line 3, column 1: duplicate key; in `deadline_s = 0.2`"),
        "{err:?}"
    );
    let err = from_file("[mpc\n");
    assert!(
        matches!(&err, Error::Parse { message, .. } if message.ends_with("; in `[mpc`")),
        "{err:?}"
    );
    // A value that is not TOML on the command line names key and value.
    let err = from_set("mpc.deadline_s", "0.1.2");
    assert!(
        matches!(&err, Error::WrongType { value, .. } if value == "\"0.1.2\""),
        "a bare word is a string: {err:?}"
    );
    let err = from_set("mpc.beta", "[1.0,");
    names_all(&err, "--set", "mpc.beta", "[1.0,");
}

#[test]
fn a_file_on_disk_is_named_by_its_path() {
    let dir = std::env::temp_dir().join(format!("fonav-rt-config-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("deadline.toml");
    std::fs::write(&path, "[mpc]\ndeadline_s = -1\n").unwrap();
    let err = Config::builder().file(&path).build().unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    names_all(&err, &path.display().to_string(), "mpc.deadline_s", "-1");
}
