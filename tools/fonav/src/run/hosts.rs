//! `fonav run --hosts N`: the run's processes split into N host groups on this machine, each
//! with its own iceoryx2 prefix and supervisor, joined only by their links over Zenoh on
//! loopback. Host 0 is the edge (world, predictor, grouper); robot i's MPC runs on host
//! i mod N. Each group's launch file is what that host would run in a real deployment.

use super::RunArgs;
use crate::error::CliError;
use fonav_link::Layout;
use fonav_supervisor::{LaunchSpec, ProcessSpec};
use std::net::TcpListener;

/// `50ms`, `0.5s` or plain milliseconds, in ms.
pub(crate) fn parse_millis(s: &str) -> Result<f64, String> {
    if s.trim_end().ends_with('s') {
        return super::parse_seconds(s).map(|v| v * 1e3);
    }
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("`{s}`: expected e.g. 50ms, 0.2s or 50 (ms), >= 0")),
    }
}

/// `5%` or plain percent.
pub(crate) fn parse_percent(s: &str) -> Result<f64, String> {
    match s.strip_suffix('%').unwrap_or(s).trim().parse::<f64>() {
        Ok(v) if (0.0..=100.0).contains(&v) => Ok(v),
        _ => Err(format!("`{s}`: expected a share in [0, 100], e.g. 5%")),
    }
}

/// Refuses link options that would have no effect, or could not work.
pub(crate) fn check(args: &RunArgs) -> Result<(), CliError> {
    let faults = args.link_delay.is_some() || args.link_loss.is_some();
    if args.hosts == 1 && faults {
        return Err(CliError::Usage(
            "--link-delay/--link-loss act on the links between hosts: add --hosts 2 or more".into(),
        ));
    }
    if args.hosts > 1 && args.bridge.is_some() {
        return Err(CliError::Usage(
            "--hosts: a bridge drives one robot; run it without --hosts".into(),
        ));
    }
    if args.lockstep && args.link_loss.is_some_and(|l| l > 0.0) {
        return Err(CliError::Usage(
            "--link-loss: lockstep waits for every message, so nothing may be lost".into(),
        ));
    }
    Ok(())
}

/// Faults the links inject on what they take in.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinkFaults {
    /// Added delay, ms.
    pub delay_ms: f64,
    /// Lost share, %.
    pub loss_pct: f64,
}

/// Splits the one-host `spec` into `hosts` groups: the MPCs move to their robots' hosts, every
/// process of host h gets the prefix `<prefix>_h<h>`, and each host gets its link.
pub fn split(
    spec: &LaunchSpec,
    hosts: usize,
    faults: LinkFaults,
    seed: u64,
) -> Result<Vec<LaunchSpec>, CliError> {
    let layout = Layout::round_robin(hosts, spec.robots)
        .map_err(|e| CliError::Usage(format!("--hosts {hosts}: {e}")))?;
    let ports = free_ports(hosts)?;
    let fleet = spec.prefix.clone();
    let robot_hosts: Vec<String> = layout.robot_hosts().iter().map(|h| h.to_string()).collect();
    let mut groups: Vec<LaunchSpec> = (0..hosts)
        .map(|h| LaunchSpec {
            prefix: format!("{}_h{h}", spec.prefix),
            processes: Vec::new(),
            ..spec.clone()
        })
        .collect();
    for p in &spec.processes {
        let host = p
            .name
            .strip_prefix("mpc-")
            .and_then(|i| i.parse::<usize>().ok())
            .map_or(0, |i| layout.host_of(i));
        let q = with_prefix(p, &groups[host].prefix);
        groups[host].processes.push(q);
    }
    let world = spec.processes.iter().find(|p| p.main);
    for (h, g) in groups.iter_mut().enumerate() {
        let mut args: Vec<String> = [
            "node",
            "link",
            "--host",
            &h.to_string(),
            "--hosts",
            &hosts.to_string(),
            "--robot-hosts",
            &robot_hosts.join(","),
            "--fleet",
            &fleet,
            "--listen",
            &endpoint(ports[h]),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for &p in &ports[..h] {
            args.extend(["--connect".into(), endpoint(p)]);
        }
        args.extend([
            "--delay-ms".into(),
            faults.delay_ms.to_string(),
            "--loss-pct".into(),
            faults.loss_pct.to_string(),
            "--prefix".into(),
            g.prefix.clone(),
            "--run-dir".into(),
            spec.run_dir.display().to_string(),
            "--seed".into(),
            (seed + h as u64).to_string(),
        ]);
        if world.is_some_and(|w| w.args.iter().any(|a| a == "--lockstep")) {
            args.push("--lockstep".into());
        }
        // The link carries states and commands: it runs at the world's priority, unpinned (its
        // Zenoh threads take whichever core is free).
        g.processes.push(ProcessSpec {
            name: format!("link-{h}"),
            program: world.map_or_else(Default::default, |w| w.program.clone()),
            args,
            core: None,
            rt_priority: world.and_then(|w| w.rt_priority),
            main: false,
        });
    }
    Ok(groups)
}

/// `p` with its `--prefix` argument replaced.
fn with_prefix(p: &ProcessSpec, prefix: &str) -> ProcessSpec {
    let mut q = p.clone();
    if let Some(i) = q.args.iter().position(|a| a == "--prefix")
        && let Some(v) = q.args.get_mut(i + 1)
    {
        *v = prefix.to_string();
    }
    q
}

fn endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// `n` loopback ports free right now (held together while chosen, so they differ).
fn free_ports(n: usize) -> Result<Vec<u16>, CliError> {
    let held = (0..n)
        .map(|_| TcpListener::bind("127.0.0.1:0"))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CliError::io("choosing loopback ports for the links"))?;
    held.iter()
        .map(|l| l.local_addr().map(|a| a.port()))
        .collect::<Result<_, _>>()
        .map_err(CliError::io("choosing loopback ports for the links"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn proc(name: &str, main: bool) -> ProcessSpec {
        ProcessSpec {
            name: name.into(),
            program: "fonav".into(),
            args: vec![
                "node".into(),
                "--prefix".into(),
                "r1".into(),
                "--lockstep".into(),
            ],
            core: Some(0),
            rt_priority: None,
            main,
        }
    }

    #[test]
    fn link_faults_parse_with_their_units() {
        assert_eq!(parse_millis("50ms"), Ok(50.0));
        assert_eq!(parse_millis("0.2s"), Ok(200.0));
        assert_eq!(parse_millis("7"), Ok(7.0));
        assert!(parse_millis("-1ms").is_err() && parse_millis("fast").is_err());
        assert_eq!(parse_percent("5%"), Ok(5.0));
        assert_eq!(parse_percent("0.5"), Ok(0.5));
        assert!(parse_percent("101%").is_err());
    }

    #[test]
    fn three_hosts_get_their_mpcs_a_link_each_and_their_own_prefix() {
        let spec = LaunchSpec {
            prefix: "r1".into(),
            run_dir: "/tmp/r".into(),
            robots: 3,
            grace_s: 2.0,
            hang_timeout_s: 2.0,
            backoff_s: vec![0.05],
            processes: ["world", "predictor", "grouper", "mpc-0", "mpc-1", "mpc-2"]
                .iter()
                .map(|n| proc(n, *n == "world"))
                .collect(),
        };
        let g = split(&spec, 3, LinkFaults::default(), 1).unwrap();
        let names = |h: usize| {
            g[h].processes
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
        };
        assert_eq!(
            names(0),
            ["world", "predictor", "grouper", "mpc-0", "link-0"]
        );
        assert_eq!(names(1), ["mpc-1", "link-1"]);
        assert_eq!(names(2), ["mpc-2", "link-2"]);
        assert_eq!(g[2].prefix, "r1_h2");
        assert_eq!(g[2].processes[0].args[2], "r1_h2");
        // Host 2's link connects to hosts 0 and 1 and runs in lockstep like the world.
        let link = &g[2].processes[1].args;
        assert_eq!(link.iter().filter(|a| *a == "--connect").count(), 2);
        assert!(link.iter().any(|a| a == "--lockstep"));
        assert_eq!(
            link[link.iter().position(|a| a == "--robot-hosts").unwrap() + 1],
            "0,1,2"
        );
    }
}
