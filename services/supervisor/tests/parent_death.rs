//! Issue 20: SIGKILL of the supervisor leaves no child running under init, and the next
//! supervisor to start removes what the dead run left in shared memory.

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

/// Starts `fonav-supervisor` on prefix `prefix` with two long sleepers standing in for the
/// services (it needs no heartbeat from them within its 30 s start-up allowance).
fn supervisor(prefix: &str, dir: &std::path::Path, stderr: Stdio) -> std::process::Child {
    std::fs::create_dir_all(dir).unwrap();
    let launch = dir.join("launch.toml");
    std::fs::write(
        &launch,
        format!(
            "prefix = \"{prefix}\"\nrun_dir = \"{}\"\nrobots = 1\n\
             [[process]]\nname = \"a\"\nprogram = \"sleep\"\nargs = [\"60\"]\n\
             [[process]]\nname = \"b\"\nprogram = \"sleep\"\nargs = [\"60\"]\n",
            dir.display()
        ),
    )
    .unwrap();
    Command::new(env!("CARGO_BIN_EXE_fonav-supervisor"))
        .arg("--launch")
        .arg(&launch)
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap()
}

/// How many files run `prefix` has in /dev/shm and /tmp/iceoryx2.
fn files_of(prefix: &str) -> usize {
    fonav_supervisor::run_files(prefix).len()
}

/// SIGKILLs `sup` and waits for it; returns the children it had.
fn kill_with_children(sup: &mut std::process::Child) -> Vec<u32> {
    let pid = sup.id();
    assert!(
        within(Duration::from_secs(10), || children_of(pid).len() == 2),
        "the supervisor did not start its two children"
    );
    let children = children_of(pid);
    sup.kill().unwrap();
    sup.wait().unwrap();
    children
}

fn sigkill_leftovers(children: &[u32]) {
    for &c in children {
        if alive(c) {
            // SAFETY: kill(2) on a leftover test child; keeps the machine clean if a test fails.
            unsafe { libc::kill(c as i32, libc::SIGKILL) };
        }
    }
}

/// One test, not two: the cleanup of dead runs must not race a second test's dead run.
#[test]
fn a_killed_supervisors_children_die_and_the_next_one_removes_its_leftovers() {
    let (dead, next) = (
        format!("pdeath{}", std::process::id()),
        format!("pnext{}", std::process::id()),
    );
    let dir = std::env::temp_dir().join(format!("fonav-{dead}"));
    let mut sup = supervisor(&dead, &dir.join("dead"), Stdio::null());
    let children = kill_with_children(&mut sup);
    let gone = within(Duration::from_secs(1), || {
        !children.iter().any(|&c| alive(c))
    });
    sigkill_leftovers(&children);
    let left = files_of(&dead);
    // The next supervisor, on another prefix, removes the dead run's files and says so.
    let mut sup = supervisor(&next, &dir.join("next"), Stdio::piped());
    let removed = within(Duration::from_secs(10), || files_of(&dead) == 0);
    let next_children = kill_with_children(&mut sup);
    sigkill_leftovers(&next_children);
    let mut said = String::new();
    use std::io::Read as _;
    let _ = sup.stderr.take().unwrap().read_to_string(&mut said);
    fonav_supervisor::remove_dead_runs("");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        gone,
        "children {children:?} outlived their supervisor by more than 1 s"
    );
    assert!(
        left > 0,
        "a SIGKILLed supervisor leaves its services behind"
    );
    assert!(
        removed,
        "{} files of the dead run are still there",
        files_of(&dead)
    );
    assert!(
        said.contains(&format!("removed the leftovers of the dead run `{dead}`")),
        "{said}"
    );
    assert_eq!(files_of(&next), 0, "the second run's files are left");
}
