//! The iceoryx2 side: service set-up shared by both processes (so that `open()` finds exactly
//! what `create()` made), the publisher and the receiver.

use crate::probe::{self, IDLE_TIMEOUT, Job, Recorder, Row};
use crate::{BoxResult, Transport};
use fonav_shared_types::wire::{self, ServicePrefix};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};
use std::time::{Duration, Instant};

/// Subscriber queue depth: small, as in the pipeline; pacing keeps it from overflowing.
const BUFFER: usize = 4;

type HopService = publish_subscribe::PortFactory<ipc::Service, [u8], ()>;
type HopEvent = event::PortFactory<ipc::Service>;

fn make_node(prefix: &ServicePrefix) -> BoxResult<Node<ipc::Service>> {
    Ok(NodeBuilder::new()
        .config(&prefix.iceoryx_config())
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()?)
}

fn hop_name(prefix: &ServicePrefix) -> BoxResult<ServiceName> {
    Ok(ServiceName::new(&format!("fonav/{prefix}/bench/hop"))?)
}

/// The hop topic: every limit explicit (the defaults would reserve 34 × 8 MiB per publisher;
/// these give 1 × (4 + 1) + 1 = 6 samples).
fn hop_service(
    node: &Node<ipc::Service>,
    prefix: &ServicePrefix,
    create: bool,
) -> BoxResult<HopService> {
    let b = node
        .service_builder(&hop_name(prefix)?)
        .publish_subscribe::<[u8]>()
        .max_publishers(1)
        .max_subscribers(1)
        .max_nodes(2)
        .history_size(0)
        .subscriber_max_buffer_size(BUFFER)
        .subscriber_max_borrowed_samples(1)
        .enable_safe_overflow(true);
    Ok(if create { b.create()? } else { b.open()? })
}

/// The event service paired with the topic (same name), for the WaitSet wake-up.
fn hop_event(
    node: &Node<ipc::Service>,
    prefix: &ServicePrefix,
    create: bool,
) -> BoxResult<HopEvent> {
    let b = node
        .service_builder(&hop_name(prefix)?)
        .event()
        .max_notifiers(1)
        .max_listeners(1)
        .max_nodes(2);
    Ok(if create { b.create()? } else { b.open()? })
}

/// Removes what a run prefix leaves in /dev/shm (iceoryx2 keeps one object per prefix).
fn remove_shm_leftovers(prefix: &ServicePrefix) {
    let start = format!("fonav_{prefix}_");
    for entry in std::fs::read_dir("/dev/shm")
        .into_iter()
        .flatten()
        .flatten()
    {
        if entry.file_name().to_string_lossy().starts_with(&start) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Child process: opens the services under `prefix` and publishes `job.total()` samples.
pub fn publish(job: &Job, prefix: &str) -> BoxResult<()> {
    let prefix = ServicePrefix::new(prefix)?;
    let node = make_node(&prefix)?;
    let service = hop_service(&node, &prefix, false)?;
    let publisher = service
        .publisher_builder()
        .initial_max_slice_len(job.size)
        // Static: sized once for this payload, no re-allocation (and no lost sample) later.
        .allocation_strategy(AllocationStrategy::Static)
        .max_loaned_samples(1)
        .create()?;
    let event = hop_event(&node, &prefix, false)?;
    let notifier = match job.transport {
        Transport::ShmWaitset => Some(event.notifier_builder().create()?),
        _ => None,
    };
    // The "producer's output", copied into the loaned sample every time as a real producer
    // (e.g. the predictor writing its map stack) would.
    let src = vec![0xA5u8; job.size];
    probe::paced(job, |seq| {
        let mut sample = publisher
            .loan_slice_uninit(src.len())?
            .write_from_slice(&src);
        let payload = sample.payload_mut();
        probe::write_stamp(payload, seq);
        sample.send()?;
        if let Some(n) = &notifier {
            n.notify()?;
        }
        Ok(())
    })?;
    // Keep the publisher (and its segment) alive until the receiver is done with it.
    probe::wait_for_stdin_eof();
    Ok(())
}

/// Receiver: creates the services (the long-lived side creates, the child only opens: notes
/// §3.6), starts the publisher and records every sample's hop.
pub fn run(job: &Job) -> BoxResult<Row> {
    static RUN: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let n = RUN.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let prefix = ServicePrefix::new(&format!("hop{}_{n}", std::process::id()))?;
    let result = receive(job, &prefix);
    remove_shm_leftovers(&prefix);
    result
}

fn receive(job: &Job, prefix: &ServicePrefix) -> BoxResult<Row> {
    let node = make_node(prefix)?;
    let service = hop_service(&node, prefix, true)?;
    let event = hop_event(&node, prefix, true)?;
    let subscriber = service.subscriber_builder().buffer_size(BUFFER).create()?;
    let listener = event.listener_builder().create()?;
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()?;
    let _guard = waitset.attach_notification(&listener)?;
    let waits = job.transport == Transport::ShmWaitset;

    let mut rec = Recorder::new(*job)?;
    let (child, stdin) = probe::spawn_publisher(job, prefix.as_str())?;
    let mut last = Instant::now();
    let mut spins = 0u32;
    while !rec.done() {
        if waits {
            waitset.wait_and_process_once_with_timeout(
                |_| CallbackProgression::Continue,
                Duration::from_millis(100),
            )?;
            // Drain, or the fd stays readable and every later wait returns at once.
            listener.try_wait(|_| {})?;
        }
        let mut got = false;
        while let Some(sample) = subscriber.receive()? {
            rec.record(sample.payload(), wire::monotonic_ns());
            got = true;
        }
        if got {
            last = Instant::now();
            continue;
        }
        spins = spins.wrapping_add(1);
        // Reading the clock on every spin would slow the poll loop down.
        if (waits || spins.is_multiple_of(4096)) && last.elapsed() > IDLE_TIMEOUT {
            break;
        }
        std::hint::spin_loop();
    }
    probe::finish(child, stdin)?;
    Ok(rec.row())
}
