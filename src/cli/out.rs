//! What the commands print. Standard output carries results; a reader that
//! closes the pipe early (`vitrum scenes | head -1`) ends the printing
//! quietly while the command finishes its work and keeps its exit code, as
//! other Unix tools do. Any other write failure (a full disk) is an error.
//! Notes and warnings go to standard error whatever `--quiet` says.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

use vitrum::Error;

/// Set once standard output's reader has gone: later lines are dropped.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Writes to standard output; a closed pipe is not an error.
pub fn write(args: std::fmt::Arguments) -> Result<(), Error> {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            STDOUT_CLOSED.store(true, Ordering::Relaxed);
            Ok(())
        }
        Err(e) => Err(Error::Output {
            path: "standard output".into(),
            message: e.to_string(),
        }),
    }
}

/// Writes one line to standard error. A failure there has nowhere left to
/// be reported, so it is ignored rather than a panic.
pub fn note(args: std::fmt::Arguments) {
    let _ = writeln!(std::io::stderr().lock(), "{args}");
}

/// `println!` through [`write`]: evaluates to `Result<(), Error>`.
macro_rules! outln {
    () => {
        $crate::cli::out::write(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::out::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` through [`write`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::out::write(format_args!($($arg)*))
    };
}

/// `eprintln!` through [`note`]: never panics.
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::cli::out::note(format_args!($($arg)*))
    };
}
