//! The DDS side: one ROS 2 node (`/fonav_bridge`) on `ros2-client` (RustDDS: no ROS install),
//! its subscriptions and publishers as `[ros2]` names them, with one QoS for every topic.

use crate::error::Ros2Error;
use crate::machine::Arrived;
use crate::msg::{MarkerArray, Odometry, Path, RosMessage, Twist, TwistStamped};
use crate::people::PeopleAdapter;
use fonav_rt_config::Ros2Config;
use fonav_shared_types::wire::monotonic_ns;
use ros2_client::dds::{Context, ContextOptions, Node, Publisher, Subscription};
use ros2_client::qos::{History, Reliability, WhenFull};
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// What arrived since the last look, the latest of each kind.
pub struct Latest<M> {
    /// The latest people message.
    pub people: Option<Arrived<M>>,
    /// The latest odometry.
    pub odom: Option<Arrived<Odometry>>,
    /// Odometry messages received in all (lockstep opens a tick on each new one).
    pub odom_count: u64,
    /// A route that arrived and is not yet taken.
    pub route: Option<Path>,
}

impl<M> Default for Latest<M> {
    fn default() -> Self {
        Self {
            people: None,
            odom: None,
            odom_count: 0,
            route: None,
        }
    }
}

/// The bridge's ROS 2 node and topics.
pub struct Dds<A: PeopleAdapter> {
    // Kept alive: dropping the node or context ends the participant.
    _context: Context,
    _node: Node,
    people: Subscription<A::Message>,
    odom: Subscription<Odometry>,
    route: Subscription<Path>,
    cmd_vel: CmdVel,
    plan: Publisher<Path>,
    markers: Publisher<MarkerArray>,
    /// Messages that failed to decode (counted, warned about).
    pub decode_errors: u64,
}

enum CmdVel {
    Plain(Publisher<Twist>),
    Stamped(Publisher<TwistStamped>),
}

fn qos(cfg: &Ros2Config) -> QosProfile {
    let q = QosProfile::publisher_default().history(History::KeepLast {
        depth: cfg.history_depth,
    });
    if cfg.reliable {
        q.reliability(Reliability::Reliable {
            when_full: WhenFull::DEFAULT,
        })
    } else {
        q.reliability(Reliability::BestEffort)
    }
}

impl<A: PeopleAdapter> Dds<A> {
    /// Joins DDS domain `cfg.domain_id` and creates every topic.
    pub fn open(cfg: &Ros2Config) -> Result<Self, Ros2Error> {
        let dds = |what: &str, e: &dyn std::fmt::Debug| Ros2Error::Dds(format!("{what}: {e:?}"));
        let context = Context::with_options(ContextOptions::new().domain_id(cfg.domain_id))
            .map_err(|e| dds("joining the DDS domain", &e))?;
        let name = NodeName::new("/", "fonav_bridge").map_err(|e| dds("node name", &e))?;
        let mut node = context
            .new_node(name, NodeOptions::new().enable_rosout(false))
            .map_err(|e| dds("creating the node", &e))?;
        let q = qos(cfg);
        let topic = |key: &str, name: &str, package: &str, ty: &str| {
            let n = Name::parse(name).map_err(|e| dds(key, &e))?;
            node.create_topic(&n, MessageTypeName::new(package, ty), &q)
                .map_err(|e| dds(key, &e))
        };
        let t_people = topic(
            "ros2.people_topic",
            &cfg.people_topic,
            A::Message::PACKAGE,
            A::Message::NAME,
        )?;
        let t_odom = topic(
            "ros2.odom_topic",
            &cfg.odom_topic,
            Odometry::PACKAGE,
            Odometry::NAME,
        )?;
        let t_route = topic(
            "ros2.route_topic",
            &cfg.route_topic,
            Path::PACKAGE,
            Path::NAME,
        )?;
        let t_plan = topic(
            "ros2.plan_topic",
            &cfg.plan_topic,
            Path::PACKAGE,
            Path::NAME,
        )?;
        let t_markers = topic(
            "ros2.markers_topic",
            &cfg.markers_topic,
            MarkerArray::PACKAGE,
            MarkerArray::NAME,
        )?;
        let (pkg, ty) = if cfg.cmd_vel_stamped {
            (TwistStamped::PACKAGE, TwistStamped::NAME)
        } else {
            (Twist::PACKAGE, Twist::NAME)
        };
        let t_cmd = topic("ros2.cmd_vel_topic", &cfg.cmd_vel_topic, pkg, ty)?;
        let sub = |e| dds("creating a subscription", &e);
        let publ = |e| dds("creating a publisher", &e);
        let cmd_vel = if cfg.cmd_vel_stamped {
            CmdVel::Stamped(node.create_publisher(&t_cmd, None).map_err(publ)?)
        } else {
            CmdVel::Plain(node.create_publisher(&t_cmd, None).map_err(publ)?)
        };
        Ok(Self {
            people: node.create_subscription(&t_people, None).map_err(sub)?,
            odom: node.create_subscription(&t_odom, None).map_err(sub)?,
            route: node.create_subscription(&t_route, None).map_err(sub)?,
            plan: node.create_publisher(&t_plan, None).map_err(publ)?,
            markers: node.create_publisher(&t_markers, None).map_err(publ)?,
            cmd_vel,
            _node: node,
            _context: context,
            decode_errors: 0,
        })
    }

    /// Takes everything that arrived into `latest` (never blocks).
    pub fn poll(&mut self, latest: &mut Latest<A::Message>) {
        let now = monotonic_ns();
        let mut errors = 0;
        take_all(&self.people, &mut errors, |m| {
            latest.people = Some(Arrived { msg: m, at_ns: now })
        });
        take_all(&self.odom, &mut errors, |m| {
            latest.odom = Some(Arrived { msg: m, at_ns: now });
            latest.odom_count += 1;
        });
        take_all(&self.route, &mut errors, |m| latest.route = Some(m));
        if errors > 0 {
            self.decode_errors += errors;
            tracing::warn!(
                "{errors} ROS 2 messages could not be decoded ({} in all)",
                self.decode_errors
            );
        }
    }

    /// Sends a velocity command (stamped with `stamp_ns` in `frame` when `cmd_vel_stamped`).
    pub fn send_cmd_vel(&self, twist: Twist, stamp_ns: u64, frame: &str) {
        let r = match &self.cmd_vel {
            CmdVel::Plain(p) => p.publish(twist).map_err(|e| e.to_string()),
            CmdVel::Stamped(p) => p
                .publish(TwistStamped {
                    header: crate::convert::header(stamp_ns, frame),
                    twist,
                })
                .map_err(|e| e.to_string()),
        };
        if let Err(e) = r {
            tracing::warn!("cmd_vel not sent: {e}");
        }
    }

    /// Sends the plan and the markers.
    pub fn send_plan(&self, plan: Path, markers: MarkerArray) {
        publish(&self.plan, plan, "plan");
        publish(&self.markers, markers, "markers");
    }
}

fn publish<M: Serialize>(p: &Publisher<M>, m: M, what: &str) {
    if let Err(e) = p.publish(m) {
        tracing::warn!("{what} not sent: {e}");
    }
}

fn take_all<M: DeserializeOwned + 'static>(
    s: &Subscription<M>,
    errors: &mut u64,
    mut each: impl FnMut(M),
) {
    loop {
        match s.take() {
            Ok(Some((m, _))) => each(m),
            Ok(None) => return,
            Err(_) => *errors += 1,
        }
    }
}
