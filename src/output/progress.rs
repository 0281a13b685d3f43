//! Progress on stderr for anything longer than a couple of seconds.

use indicatif::{ProgressBar, ProgressStyle};

/// The progress bar of a long command: `what [=====     ] 12/64 periods 3s<9s`.
pub fn progress(len: usize, what: &str, unit: &str) -> ProgressBar {
    let template = format!("{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit} {{elapsed}}<{{eta}}");
    ProgressBar::new(len as u64)
        .with_prefix(what.to_string())
        .with_style(ProgressStyle::with_template(&template).expect("a valid template"))
}

/// The progress of a stream of unknown length: `what 1234567 events 3s`.
pub fn counter(what: &str, unit: &str) -> ProgressBar {
    let template = format!("{{prefix}} {{pos}} {unit} {{elapsed}}");
    ProgressBar::new_spinner()
        .with_prefix(what.to_string())
        .with_style(ProgressStyle::with_template(&template).expect("a valid template"))
}
