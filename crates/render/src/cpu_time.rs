//! CPU clocks of the calling thread and of the whole process, for the window's frame
//! statistics and the timed 3D pass (CPU time, not wall time: on a shared machine the wall
//! time grows with the load).

/// The 3D pass of a frame [s of CPU]: every thread's, and the UI thread's share of it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassCpu {
    pub process: f64,
    pub thread: f64,
}

fn clock(id: libc::clockid_t) -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through the valid pointer it is given.
    let ok = unsafe { libc::clock_gettime(id, &mut ts) } == 0;
    if ok {
        ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
    } else {
        0.0
    }
}

/// The CPU time of the calling thread \[s\].
pub fn thread_cpu() -> f64 {
    clock(libc::CLOCK_THREAD_CPUTIME_ID)
}

/// The CPU time of the whole process, every thread \[s\].
pub fn process_cpu() -> f64 {
    clock(libc::CLOCK_PROCESS_CPUTIME_ID)
}
