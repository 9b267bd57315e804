//! One real hop through iceoryx2: a `Tracks` message is written into a loaned shared-memory
//! sample, sent, received in the same process and converted back.
//!
//! Isolation follows notes/iceoryx2.md §5.3: a unique run prefix goes both into the service
//! name and into the iceoryx2 `global.prefix`, so parallel test binaries (or a pipeline running
//! on the same machine) can neither collide on port limits nor clean up each other's nodes.

use fonav_shared_types::Track;
use fonav_shared_types::wire::{self, Header, ProcessKind, ServicePrefix, Tracks};
use glam::DVec2;
use iceoryx2::prelude::*;
use std::time::{Duration, Instant};

/// A prefix no other test process uses: pid + a nanosecond reading.
fn unique_prefix(test: &str) -> ServicePrefix {
    let prefix = format!("t{}_{}_{}", std::process::id(), wire::monotonic_ns(), test);
    ServicePrefix::new(&prefix).expect("valid prefix")
}

/// Removes the files this run's prefix leaves behind in /dev/shm (iceoryx2 keeps one
/// `global_mgmt` object per prefix by design; without this, every test run adds one).
fn remove_shm_leftovers(prefix: &ServicePrefix) {
    let start = format!("fonav_{prefix}_");
    let Ok(dir) = std::fs::read_dir("/dev/shm") else {
        return;
    };
    for entry in dir.flatten() {
        if entry.file_name().to_string_lossy().starts_with(&start) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

#[test]
fn tracks_cross_shared_memory_intact() -> Result<(), Box<dyn std::error::Error>> {
    let prefix = unique_prefix("tracks");
    let result = publish_and_receive(&prefix);
    remove_shm_leftovers(&prefix);
    result
}

fn publish_and_receive(prefix: &ServicePrefix) -> Result<(), Box<dyn std::error::Error>> {
    set_log_level(LogLevel::Error);
    let node = NodeBuilder::new()
        .config(&prefix.iceoryx_config())
        // iceoryx2 would otherwise trap SIGINT/SIGTERM after its first wait (notes §5.6).
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()?;

    // Every limit explicit: the defaults reserve ~34 samples per publisher (notes §1.4).
    let service = node
        .service_builder(&wire::services::tracks(prefix))
        .publish_subscribe::<Tracks>()
        .max_publishers(1)
        .max_subscribers(1)
        .max_nodes(2)
        .history_size(1)
        .subscriber_max_buffer_size(2)
        .subscriber_max_borrowed_samples(1)
        .enable_safe_overflow(true)
        .create()?;
    let publisher = service.publisher_builder().max_loaned_samples(1).create()?;
    let subscriber = service
        .subscriber_builder()
        .buffer_size(2)
        .history_request(1)
        .create()?;

    let tracks = vec![
        Track {
            id: 7,
            history: vec![DVec2::new(1.5, 2.0), DVec2::new(1.75, 2.25)],
        },
        Track {
            id: 3,
            history: (0..10).map(|i| DVec2::new(f64::from(i), -0.5)).collect(),
        },
    ];
    let source = ProcessKind::Tool.source_id(1);

    // Zero-copy path: loan a (default-initialised) sample and fill it in place.
    let mut sample = publisher.loan()?;
    sample
        .payload_mut()
        .fill_from_tracks(Header::at(42, 123_456_789, source), &tracks)?;
    sample.send()?;

    // Same process, so the sample is normally there at once; the loop only guards against a
    // connection that is still being set up.
    let deadline = Instant::now() + Duration::from_secs(2);
    let received = loop {
        if let Some(s) = subscriber.receive()? {
            break s;
        }
        assert!(Instant::now() < deadline, "no sample within 2 s");
        std::thread::sleep(Duration::from_millis(1));
    };

    let msg: &Tracks = received.payload();
    assert_eq!(msg.header.tick, 42);
    assert_eq!(msg.header.stamp_ns, 123_456_789);
    assert_eq!(msg.header.schema, wire::SCHEMA_VERSION);
    assert_eq!(msg.header.source, source);
    assert_eq!(msg.people[0].id, 7);
    assert_eq!(msg.people[0].valid, 1);
    assert_eq!(msg.people[0].history[..2], [[1.5, 2.0], [1.75, 2.25]]);
    assert_eq!(msg.people[1].id, 3);
    assert_eq!(msg.people[1].len, 8);
    assert_eq!(msg.people[1].history[0], [2.0, -0.5]);
    assert_eq!(msg.people[2].valid, 0);

    let mut out = Vec::new();
    msg.to_tracks(&mut out)?;
    assert_eq!(out[0], tracks[0]);
    assert_eq!(out[1].id, 3);
    assert_eq!(out[1].history, tracks[1].history[2..]);

    assert!(
        subscriber.receive()?.is_none(),
        "exactly one sample was sent"
    );
    Ok(())
}
