//! The launcher's wait for its children: woken by a child's exit itself (a pidfd per child,
//! `poll(2)`), not by a periodic timer, so the flight's end is seen at once and the launcher
//! does not take a CPU from the two loops every few milliseconds during the flight.

use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::process::Child;
use std::time::Duration;

/// Without pidfds (Linux < 5.3), the launcher looks this often.
const FALLBACK_PERIOD: Duration = Duration::from_millis(2);

/// One pidfd per child, `None` where the kernel gave none.
pub struct ExitWatch {
    fds: Vec<Option<OwnedFd>>,
}

impl ExitWatch {
    pub fn new(children: &[&Child]) -> Self {
        let fds = children
            .iter()
            .map(|c| {
                // SAFETY: pidfd_open(2) of our own, not yet reaped child; the fd it returns is
                // owned here and closed on drop.
                let fd = unsafe { libc::syscall(libc::SYS_pidfd_open, c.id() as libc::pid_t, 0) };
                (fd >= 0).then(|| unsafe { OwnedFd::from_raw_fd(fd as i32) })
            })
            .collect();
        Self { fds }
    }

    /// Returns when one of the children whose `running` flag is set exits (it can then be
    /// reaped without blocking), when `timeout` passes, or when a signal arrives (the
    /// launcher's Ctrl-C flag). Exited children must be flagged not running: their pidfd
    /// stays readable.
    pub fn wait(&self, running: &[bool], timeout: Duration) {
        let mut polled: Vec<libc::pollfd> = Vec::with_capacity(self.fds.len());
        for (fd, _) in self.fds.iter().zip(running).filter(|(_, r)| **r) {
            match fd {
                Some(fd) => polled.push(libc::pollfd {
                    fd: fd.as_raw_fd(),
                    events: libc::POLLIN,
                    revents: 0,
                }),
                None => {
                    std::thread::sleep(FALLBACK_PERIOD.min(timeout));
                    return;
                }
            }
        }
        if polled.is_empty() {
            return;
        }
        let ms = timeout.as_millis().min(i32::MAX as u128) as i32;
        // SAFETY: `polled` is a valid array of pollfd of its length; EINTR (a signal) just
        // returns early, which is what the caller wants.
        unsafe { libc::poll(polled.as_mut_ptr(), polled.len() as libc::nfds_t, ms) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::process::Command;
    use std::time::Instant;

    #[test]
    fn a_child_exit_ends_the_wait_at_once_and_a_running_child_does_not() {
        let mut quick = Command::new("true").spawn().unwrap();
        let mut slow = Command::new("sleep").arg("5").spawn().unwrap();
        let watch = ExitWatch::new(&[&quick, &slow]);
        assert!(
            watch.fds.iter().all(Option::is_some),
            "pidfds on this kernel"
        );
        let t0 = Instant::now();
        watch.wait(&[true, true], Duration::from_secs(5));
        assert!(
            t0.elapsed() < Duration::from_secs(4),
            "the exit of `true` ended the wait"
        );
        assert!(quick.wait().unwrap().success());
        // Only `sleep` left running: the wait lasts its timeout.
        let t1 = Instant::now();
        watch.wait(&[false, true], Duration::from_millis(100));
        assert!(t1.elapsed() >= Duration::from_millis(90));
        assert!(slow.try_wait().unwrap().is_none());
        slow.kill().unwrap();
        let _ = slow.wait();
    }
}
