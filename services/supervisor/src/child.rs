//! How the supervisor's children are started: with a death signal, so none outlives it.

use std::process::Command;

/// A child started by `cmd` gets SIGTERM (each service's own clean stop) when the supervisor
/// dies, even by SIGKILL, instead of running on unsupervised under init; one whose supervisor
/// died before the signal was armed exits at once. Linux sends it when the *thread* that forked
/// exits: the supervisor spawns and restarts from the one thread that polls.
pub fn die_with_parent(cmd: &mut Command) {
    use std::os::unix::process::CommandExt;
    let parent = std::process::id();
    // SAFETY: between fork and exec the closure makes only async-signal-safe calls (prctl(2),
    // getppid(2), _exit(2)) and allocates nothing.
    unsafe {
        cmd.pre_exec(move || {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if libc::getppid() as u32 != parent {
                libc::_exit(0);
            }
            Ok(())
        });
    }
}
