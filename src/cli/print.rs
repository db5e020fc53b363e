//! Printing to stdout without panicking on a closed pipe.

/// `print!` to stdout, except that a closed pipe (`marsnav … | head`) ends the program quietly instead of
/// panicking.
macro_rules! out {
    ($($arg:tt)*) => { $crate::cli::print::emit(&format!($($arg)*)) };
}

/// `println!` as [`out!`] does it.
macro_rules! outln {
    ($($arg:tt)*) => { $crate::cli::print::emit(&format!("{}\n", format!($($arg)*))) };
}

pub(super) fn emit(text: &str) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to stdout: {e}");
        std::process::exit(1);
    }
}
