//! Core pinning, SCHED_FIFO and mlockall for the processes.

/// What the scheduler set-up achieved (reported in timing.json and on stderr).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RtStatus {
    pub core: Option<usize>,
    pub sched_policy: String,
    pub mlockall: bool,
    /// The loop thread's nice value (lockstep: `[cores] lockstep_nice` when permitted).
    pub nice: i32,
    pub warnings: Vec<String>,
}

/// Pins the calling thread to `core` (negative: leave it free).
pub fn pin_current_thread(core: i32, status: &mut RtStatus) {
    if core < 0 {
        return;
    }
    let wanted = core as usize;
    let ids = core_affinity::get_core_ids().unwrap_or_default();
    match ids.into_iter().find(|c| c.id == wanted) {
        Some(id) if core_affinity::set_for_current(id) => status.core = Some(wanted),
        _ => status
            .warnings
            .push(format!("could not pin to core {wanted}; running unpinned")),
    }
}

/// Puts the calling thread under SCHED_FIFO at `priority` and locks the process's memory,
/// as far as permitted; what failed is a warning, not an error (a developer machine may not
/// allow it), and is said.
pub fn make_realtime(priority: i32, sched_fifo: bool, lock_memory: bool, status: &mut RtStatus) {
    status.sched_policy = "SCHED_OTHER".into();
    if sched_fifo {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: plain syscall on the calling thread with a valid sched_param.
        let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
        if rc == 0 {
            status.sched_policy = "SCHED_FIFO".into();
        } else {
            status.warnings.push(format!(
                "SCHED_FIFO {priority} not permitted ({}); running SCHED_OTHER, timing will be worse",
                std::io::Error::last_os_error()
            ));
        }
    }
    if lock_memory {
        // SAFETY: plain syscall; failure is reported, nothing else changes.
        let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        if rc == 0 {
            status.mlockall = true;
        } else {
            status.warnings.push(format!(
                "mlockall not permitted ({}); page faults may hit the loop",
                std::io::Error::last_os_error()
            ));
        }
    }
}

/// For a helper thread of a real-time process (a recorder's writer): back to SCHED_OTHER and
/// free to run on any CPU. A thread inherits its creator's policy and pinning, and a
/// SCHED_FIFO thread of the loop's own priority is not preempted when the loop's release
/// comes: a writer flushing its buffer would delay the release. As SCHED_OTHER it only gets
/// the time the loops leave. Best effort: a failure leaves the thread as it was.
pub fn leave_realtime() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: plain syscalls on the calling thread with valid arguments.
    unsafe {
        libc::sched_setscheduler(0, libc::SCHED_OTHER, &param);
        let cpus = libc::sysconf(libc::_SC_NPROCESSORS_ONLN).max(1) as usize;
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        for c in 0..cpus.min(libc::CPU_SETSIZE as usize) {
            libc::CPU_SET(c, &mut set);
        }
        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
    }
}

/// Lockstep: sets the calling thread's nice value to `nice`; threads it starts afterwards
/// inherit it, so call it before the process starts any (its loop, recorders and DDS threads
/// then keep their relative weights and only other processes weigh less). 0 leaves it as it
/// is. Returns why it was refused (negative values need CAP_SYS_NICE): a warning, not an
/// error.
pub fn set_lockstep_nice(nice: i32) -> Result<(), NiceRefused> {
    if nice == 0 {
        return Ok(());
    }
    // SAFETY: plain syscall on the calling thread (Linux: PRIO_PROCESS 0 is this thread).
    let rc = unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, nice) };
    if rc == 0 {
        Ok(())
    } else {
        Err(NiceRefused {
            nice,
            source: std::io::Error::last_os_error(),
            running_nice: current_nice(),
        })
    }
}

/// `setpriority(2)` refused the lockstep nice value ([`set_lockstep_nice`]): a warning.
#[derive(Debug, thiserror::Error)]
#[error("nice {nice} not permitted ({source}); running at nice {running_nice}, a loaded machine will slow the lockstep flight")]
pub struct NiceRefused {
    /// The nice value asked for.
    pub nice: i32,
    #[source]
    pub source: std::io::Error,
    /// The nice value the thread keeps.
    pub running_nice: i32,
}

/// The calling thread's nice value.
pub fn current_nice() -> i32 {
    // SAFETY: plain syscall; -1 is also a valid nice value, so errno is not consulted (the
    // call cannot fail for the calling thread).
    unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) }
}
