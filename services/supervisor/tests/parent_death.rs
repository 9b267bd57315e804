//! Issue 20, item 1: SIGKILL of the supervisor leaves no child running under init.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The pids whose parent is `ppid`, from /proc.
fn children_of(ppid: u32) -> Vec<u32> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
            continue;
        };
        // pid (comm) state ppid …: comm may hold spaces, so split after the last ')'.
        let after = &stat[stat.rfind(')').map_or(0, |i| i + 1)..];
        if after.split_whitespace().nth(1) == Some(&ppid.to_string()) {
            out.push(pid);
        }
    }
    out
}

/// True while `pid` exists and is not a zombie.
fn alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| {
        !s[s.rfind(')').map_or(0, |i| i + 1)..]
            .trim_start()
            .starts_with('Z')
    })
}

/// Polls `done` every 10 ms until it holds or `limit` passes; true if it held.
fn within(limit: Duration, mut done: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < limit {
        if done() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    done()
}

#[test]
fn children_die_within_a_second_of_a_sigkilled_supervisor() {
    let dir = std::env::temp_dir().join(format!("fonav-pdeath-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Two long sleepers stand in for the services (the supervisor needs no heartbeat from them
    // within its 30 s start-up allowance).
    let launch = dir.join("launch.toml");
    std::fs::write(
        &launch,
        format!(
            "prefix = \"pdeath{}\"\nrun_dir = \"{}\"\nrobots = 1\n\
             [[process]]\nname = \"a\"\nprogram = \"sleep\"\nargs = [\"60\"]\n\
             [[process]]\nname = \"b\"\nprogram = \"sleep\"\nargs = [\"60\"]\n",
            std::process::id(),
            dir.display()
        ),
    )
    .unwrap();
    let mut sup = Command::new(env!("CARGO_BIN_EXE_fonav-supervisor"))
        .arg("--launch")
        .arg(&launch)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let pid = sup.id();
    assert!(
        within(Duration::from_secs(10), || children_of(pid).len() == 2),
        "the supervisor did not start its two children"
    );
    let children = children_of(pid);
    sup.kill().unwrap();
    sup.wait().unwrap();
    let gone = within(Duration::from_secs(1), || {
        !children.iter().any(|&c| alive(c))
    });
    for &c in &children {
        if alive(c) {
            // SAFETY: kill(2) on a leftover test child; keeps the machine clean if this fails.
            unsafe { libc::kill(c as i32, libc::SIGKILL) };
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    // What a SIGKILLed supervisor leaves behind (removing it at the next start is item 2).
    fonav_supervisor::remove_shm_leftovers(&format!("pdeath{}", std::process::id()));
    assert!(
        gone,
        "children {children:?} outlived their supervisor by more than 1 s"
    );
}
