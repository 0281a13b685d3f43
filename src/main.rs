use clap::error::ErrorKind;
use clap::Parser;
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match sifrc::commands::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            // A reader that stops early (`sifrc --help | head`) closes the pipe: not an error.
            let _ = writeln!(std::io::stdout(), "{}", e.to_string().trim_end());
            return ExitCode::SUCCESS;
        }
        Err(e) => return fail(&one_line(&e.to_string())),
    };
    match sifrc::commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e.to_string()),
    }
}

/// Every error is one line on stderr and exit status 2.
fn fail(msg: &str) -> ExitCode {
    eprintln!("sifrc: error: {msg}");
    ExitCode::from(2)
}

/// clap's message in one line: its first line, with its tip or possible values if it gives them.
fn one_line(rendered: &str) -> String {
    let mut lines = rendered.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines.next().unwrap_or("bad arguments").trim_start_matches("error: ").to_string();
    let hints: Vec<&str> =
        lines.filter(|l| l.starts_with("tip:") || l.starts_with("[possible values")).collect();
    let hints = hints.iter().map(|h| h.trim_matches(['[', ']'])).chain(["see --help"]).collect::<Vec<_>>();
    format!("{first} ({})", hints.join("; "))
}
