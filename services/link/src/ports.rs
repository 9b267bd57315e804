//! The iceoryx2 ends of a link, one per topic, behind two small traits so that the loop treats
//! states, plans and ellipse sets alike: an [`Outbound`] drains a local subscriber into bytes, an
//! [`Inbound`] publishes bytes from another host as a local sample. The bytes are the message's
//! own (`bytemuck`: every wire message is padding-free, any bit pattern is a value, and the
//! receiver's `validate` decides as for a local sample).

use crate::error::Result;
use crate::layout::Topic;
use fonav_ipc::{Ipc, ipc, ports};
use fonav_shared_types::wire::{Header, ProcessKind, ServicePrefix};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::fmt::Debug;

/// A local topic whose samples go to other hosts.
pub trait Outbound {
    /// The topic.
    fn topic(&self) -> Topic;
    /// Hands every queued sample's bytes to `send`, oldest first; returns how many.
    fn pump(&mut self, send: &mut dyn FnMut(&[u8])) -> Result<usize>;
}

/// A local topic fed from other hosts.
pub trait Inbound {
    /// Publishes `bytes` as one sample and wakes the topic's listeners; `false` when the bytes
    /// are not one message of the topic's type (counted by the caller, never published).
    fn publish(&mut self, bytes: &[u8]) -> Result<bool>;
}

struct Out<T: Debug + ZeroCopySend + 'static> {
    topic: Topic,
    sub: Subscriber<Ipc, T, ()>,
    keep: fn(&T) -> bool,
}

impl<T: Debug + ZeroCopySend + bytemuck::Pod> Outbound for Out<T> {
    fn topic(&self) -> Topic {
        self.topic
    }

    fn pump(&mut self, send: &mut dyn FnMut(&[u8])) -> Result<usize> {
        let mut n = 0;
        while let Some(s) = self
            .sub
            .receive()
            .map_err(|e| ipc(&format!("receiving {:?}", self.topic), &e))?
        {
            if (self.keep)(&s) {
                send(bytemuck::bytes_of(s.payload()));
                n += 1;
            }
        }
        Ok(n)
    }
}

struct In<T: Debug + ZeroCopySend + 'static> {
    topic: Topic,
    publisher: Publisher<Ipc, T, ()>,
    notifier: Notifier<Ipc>,
}

impl<T: Debug + ZeroCopySend + bytemuck::Pod> Inbound for In<T> {
    fn publish(&mut self, bytes: &[u8]) -> Result<bool> {
        if bytes.len() != size_of::<T>() {
            return Ok(false);
        }
        let what = |e: &dyn std::fmt::Display| ipc(&format!("publishing {:?}", self.topic), e);
        let sample = self.publisher.loan_uninit().map_err(|e| what(&e))?;
        let sample = sample.write_payload(bytemuck::pod_read_unaligned(bytes));
        sample.send().map_err(|e| what(&e))?;
        if let Err(e) = self.notifier.notify() {
            tracing::warn!("waking {:?}: {e}", self.topic);
        }
        Ok(true)
    }
}

fn keep_all<T>(_: &T) -> bool {
    true
}

/// Only the MPCs' heartbeats leave a robot host: the edge's world waits for them; the other
/// processes are their own host's supervisor's business.
fn mpc_beat(hb: &fonav_shared_types::wire::Heartbeat) -> bool {
    ProcessKind::split_source_id(hb.header.source).is_some_and(|(k, _)| k == ProcessKind::Mpc)
}

/// The outbound end of `topic` on this host's domain, and the topic's wake-up (kept apart: a
/// WaitSet borrows it for the whole loop).
pub fn outbound(
    node: &Node<Ipc>,
    p: &ServicePrefix,
    topic: Topic,
) -> Result<(Box<dyn Outbound>, Listener<Ipc>)> {
    fn make<T: Debug + ZeroCopySend + bytemuck::Pod>(
        topic: Topic,
        c: ports::Channel<T>,
        keep: fn(&T) -> bool,
    ) -> Result<(Box<dyn Outbound>, Listener<Ipc>)> {
        let out = Out {
            topic,
            sub: c.subscriber()?,
            keep,
        };
        Ok((Box::new(out), c.listener()?))
    }
    match topic {
        Topic::Tracks => make(topic, ports::tracks(node, p)?, keep_all),
        Topic::Ellipses => make(topic, ports::ellipses(node, p)?, keep_all),
        Topic::State(r) => make(topic, ports::robot_state(node, p, r)?, keep_all),
        Topic::Command(r) => make(topic, ports::robot_command(node, p, r)?, keep_all),
        Topic::Plan(r) => make(topic, ports::robot_plan(node, p, r)?, keep_all),
        Topic::Heartbeat => make(topic, ports::heartbeat(node, p)?, mpc_beat),
    }
}

/// The inbound end of `topic` on this host's domain.
pub fn inbound(node: &Node<Ipc>, p: &ServicePrefix, topic: Topic) -> Result<Box<dyn Inbound>> {
    fn make<T: Debug + ZeroCopySend + bytemuck::Pod>(
        topic: Topic,
        c: ports::Channel<T>,
    ) -> Result<Box<dyn Inbound>> {
        Ok(Box::new(In {
            topic,
            publisher: c.publisher()?,
            notifier: c.notifier()?,
        }))
    }
    match topic {
        Topic::Tracks => make(topic, ports::tracks(node, p)?),
        Topic::Ellipses => make(topic, ports::ellipses(node, p)?),
        Topic::State(r) => make(topic, ports::robot_state(node, p, r)?),
        Topic::Command(r) => make(topic, ports::robot_command(node, p, r)?),
        Topic::Plan(r) => make(topic, ports::robot_plan(node, p, r)?),
        Topic::Heartbeat => make(topic, ports::heartbeat(node, p)?),
    }
}

/// The header at the front of every message's bytes (`None`: too short to hold one).
pub fn header_of(bytes: &[u8]) -> Option<Header> {
    bytes
        .get(..size_of::<Header>())
        .map(bytemuck::pod_read_unaligned)
}
