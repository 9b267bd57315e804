//! CPU time of the calling thread, for costs that other threads' load must not inflate.
//!
//! `fonav eval` runs one episode per core, so a wall-clock stopwatch around an inference
//! also counts the time its thread waited for the other episodes. The thread's own CPU time
//! (`CLOCK_THREAD_CPUTIME_ID`) does not; latency budgets are checked on wall time elsewhere.

/// Nanoseconds of CPU time the calling thread has used (Linux; elsewhere, the monotonic clock,
/// which includes waiting).
#[cfg(target_os = "linux")]
pub fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable `struct timespec`; clock_gettime writes only into it.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    // The clock exists on every Linux since 2.6.12; 0 keeps a failure panic-free.
    if rc != 0 {
        return 0;
    }
    (ts.tv_sec as u64)
        .wrapping_mul(1_000_000_000)
        .wrapping_add(ts.tv_nsec as u64)
}

/// See the Linux version.
#[cfg(not(target_os = "linux"))]
pub fn thread_cpu_ns() -> u64 {
    crate::wire::monotonic_ns()
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    #[test]
    fn counts_work_on_this_thread_and_not_waiting() {
        // 20 ms of sleep uses (almost) no CPU; 20 ms of spinning uses at most 20 ms of it.
        let c0 = thread_cpu_ns();
        std::thread::sleep(Duration::from_millis(20));
        let slept = thread_cpu_ns() - c0;
        assert!(slept < 5_000_000, "sleeping used {slept} ns of CPU");

        let (w0, c0) = (Instant::now(), thread_cpu_ns());
        let mut x = 0u64;
        while w0.elapsed() < Duration::from_millis(20) {
            x = std::hint::black_box(x.wrapping_add(1));
        }
        let (spun, wall) = (thread_cpu_ns() - c0, w0.elapsed().as_nanos() as u64);
        assert!(
            spun > 0 && spun <= wall,
            "spinning: {spun} ns of CPU in {wall} ns"
        );
    }

    #[test]
    fn another_threads_work_does_not_count() {
        // The other thread spins until it has used 20 ms of CPU, however loaded the machine.
        let c0 = thread_cpu_ns();
        let other = std::thread::spawn(|| {
            let t0 = thread_cpu_ns();
            while thread_cpu_ns() - t0 < 20_000_000 {
                std::hint::black_box(0u64);
            }
        });
        other.join().expect("spinning thread");
        let ours = thread_cpu_ns() - c0;
        // Spawning and joining cost this thread well under the 20 ms the other one used.
        assert!(ours < 10_000_000, "the waiting thread used {ours} ns");
    }
}
