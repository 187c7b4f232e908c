//! Ctrl-C and SIGTERM: once [`catch_interrupt`] is installed they set a flag that the run (at
//! every sample) and the viewer handshake (while it waits) check, so a run ends within a
//! second with its outputs closed; [`on_interrupt`] also wakes what does not poll (an idle
//! window); a second one ends the process at once.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// What a run stopped by [`interrupted`] says, in every message that reports it.
pub const INTERRUPTED: &str = "interrupted (Ctrl-C or SIGTERM)";

/// Set by Ctrl-C or SIGTERM once [`catch_interrupt`] is installed.
pub fn interrupted() -> bool {
    FLAG.get().is_some_and(|f| f.load(Ordering::Relaxed))
}

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Called once, on the first Ctrl-C or SIGTERM.
type Wake = Box<dyn Fn() + Send>;
static WAKE: Mutex<Vec<Wake>> = Mutex::new(Vec::new());

/// `wake` is called on the first Ctrl-C or SIGTERM (on the handler's thread), for what does
/// not check [`interrupted`] by itself.
pub fn on_interrupt(wake: impl Fn() + Send + 'static) {
    if let Ok(mut w) = WAKE.lock() {
        w.push(Box::new(wake));
    }
}

/// From now on Ctrl-C sets [`interrupted`] instead of killing the process; the run checks it
/// at every sample, so call this only for runs that sample.
pub fn catch_interrupt() {
    let flag = FLAG
        .get_or_init(|| Arc::new(AtomicBool::new(false)))
        .clone();
    // A second installation (tests run several commands in one process) keeps the first.
    // Ctrl-C and SIGTERM (the `termination` feature) stop the run, which then closes its
    // outputs within a second; a second one ends the process at once.
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::Relaxed) {
            // the outputs' claims go with the process (the kernel drops their locks; this
            // removes their files too)
            crate::outputs::release_claims();
            std::process::exit(130);
        }
        if let Ok(w) = WAKE.lock() {
            w.iter().for_each(|wake| wake());
        }
    });
}
