//! Issue 20, item 4: under systemd the supervisor says READY=1 once its processes run, feeds
//! its watchdog (WATCHDOG=1) from its poll loop, and says STOPPING=1 on SIGTERM. The service
//! manager's socket is stood in for by a datagram socket of this test.

use std::os::unix::net::UnixDatagram;
use std::process::{Command, Stdio};
use std::time::Duration;

#[test]
fn ready_then_watchdog_then_stopping() {
    let dir = std::env::temp_dir().join(format!("fonav-sdnotify-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let socket_path = dir.join("notify.sock");
    let socket = UnixDatagram::bind(&socket_path).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap();
    let launch = dir.join("launch.toml");
    std::fs::write(
        &launch,
        format!(
            "prefix = \"sdn{}\"\nrun_dir = \"{}\"\nrobots = 1\n\
             [[process]]\nname = \"a\"\nprogram = \"sleep\"\nargs = [\"60\"]\n",
            std::process::id(),
            dir.display()
        ),
    )
    .unwrap();
    // WatchdogSec=0.2 s: the supervisor must feed it every 0.1 s.
    let mut sup = Command::new(env!("CARGO_BIN_EXE_fonav-supervisor"))
        .arg("--launch")
        .arg(&launch)
        .env("NOTIFY_SOCKET", &socket_path)
        .env("WATCHDOG_USEC", "200000")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut buf = [0u8; 256];
    let mut next = || {
        let n = socket.recv(&mut buf).expect("a notification within 10 s");
        String::from_utf8_lossy(&buf[..n]).into_owned()
    };
    let ready = next();
    let (fed_1, fed_2) = (next(), next());
    // SAFETY: kill(2) on the child this test spawned and has not reaped.
    unsafe { libc::kill(sup.id() as i32, libc::SIGTERM) };
    let mut stopping = next();
    while stopping == "WATCHDOG=1\n" {
        stopping = next();
    }
    let status = sup.wait().unwrap();
    // A clean stop leaves only the prefix's management object (by iceoryx2's design).
    fonav_supervisor::remove_shm_leftovers(&format!("sdn{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(ready, "READY=1\n");
    assert_eq!(
        (fed_1.as_str(), fed_2.as_str()),
        ("WATCHDOG=1\n", "WATCHDOG=1\n")
    );
    assert_eq!(stopping, "STOPPING=1\n");
    assert!(status.success(), "{status}");
}

#[test]
fn the_unit_names_the_absolute_launch_file() {
    let dir = std::env::temp_dir().join(format!("fonav-unit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let launch = dir.join("robot.toml");
    std::fs::write(
        &launch,
        "prefix = \"u\"\nrun_dir = \"/tmp/u\"\nrobots = 1\n\
         [[process]]\nname = \"a\"\nprogram = \"sleep\"\nargs = [\"1\"]\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_fonav-supervisor"))
        .args(["--systemd-unit", "--watchdog-s", "7", "--launch"])
        .arg(&launch)
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(out.status.success());
    let unit = String::from_utf8(out.stdout).unwrap();
    let exec = unit
        .lines()
        .find(|l| l.starts_with("ExecStart="))
        .expect("an ExecStart line");
    assert!(
        exec.ends_with(&format!("fonav-supervisor --launch {}", launch.display())),
        "{exec}"
    );
    assert!(unit.lines().any(|l| l == "WatchdogSec=7"), "{unit}");
}
