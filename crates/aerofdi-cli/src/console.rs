//! Standard output that a closed pipe does not crash: `aerofdi fit … | head -1` must end quietly.
//! Once stdout is closed, further output is dropped and the command finishes its work (its
//! files are still written); any other write error is an error. Lines on standard error
//! (progress, notes) go through [`note`]: a closed or full stderr drops them, never a panic.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once a write to stdout met a closed pipe.
static CLOSED: AtomicBool = AtomicBool::new(false);

/// Writes to stdout; a closed pipe is not an error (see the module docs).
pub fn write(args: std::fmt::Arguments) -> anyhow::Result<()> {
    if CLOSED.load(Ordering::Relaxed) {
        return Ok(());
    }
    match std::io::stdout().lock().write_fmt(args) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            CLOSED.store(true, Ordering::Relaxed);
            Ok(())
        }
        Err(e) => Err(anyhow::Error::new(e).context("writing to standard output")),
        Ok(()) => Ok(()),
    }
}

/// Writes a line to stderr, dropping it when stderr cannot be written (see the module docs).
pub fn write_note(args: std::fmt::Arguments) {
    let _ = writeln!(std::io::stderr().lock(), "{args}");
}

/// `println!` that returns `anyhow::Result<()>` and treats a closed stdout as done (see
/// [`write`]).
macro_rules! say {
    () => {
        $crate::console::write(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::console::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that never panics: a line on stderr, dropped when stderr cannot be written.
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::console::write_note(format_args!($($arg)*))
    };
}

pub(crate) use {note, say};
