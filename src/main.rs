use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = sifrc::cli::Cli::parse();
    match sifrc::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sifrc: error: {e}");
            ExitCode::from(2)
        }
    }
}
