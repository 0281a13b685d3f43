//! The summary a command prints on stdout beside its outputs folder.

/// `println!` for a command's summary. A reader that goes away early (`sifrc compare | head`)
/// closes the pipe; the outputs folder is the command's result, so the run must not stop (or
/// panic, as `println!` does) half-way: the line is dropped and the command goes on.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}
