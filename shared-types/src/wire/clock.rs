//! The publish timestamp: `CLOCK_MONOTONIC`, shared by every process on the machine.
//!
//! `std::time::Instant` reads the same clock on Linux but cannot be turned into a number that
//! another process understands, so the header needs the raw value. It comes from `libc`'s
//! `clock_gettime` (libc is already in the build through iceoryx2).

/// Nanoseconds of `CLOCK_MONOTONIC` (Linux): the same time base in every process on this
/// machine, unaffected by wall-clock changes. Publishers stamp [`Header::stamp_ns`] with it and
/// receivers subtract it from their own reading to get a message's age.
///
/// [`Header::stamp_ns`]: super::Header::stamp_ns
#[cfg(target_os = "linux")]
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable `struct timespec`; clock_gettime writes only into it.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    // CLOCK_MONOTONIC always exists on Linux, so rc != 0 cannot happen; 0 keeps it panic-free.
    if rc != 0 {
        return 0;
    }
    (ts.tv_sec as u64)
        .wrapping_mul(1_000_000_000)
        .wrapping_add(ts.tv_nsec as u64)
}

#[cfg(not(target_os = "linux"))]
pub fn monotonic_ns() -> u64 {
    use std::sync::OnceLock;
    use std::time::Instant;
    static ANCHOR: OnceLock<Instant> = OnceLock::new();
    ANCHOR.get_or_init(Instant::now).elapsed().as_nanos() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_monotonic_and_in_nanoseconds() {
        let a = monotonic_ns();
        std::thread::sleep(std::time::Duration::from_millis(2));
        let b = monotonic_ns();
        assert!(b > a);
        // 2 ms of sleep is ≥ 2e6 ns and (even on a loaded machine) well under 10 s.
        assert!(b - a >= 2_000_000, "{}", b - a);
        assert!(b - a < 10_000_000_000, "{}", b - a);
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn agrees_with_instant() {
        // std's Instant reads CLOCK_MONOTONIC too: the elapsed time measured both ways must agree.
        let (i0, m0) = (std::time::Instant::now(), monotonic_ns());
        std::thread::sleep(std::time::Duration::from_millis(5));
        let (m1, i1) = (monotonic_ns(), std::time::Instant::now());
        let by_instant = (i1 - i0).as_nanos() as u64;
        assert!((m1 - m0) <= by_instant, "{} > {}", m1 - m0, by_instant);
    }
}
