//! Every topic's iceoryx2 service with its QoS, in one place, so that the supervisor that creates
//! the services and every process that opens them ask for exactly the same thing (a mismatch is
//! refused by iceoryx2 at open).
//!
//! Limits are explicit (the defaults reserve 34 samples per publisher, notes §1.4) and leave room
//! for one dead, not yet cleaned-up instance of every restartable process. Safe overflow stays on
//! everywhere: with it off, a subscriber killed while its queue is full blocks `send()` (notes
//! §3.5). Every topic is paired with an event service of the same name for the wake-up.

use crate::error::{Error, Result, ipc};
use fonav_shared_types::wire::services as names;
use fonav_shared_types::wire::{
    CommandMsg, EllipseSet, Heartbeat, PlanMsg, ProbMapStackHeader, RobotState, RouteMsg,
    ServicePrefix, Tracks,
};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};
use std::fmt::Debug;

/// The iceoryx2 service variant fonav uses between processes.
pub type Ipc = ipc::Service;

/// A publish-subscribe service of `T` (no user header).
pub type Topic<T> = publish_subscribe::PortFactory<Ipc, T, ()>;

/// The probability-map stack service: `[f32]` with a [`ProbMapStackHeader`].
pub type MapTopic = publish_subscribe::PortFactory<Ipc, [f32], ProbMapStackHeader>;

/// Largest map stack, in `f32`s: `MAX_PEOPLE` people × 20 maps × 64 × 64 pixels (5.2 MB).
pub const MAX_STACK_LEN: usize = fonav_shared_types::wire::MAX_PEOPLE * 20 * 64 * 64;

/// Most robots a run may have (sizes the plan and ellipse topics).
pub const MAX_ROBOTS: usize = 8;

/// Limits of one topic.
#[derive(Debug, Clone, Copy)]
struct Qos {
    publishers: usize,
    subscribers: usize,
    history: usize,
    buffer: usize,
}

impl Qos {
    /// Nodes that may hold the service: every port's process, the supervisor and dead ones.
    fn nodes(self) -> usize {
        self.publishers + self.subscribers + 2
    }
}

// Subscribers: predictor, grouper and every MPC (its detour needs the people now), twice over.
const TRACKS: Qos = Qos {
    publishers: 2,
    subscribers: 2 * (2 + MAX_ROBOTS),
    history: 1,
    buffer: 2,
};
const PROBMAPS: Qos = Qos {
    publishers: 2,
    subscribers: 2,
    history: 1,
    buffer: 2,
};
const ELLIPSES: Qos = Qos {
    publishers: 2,
    subscribers: 2 * MAX_ROBOTS,
    history: 1,
    buffer: 2,
};
const STATE: Qos = Qos {
    publishers: 2,
    subscribers: 3,
    history: 1,
    buffer: 2,
};
// A command is never overwritten before the world has read it: one per tick, read every tick.
const COMMAND: Qos = Qos {
    publishers: 2,
    subscribers: 3,
    history: 0,
    buffer: 4,
};
const PLAN: Qos = Qos {
    publishers: 2,
    subscribers: 2 * MAX_ROBOTS,
    history: 1,
    buffer: 2,
};
// History 1: an MPC restarted after a route came still gets it.
const ROUTE: Qos = Qos {
    publishers: 2,
    subscribers: 3,
    history: 1,
    buffer: 2,
};
const HEARTBEAT: Qos = Qos {
    publishers: 4 * MAX_ROBOTS + 8,
    subscribers: 3,
    history: 0,
    buffer: 64,
};

fn open_topic<T: Debug + ZeroCopySend + 'static>(
    node: &Node<Ipc>,
    name: &ServiceName,
    q: Qos,
) -> Result<Topic<T>> {
    node.service_builder(name)
        .publish_subscribe::<T>()
        .max_publishers(q.publishers)
        .max_subscribers(q.subscribers)
        .max_nodes(q.nodes())
        .history_size(q.history)
        .subscriber_max_buffer_size(q.buffer)
        .subscriber_max_borrowed_samples(1)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(|e| ipc(&format!("opening {name}"), &e))
}

/// The event service paired with topic `name`.
fn open_event(node: &Node<Ipc>, name: &ServiceName, q: Qos) -> Result<event::PortFactory<Ipc>> {
    node.service_builder(name)
        .event()
        .max_notifiers(q.publishers + 2)
        .max_listeners(q.subscribers + 2)
        .max_nodes(q.nodes() + 2)
        .open_or_create()
        .map_err(|e| ipc(&format!("opening event {name}"), &e))
}

/// A topic's service and its event service, kept together.
pub struct Channel<T: ?Sized + Debug + IceoryxSend, H: Debug + ZeroCopySend = ()> {
    /// The publish-subscribe service.
    pub topic: publish_subscribe::PortFactory<Ipc, T, H>,
    /// The paired event service.
    pub event: event::PortFactory<Ipc>,
    name: ServiceName,
}

impl<T: ?Sized + Debug + IceoryxSend, H: Debug + ZeroCopySend> Channel<T, H> {
    /// The service name.
    pub fn name(&self) -> &ServiceName {
        &self.name
    }

    /// A listener for the wake-up.
    pub fn listener(&self) -> Result<Listener<Ipc>> {
        self.event
            .listener_builder()
            .create()
            .map_err(|e| ipc(&format!("listening on {}", self.name), &e))
    }

    /// A notifier for the wake-up.
    pub fn notifier(&self) -> Result<Notifier<Ipc>> {
        self.event
            .notifier_builder()
            .create()
            .map_err(|e| ipc(&format!("notifying on {}", self.name), &e))
    }
}

impl<T: Debug + ZeroCopySend + 'static> Channel<T> {
    fn open(node: &Node<Ipc>, name: ServiceName, q: Qos) -> Result<Self> {
        Ok(Self {
            topic: open_topic::<T>(node, &name, q)?,
            event: open_event(node, &name, q)?,
            name,
        })
    }

    /// A publisher lending one sample at a time.
    pub fn publisher(&self) -> Result<Publisher<Ipc, T, ()>> {
        self.topic
            .publisher_builder()
            .max_loaned_samples(1)
            .create()
            .map_err(|e| ipc(&format!("publishing on {}", self.name), &e))
    }

    /// A subscriber that also gets the latest sample sent before it joined.
    pub fn subscriber(&self) -> Result<Subscriber<Ipc, T, ()>> {
        let b = self.topic.subscriber_builder();
        let b = if self.topic.static_config().history_size() > 0 {
            b.history_request(1)
        } else {
            b
        };
        b.create()
            .map_err(|e| ipc(&format!("subscribing to {}", self.name), &e))
    }
}

/// `tracks`: world → predictor, grouper, every MPC.
pub fn tracks(node: &Node<Ipc>, p: &ServicePrefix) -> Result<Channel<Tracks>> {
    Channel::open(node, names::tracks(p), TRACKS)
}

/// `ellipses`: grouper → every MPC.
pub fn ellipses(node: &Node<Ipc>, p: &ServicePrefix) -> Result<Channel<EllipseSet>> {
    Channel::open(node, names::ellipses(p), ELLIPSES)
}

/// `robot/<id>/state`: world → that robot's MPC.
pub fn robot_state(node: &Node<Ipc>, p: &ServicePrefix, id: u32) -> Result<Channel<RobotState>> {
    Channel::open(node, names::robot_state(p, id), STATE)
}

/// `robot/<id>/command`: that robot's MPC → world.
pub fn robot_command(node: &Node<Ipc>, p: &ServicePrefix, id: u32) -> Result<Channel<CommandMsg>> {
    Channel::open(node, names::robot_command(p, id), COMMAND)
}

/// `robot/<id>/plan`: that robot's MPC → the other MPCs.
pub fn robot_plan(node: &Node<Ipc>, p: &ServicePrefix, id: u32) -> Result<Channel<PlanMsg>> {
    Channel::open(node, names::robot_plan(p, id), PLAN)
}

/// `robot/<id>/route`: a bridge → that robot's MPC (a route from outside replaces the mission's).
pub fn robot_route(node: &Node<Ipc>, p: &ServicePrefix, id: u32) -> Result<Channel<RouteMsg>> {
    Channel::open(node, names::robot_route(p, id), ROUTE)
}

/// `heartbeat`: every process → supervisor and world.
pub fn heartbeat(node: &Node<Ipc>, p: &ServicePrefix) -> Result<Channel<Heartbeat>> {
    Channel::open(node, names::heartbeat(p), HEARTBEAT)
}

/// `probmaps`: predictor → grouper, `[f32]` stacks of up to [`MAX_STACK_LEN`] values.
pub fn probmaps(node: &Node<Ipc>, p: &ServicePrefix) -> Result<Channel<[f32], ProbMapStackHeader>> {
    let name = names::probmaps(p);
    let q = PROBMAPS;
    let topic = node
        .service_builder(&name)
        .publish_subscribe::<[f32]>()
        .user_header::<ProbMapStackHeader>()
        .max_publishers(q.publishers)
        .max_subscribers(q.subscribers)
        .max_nodes(q.nodes())
        .history_size(q.history)
        .subscriber_max_buffer_size(q.buffer)
        .subscriber_max_borrowed_samples(1)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(|e| ipc(&format!("opening {name}"), &e))?;
    Ok(Channel {
        topic,
        event: open_event(node, &name, q)?,
        name,
    })
}

impl Channel<[f32], ProbMapStackHeader> {
    /// The stack publisher: its segment is sized once for the largest stack (Static
    /// allocation: no re-allocation, and no sample lost to one, mid-run).
    pub fn publisher(&self) -> Result<Publisher<Ipc, [f32], ProbMapStackHeader>> {
        self.topic
            .publisher_builder()
            .initial_max_slice_len(MAX_STACK_LEN)
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(1)
            .create()
            .map_err(|e| ipc(&format!("publishing on {}", self.name), &e))
    }

    /// The stack subscriber (gets the latest stack sent before it joined).
    pub fn subscriber(&self) -> Result<Subscriber<Ipc, [f32], ProbMapStackHeader>> {
        self.topic
            .subscriber_builder()
            .history_request(1)
            .create()
            .map_err(|e| ipc(&format!("subscribing to {}", self.name), &e))
    }
}

/// Every service of a run with `robots` robots, opened (created if absent) and held: the
/// supervisor calls this before it starts any child, so that no child is ever the creator and a
/// kill during start-up cannot leave a half-created service (notes §3.6).
pub struct AllServices {
    _tracks: Channel<Tracks>,
    _maps: Channel<[f32], ProbMapStackHeader>,
    _ellipses: Channel<EllipseSet>,
    _heartbeat: Channel<Heartbeat>,
    _robots: Vec<RobotChannels>,
}

/// One robot's services: state, command, plan, route.
type RobotChannels = (
    Channel<RobotState>,
    Channel<CommandMsg>,
    Channel<PlanMsg>,
    Channel<RouteMsg>,
);

impl AllServices {
    /// Opens or creates them all.
    pub fn open(node: &Node<Ipc>, p: &ServicePrefix, robots: usize) -> Result<Self> {
        if robots > MAX_ROBOTS {
            return Err(Error::Usage(format!(
                "{robots} robots; the pipeline supports at most {MAX_ROBOTS}"
            )));
        }
        Ok(Self {
            _tracks: tracks(node, p)?,
            _maps: probmaps(node, p)?,
            _ellipses: ellipses(node, p)?,
            _heartbeat: heartbeat(node, p)?,
            _robots: (0..robots as u32)
                .map(|id| {
                    Ok((
                        robot_state(node, p, id)?,
                        robot_command(node, p, id)?,
                        robot_plan(node, p, id)?,
                        robot_route(node, p, id)?,
                    ))
                })
                .collect::<Result<_>>()?,
        })
    }
}

/// A node with fonav's settings: isolated by `prefix`, iceoryx2's signal handling off (fonav
/// handles SIGTERM itself; notes §5.6).
pub fn make_node(prefix: &ServicePrefix, name: &str) -> Result<Node<Ipc>> {
    let node_name = NodeName::new(name).map_err(|e| ipc(&format!("node name {name}"), &e))?;
    NodeBuilder::new()
        .name(&node_name)
        .config(&prefix.iceoryx_config())
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
        .map_err(|e| ipc(&format!("creating node {name}"), &e))
}
