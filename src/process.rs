//! The process around the work: exit codes, the thread pool, and signals.

use std::process::ExitCode;

use tetbound::{io, Error, Result};

/// Exit code for bad input or usage: malformed file, unknown format, bad flag.
const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for a run without a usable result: the bound not reached, or the output's
/// boundary intersecting itself.
const EXIT_NOT_REACHED: u8 = 3;
/// More threads than this per core only add overhead (results do not depend on it).
const MAX_THREADS_PER_CORE: usize = 4;

/// The exit code for an error.
pub fn exit_code(e: &Error) -> ExitCode {
    ExitCode::from(if matches!(e, Error::NotReached(_)) { EXIT_NOT_REACHED } else { EXIT_BAD_INPUT })
}

/// Sets the global thread pool to `n` threads, capped at `MAX_THREADS_PER_CORE` per core
/// (said on stderr).
pub fn thread_pool(mut n: usize) -> Result<()> {
    if n == 0 {
        return Err(Error::Usage("--threads must be at least 1".into()));
    }
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    if n > MAX_THREADS_PER_CORE * cores {
        let cap = MAX_THREADS_PER_CORE * cores;
        eprintln!("tetbound: warning: --threads {} on {} cores would only slow the run down; using {}", n, cores, cap);
        n = cap;
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build_global();
    pool.map_err(|e| Error::Usage(format!("cannot set up {} threads: {}", n, e)))
}

/// On SIGINT, SIGTERM or SIGHUP, removes the temporary files of outputs in progress and
/// exits with 128 + the signal number, as a shell expects. One thread takes the signals
/// (signal-hook's self-pipe), so the clean-up runs outside any signal handler.
#[cfg(unix)]
pub fn clean_up_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else { return };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            io::atomic::remove_staged();
            std::process::exit(128 + sig);
        }
    });
}

#[cfg(not(unix))]
pub fn clean_up_on_signals() {}
