//! The `vitrum` command line: parse arguments, call the library, print.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: no other thread exists yet. Mesa's Vulkan driver complains
        // on every start without this variable, though a compute tracer
        // needs no display.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
    match cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            cli::out::note(format_args!("error: {e}"));
            ExitCode::FAILURE
        }
    }
}
