//! Printing from the command line without ever panicking: a closed pipe (`glint … | head`)
//! ends the program quietly, and a write that fails otherwise (`2>/dev/full`) ends it with an
//! error status. Colour is used only on a terminal, and never under `NO_COLOR` or `TERM=dumb`.

use std::io::{IsTerminal, Write};

/// The exit status after a closed pipe: what a shell reports for a program killed by SIGPIPE.
pub const EXIT_PIPE: u8 = 141;

/// Writes to standard output, or ends the program when that fails.
pub fn out(text: &str) {
    let r = std::io::stdout().lock().write_all(text.as_bytes());
    if let Err(e) = r.and_then(|()| std::io::stdout().flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(EXIT_PIPE.into());
        }
        err(&format!(
            "glint: error: cannot write to standard output: {e}\n"
        ));
        std::process::exit(1);
    }
}

/// Writes to standard error, or ends the program when that fails (with nothing printed: there
/// is nowhere left to print).
pub fn err(text: &str) {
    if let Err(e) = std::io::stderr().lock().write_all(text.as_bytes()) {
        std::process::exit(if e.kind() == std::io::ErrorKind::BrokenPipe {
            EXIT_PIPE.into()
        } else {
            1
        });
    }
}

/// `println!` to standard output, through `out`.
macro_rules! outln {
    ($($t:tt)*) => { $crate::cli::console::out(&format!("{}\n", format_args!($($t)*))) };
}

/// `eprintln!` to standard error, through `err`.
macro_rules! errln {
    ($($t:tt)*) => { $crate::cli::console::err(&format!("{}\n", format_args!($($t)*))) };
}

pub(crate) use {errln, outln};

/// Whether standard error is a terminal that wants colour.
pub fn color() -> bool {
    std::io::stderr().is_terminal() && !no_color_env()
}

/// Whether standard error is a terminal able to draw a progress bar.
pub fn progress_bar() -> bool {
    std::io::stderr().is_terminal() && std::env::var("TERM").map_or(true, |t| t != "dumb")
}

fn no_color_env() -> bool {
    std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty())
        || std::env::var("TERM").is_ok_and(|t| t == "dumb")
}
