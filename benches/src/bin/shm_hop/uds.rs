//! The copy-based alternative: the same messages over a Unix stream socket.

use crate::probe::{self, IDLE_TIMEOUT, Job, Recorder, Row};
use crate::{BoxResult, Transport};
use fonav_shared_types::wire;
use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::time::{Duration, Instant};

/// Child process: connects to `path` and writes `job.total()` messages.
pub fn publish(job: &Job, path: &str) -> BoxResult<()> {
    let mut stream = UnixStream::connect(path)?;
    // Same producer work as the shm publisher: copy the output into the outgoing buffer.
    let src = vec![0xA5u8; job.size];
    let mut buf = vec![0u8; job.size];
    probe::paced(job, |seq| {
        buf.copy_from_slice(&src);
        probe::write_stamp(&mut buf, seq);
        stream.write_all(&buf)?;
        Ok(())
    })?;
    probe::wait_for_stdin_eof();
    Ok(())
}

/// Receiver: listens, starts the publisher, reads whole messages and records their hop.
pub fn run(job: &Job) -> BoxResult<Row> {
    let path = std::env::temp_dir().join(format!(
        "fonav-shm-hop-{}-{}.sock",
        std::process::id(),
        job.size
    ));
    let _ = std::fs::remove_file(&path);
    let listener = UnixListener::bind(&path)?;
    let endpoint = path.to_str().ok_or("temp dir is not UTF-8")?;
    let (mut child, stdin) = probe::spawn_publisher(job, endpoint)?;

    // Accept without blocking forever on a publisher that failed to start.
    listener.set_nonblocking(true)?;
    let accept_deadline = Instant::now() + IDLE_TIMEOUT;
    let accepted: BoxResult<UnixStream> = loop {
        match listener.accept() {
            Ok((s, _)) => break Ok(s),
            Err(e) if e.kind() == ErrorKind::WouldBlock && Instant::now() < accept_deadline => {
                if let Some(status) = child.try_wait()? {
                    break Err(format!("publisher exited early with {status}").into());
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            Err(e) => break Err(e.into()),
        }
    };
    let _ = std::fs::remove_file(&path);
    let mut stream = accepted?;
    let polls = job.transport == Transport::UdsPoll;
    stream.set_nonblocking(polls)?;
    if !polls {
        stream.set_read_timeout(Some(IDLE_TIMEOUT))?;
    }

    let mut rec = Recorder::new(*job)?;
    let mut buf = vec![0u8; job.size];
    while !rec.done() && read_message(&mut stream, &mut buf)? {
        rec.record(&buf, wire::monotonic_ns());
    }
    probe::finish(child, stdin)?;
    Ok(rec.row())
}

/// Reads exactly `buf.len()` bytes, spinning on a non-blocking socket and sleeping on a
/// blocking one; `Ok(false)` on end of stream or after [`IDLE_TIMEOUT`] without a byte.
fn read_message(stream: &mut UnixStream, buf: &mut [u8]) -> BoxResult<bool> {
    let mut filled = 0;
    let mut last_byte = Instant::now();
    while filled < buf.len() {
        match stream.read(&mut buf[filled..]) {
            Ok(0) => return Ok(false),
            Ok(n) => {
                filled += n;
                last_byte = Instant::now();
            }
            // Non-blocking: nothing yet. Blocking: the read timeout expired.
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                if last_byte.elapsed() > IDLE_TIMEOUT {
                    return Ok(false);
                }
                std::hint::spin_loop();
            }
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(e.into()),
        }
    }
    Ok(true)
}
