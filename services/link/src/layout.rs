//! Which host makes each fleet topic and which hosts need it, so that every link knows, with no
//! negotiation, what to send out and what to take in.
//!
//! Host 0 is the edge host: the world (or tracker and bases), the predictor and the grouper run
//! there, once for the whole fleet. Each robot's MPC runs on its robot's host.

use crate::error::{LinkError, Result};

/// A fleet topic that may cross hosts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Topic {
    /// The tracked people (edge → every robot host; the MPCs' detours read them).
    Tracks,
    /// The grouper's ellipses (edge → every robot host).
    Ellipses,
    /// Robot `r`'s measured state (edge → its host).
    State(u32),
    /// Robot `r`'s command (its host → edge).
    Command(u32),
    /// Robot `r`'s plan (its host → every other robot host).
    Plan(u32),
    /// The MPCs' heartbeats (a robot host → edge, where the world waits for every MPC before
    /// its first tick).
    Heartbeat,
}

impl Topic {
    /// The key under the fleet's prefix, as iceoryx2 names the topic (`robot/2/plan`).
    pub fn key(self) -> String {
        match self {
            Self::Tracks => "tracks".into(),
            Self::Ellipses => "ellipses".into(),
            Self::State(r) => format!("robot/{r}/state"),
            Self::Command(r) => format!("robot/{r}/command"),
            Self::Plan(r) => format!("robot/{r}/plan"),
            Self::Heartbeat => "heartbeat".into(),
        }
    }
}

/// The hosts of a fleet: how many, and each robot's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    hosts: usize,
    robot_hosts: Vec<usize>,
}

/// What one host's link does.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Routes {
    /// Local topics sent to the other hosts.
    pub export: Vec<Topic>,
    /// Topics from other hosts published locally.
    pub import: Vec<Topic>,
}

impl Layout {
    /// `hosts` hosts, robot i on `robot_hosts[i]`. Every host but the edge must carry a robot
    /// (a host with nothing to run is a mistake in the layout).
    pub fn new(hosts: usize, robot_hosts: Vec<usize>) -> Result<Self> {
        if hosts == 0 {
            return Err(LinkError::Usage("a fleet needs at least one host".into()));
        }
        if let Some(&h) = robot_hosts.iter().find(|&&h| h >= hosts) {
            return Err(LinkError::Usage(format!(
                "--robot-hosts: host {h} out of range 0..{hosts}"
            )));
        }
        if let Some(empty) = (1..hosts).find(|h| !robot_hosts.contains(h)) {
            return Err(LinkError::Usage(format!(
                "--robot-hosts: host {empty} carries no robot"
            )));
        }
        Ok(Self { hosts, robot_hosts })
    }

    /// Robots spread over `hosts` hosts in turn: robot i on host i mod hosts.
    pub fn round_robin(hosts: usize, robots: usize) -> Result<Self> {
        Self::new(hosts, (0..robots).map(|i| i % hosts.max(1)).collect())
    }

    /// Number of hosts.
    pub fn hosts(&self) -> usize {
        self.hosts
    }

    /// Robot `r`'s host.
    pub fn host_of(&self, robot: usize) -> usize {
        self.robot_hosts[robot]
    }

    /// The robots on `host`.
    pub fn robots_on(&self, host: usize) -> impl Iterator<Item = u32> + '_ {
        (0..self.robot_hosts.len() as u32).filter(move |&r| self.robot_hosts[r as usize] == host)
    }

    /// Every robot's host, in robot order.
    pub fn robot_hosts(&self) -> &[usize] {
        &self.robot_hosts
    }

    /// Where `topic` is made.
    fn producer(&self, topic: Topic) -> Option<usize> {
        match topic {
            Topic::Tracks | Topic::Ellipses | Topic::State(_) => Some(0),
            Topic::Command(r) | Topic::Plan(r) => Some(self.robot_hosts[r as usize]),
            Topic::Heartbeat => None,
        }
    }

    /// Whether `host` needs `topic`.
    fn consumes(&self, host: usize, topic: Topic) -> bool {
        let has_robots = self.robots_on(host).next().is_some();
        match topic {
            Topic::Tracks | Topic::Ellipses | Topic::Plan(_) => has_robots,
            Topic::State(r) => self.robot_hosts[r as usize] == host,
            Topic::Command(_) => host == 0,
            Topic::Heartbeat => host == 0,
        }
    }

    /// What `host`'s link sends out and takes in: a topic goes out from its producer when
    /// another host needs it, and comes in where it is needed but made elsewhere.
    pub fn routes(&self, host: usize) -> Routes {
        let robots = self.robot_hosts.len() as u32;
        let mut topics = vec![Topic::Tracks, Topic::Ellipses];
        topics
            .extend((0..robots).flat_map(|r| [Topic::State(r), Topic::Command(r), Topic::Plan(r)]));
        let mut routes = Routes::default();
        for t in topics {
            let Some(maker) = self.producer(t) else {
                continue;
            };
            let elsewhere = (0..self.hosts).any(|h| h != maker && self.consumes(h, t));
            if maker == host && elsewhere {
                routes.export.push(t);
            } else if maker != host && self.consumes(host, t) {
                routes.import.push(t);
            }
        }
        // The MPC heartbeats of a robot host go to the edge for its start barrier.
        if host != 0 && self.robots_on(host).next().is_some() {
            routes.export.push(Topic::Heartbeat);
        } else if host == 0 && self.hosts > 1 {
            routes.import.push(Topic::Heartbeat);
        }
        routes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Topic::*;

    #[test]
    fn three_hosts_one_robot_each() {
        let l = Layout::round_robin(3, 3).unwrap();
        assert_eq!(l.robot_hosts(), &[0, 1, 2]);
        let edge = l.routes(0);
        // The edge sends what robots 1 and 2 need and takes in their commands and plans.
        assert_eq!(
            edge.export,
            vec![Tracks, Ellipses, Plan(0), State(1), State(2)]
        );
        assert_eq!(
            edge.import,
            vec![Command(1), Plan(1), Command(2), Plan(2), Heartbeat]
        );
        let one = l.routes(1);
        assert_eq!(one.export, vec![Command(1), Plan(1), Heartbeat]);
        assert_eq!(
            one.import,
            vec![Tracks, Ellipses, Plan(0), State(1), Plan(2)]
        );
    }

    #[test]
    fn an_edge_without_robots_sends_no_plans_and_one_host_links_nothing() {
        let l = Layout::new(2, vec![1, 1]).unwrap();
        let edge = l.routes(0);
        assert_eq!(edge.export, vec![Tracks, Ellipses, State(0), State(1)]);
        assert_eq!(edge.import, vec![Command(0), Command(1), Heartbeat]);
        // Both robots on host 1: their plans stay local.
        assert_eq!(l.routes(1).export, vec![Command(0), Command(1), Heartbeat]);
        assert_eq!(
            Layout::round_robin(1, 3).unwrap().routes(0),
            Routes::default()
        );
    }

    #[test]
    fn bad_layouts_are_refused() {
        assert!(Layout::new(2, vec![0, 2]).is_err());
        assert!(
            Layout::new(3, vec![0, 1]).is_err(),
            "host 2 carries no robot"
        );
        assert!(Layout::new(0, vec![]).is_err());
    }
}
