//! Ending well in ordinary shell use: a closed stdout (`shadelab info |
//! head -1`), a full one (`> /dev/full`), Ctrl-C and `kill`.
//!
//! Every line the commands print goes through [`outln!`], which never
//! panics: when stdout is a closed pipe the command stops quietly with
//! [`EXIT_PIPE`] (what a shell reports for a process killed by SIGPIPE);
//! any other write error is reported on stderr and ends it with status 1
//! (diff: 4, "an output could not be written"). SIGINT, SIGTERM and SIGHUP
//! end the command with 128 + the signal's number (130, 143, 129). Either
//! way the temporary files of atomic writes in progress are removed first:
//! what is complete stays, nothing partial does.

use std::io::{self, Write};
use std::sync::atomic::{AtomicU8, Ordering};

/// Exit status when stdout is closed: 128 + SIGPIPE, as a shell reports
/// for a program that SIGPIPE killed.
pub const EXIT_PIPE: u8 = 128 + libc::SIGPIPE as u8;

/// The status for an output error, set by commands whose statuses mean
/// something else (diff).
static OUTPUT_ERROR_STATUS: AtomicU8 = AtomicU8::new(1);

/// Makes a stdout write error end the command with `status` instead of 1.
pub fn set_output_error_status(status: u8) {
    OUTPUT_ERROR_STATUS.store(status, Ordering::Relaxed);
}

/// Removes the temporary files of writes in progress and ends the process
/// at once with `status`. `_exit` rather than `exit`: other threads (the
/// Vulkan driver's, PNG writers) are still running, and atexit handlers
/// tearing the driver down under them could crash or hang.
pub fn terminate(status: u8) -> ! {
    let _held = shadelab::output::remove_temporary_files();
    // SAFETY: _exit takes no pointers and does not return; skipping
    // destructors and atexit handlers is the point (see above). stdout is
    // line-buffered, so every complete line is already written.
    unsafe { libc::_exit(i32::from(status)) }
}

/// Writes a line (or text) to stdout without panicking; see the module
/// documentation for what a failed write does.
pub fn write_stdout(args: std::fmt::Arguments<'_>) {
    let mut out = io::stdout().lock();
    if let Err(error) = out.write_fmt(args) {
        stdout_failed(&error);
    }
}

/// Flushes stdout at the end of a command, with the same handling.
pub fn flush_stdout() {
    if let Err(error) = io::stdout().flush() {
        stdout_failed(&error);
    }
}

/// Ends the command after a failed write to stdout (see the module
/// documentation).
pub fn stdout_failed(error: &io::Error) -> ! {
    if error.kind() == io::ErrorKind::BrokenPipe {
        terminate(EXIT_PIPE);
    }
    let _ = writeln!(
        io::stderr(),
        "shadelab: error: cannot write to standard output: {error}"
    );
    terminate(OUTPUT_ERROR_STATUS.load(Ordering::Relaxed))
}

/// `println!` that stops the command cleanly when stdout is closed or full.
macro_rules! outln {
    () => {
        $crate::cli::exit::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::exit::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` with the handling of [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::exit::write_stdout(format_args!($($arg)*))
    };
}

/// `eprintln!` that ignores a closed stderr instead of panicking.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

pub(crate) use {errln, out, outln};

/// The signals that end a command with its temporary files removed.
const SIGNALS: [libc::c_int; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];

/// Takes SIGINT, SIGTERM and SIGHUP on a thread of their own, which ends
/// the process with 128 + the signal's number once the temporary files are
/// removed. Called first thing in `main`, before any other thread exists:
/// the signals are blocked in this thread, every thread started later
/// inherits that, and only the waiting thread takes them, so no handler
/// ever runs in the middle of a write. (The mask also passes to child
/// processes, which are only ever this program, `bench --targets`, which
/// sets up the same waiting thread.)
pub fn handle_signals() {
    // SAFETY: `set` is a local sigset_t, initialised by sigemptyset before
    // any other use; the pointers passed are valid for the calls' duration.
    let set = unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for signal in SIGNALS {
            libc::sigaddset(&mut set, signal);
        }
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        set
    };
    let spawned = std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || loop {
            let mut signal: libc::c_int = 0;
            // SAFETY: `set` was initialised above and is owned by this
            // thread; `signal` is a valid place for sigwait to write.
            if unsafe { libc::sigwait(&set, &mut signal) } == 0 && SIGNALS.contains(&signal) {
                terminate(128 + signal as u8);
            }
        });
    if spawned.is_err() {
        // No thread to take them: let the signals act as usual again.
        // SAFETY: as above, `set` is initialised.
        unsafe { libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut()) };
    }
}
