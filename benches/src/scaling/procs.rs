//! CPU time of a running `fonav run` and every process under it, read from `/proc` (Linux):
//! two snapshots a few seconds apart give each process's CPU over that window, so the start-up
//! (loading ONNX Runtime, building the MPC's solvers) stays out of the per-tick figure.

use std::collections::BTreeMap;

/// One process of the tree at one moment.
#[derive(Debug, Clone, PartialEq)]
pub struct ProcCpu {
    /// The pipeline's name for it (`world`, `predictor`, `grouper`, `mpc-<i>`, `supervisor`).
    pub name: String,
    /// User + system CPU time so far, clock ticks.
    pub ticks: u64,
}

/// Every process of the tree rooted at `root` (itself included), by pid.
pub type Snapshot = BTreeMap<u32, ProcCpu>;

/// `(ppid, utime + stime)` from the text of `/proc/<pid>/stat`. The command name in
/// parentheses may hold spaces and parentheses, so fields are counted after the last `)`.
pub fn parse_stat(text: &str) -> Option<(u32, u64)> {
    let rest = &text[text.rfind(')')? + 1..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // After the name: state, ppid, pgrp, session, tty_nr, tpgid, flags, minflt, cminflt,
    // majflt, cmajflt, utime, stime (fields 3..=15 of proc(5)).
    let ppid = f.get(1)?.parse().ok()?;
    let utime: u64 = f.get(11)?.parse().ok()?;
    let stime: u64 = f.get(12)?.parse().ok()?;
    Some((ppid, utime + stime))
}

/// The pipeline's name of a process from its arguments: `fonav node mpc --robot-id 2 …` →
/// `mpc-2`, `fonav node world …` → `world`; anything else (`fonav run`, which supervises in
/// its own process) → `supervisor`.
pub fn name_of(args: &[String]) -> String {
    let Some(k) = args.iter().position(|a| a == "node") else {
        return "supervisor".into();
    };
    let Some(kind) = args.get(k + 1) else {
        return "supervisor".into();
    };
    match args.iter().position(|a| a == "--robot-id") {
        Some(i) if kind == "mpc" => format!("mpc-{}", args.get(i + 1).map_or("?", |s| s)),
        _ => kind.clone(),
    }
}

/// Reads every process whose parent chain reaches `root`. Processes that end while it reads
/// are left out.
pub fn snapshot(root: u32) -> Snapshot {
    let mut all: BTreeMap<u32, (u32, u64)> = BTreeMap::new();
    if let Ok(dir) = std::fs::read_dir("/proc") {
        for e in dir.flatten() {
            let Some(pid) = e.file_name().to_str().and_then(|s| s.parse::<u32>().ok()) else {
                continue;
            };
            if let Some(v) = std::fs::read_to_string(e.path().join("stat"))
                .ok()
                .and_then(|t| parse_stat(&t))
            {
                all.insert(pid, v);
            }
        }
    }
    let in_tree = |mut pid: u32| {
        // A parent chain is short; the bound guards against a pid reused into a cycle.
        for _ in 0..64 {
            if pid == root {
                return true;
            }
            match all.get(&pid) {
                Some(&(ppid, _)) if ppid != 0 => pid = ppid,
                _ => return false,
            }
        }
        false
    };
    all.iter()
        .filter(|(pid, _)| in_tree(**pid))
        .filter_map(|(&pid, &(_, ticks))| {
            let raw = std::fs::read(format!("/proc/{pid}/cmdline")).ok()?;
            let args: Vec<String> = raw
                .split(|&b| b == 0)
                .filter(|a| !a.is_empty())
                .map(|a| String::from_utf8_lossy(a).into_owned())
                .collect();
            Some((
                pid,
                ProcCpu {
                    name: name_of(&args),
                    ticks,
                },
            ))
        })
        .collect()
}

/// Clock ticks per second of `/proc`'s CPU times.
pub fn clock_ticks_per_s() -> f64 {
    // SAFETY: sysconf only reads a system constant.
    let t = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    if t > 0 { t as f64 } else { 100.0 }
}

/// CPU seconds each process name used between `a` and `b` (processes in both; one restarted in
/// between counts only under its new pid, from `b`'s side, so it is left out).
pub fn used_s(a: &Snapshot, b: &Snapshot, ticks_per_s: f64) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    for (pid, pb) in b {
        if let Some(pa) = a.get(pid) {
            *out.entry(pb.name.clone()).or_insert(0.0) +=
                pb.ticks.saturating_sub(pa.ticks) as f64 / ticks_per_s;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split(' ').map(String::from).collect()
    }

    #[test]
    fn stat_fields_are_counted_after_the_name() {
        // A name with a space and a parenthesis; ppid 41, utime 250, stime 30.
        let stat = "1234 (fonav (x) y) S 41 1234 1234 0 -1 4194560 900 0 0 0 250 30 0 0 20 0 3";
        assert_eq!(parse_stat(stat), Some((41, 280)));
        assert_eq!(parse_stat("garbage"), None);
    }

    #[test]
    fn processes_are_named_as_the_pipeline_names_them() {
        let mpc = args("/t/fonav node mpc --robot-id 2 --prefix p --run-dir d");
        assert_eq!(name_of(&mpc), "mpc-2");
        assert_eq!(name_of(&args("/t/fonav node world --scenario s")), "world");
        assert_eq!(name_of(&args("/t/fonav run --scenario s2")), "supervisor");
    }

    #[test]
    fn cpu_used_is_the_difference_per_name_of_surviving_pids() {
        let p = |name: &str, ticks| ProcCpu {
            name: name.into(),
            ticks,
        };
        let a = Snapshot::from([(1, p("world", 100)), (2, p("mpc-0", 50))]);
        // mpc-0 restarted as pid 3: its time is not counted.
        let b = Snapshot::from([(1, p("world", 350)), (3, p("mpc-0", 20))]);
        let used = used_s(&a, &b, 100.0);
        assert_eq!(used, BTreeMap::from([("world".to_string(), 2.5)]));
    }
}
