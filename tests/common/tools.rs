//! Tests that need a tool from outside the project (a GPU adapter, SUMO, Chromium, Slurm). Such
//! a test binary has its own `main` (`harness = false` in Cargo.toml) and runs its tests with
//! libtest-mimic, so that a test whose tool is absent shows as *ignored* with the reason, as
//! stable libtest cannot decide at run time, and fails instead where CI says the tool must be
//! there (`SIFRC_REQUIRE_<TOOL>=1`).

use libtest_mimic::{Arguments, Completion, Trial};

/// A tool the tests of one binary need, and why it is missing, if it is.
pub struct Tool {
    /// The variable that makes its absence a failure, e.g. `SIFRC_REQUIRE_GPU`.
    pub require: &'static str,
    pub missing: Option<String>,
}

impl Tool {
    /// A test that runs where the tool is, is ignored with the reason where it is not, and
    /// fails where the tool is missing but required.
    pub fn trial(&self, name: &str, test: fn()) -> Trial {
        let (require, missing) = (self.require, self.missing.clone());
        Trial::ignorable_test(name, move || match missing {
            Some(why) if std::env::var(require).as_deref() == Ok("1") => {
                Err(format!("{require}=1 but {why}").into())
            }
            Some(why) => Ok(Completion::ignored_with(why)),
            None => {
                test();
                Ok(Completion::Completed)
            }
        })
    }
}

/// A test that needs no outside tool.
pub fn trial(name: &str, test: fn()) -> Trial {
    Trial::test(name, move || {
        test();
        Ok(())
    })
}

/// The test binary's `main`: run the trials as `cargo test` asks (filters, --list, threads).
pub fn run(trials: Vec<Trial>) -> ! {
    libtest_mimic::run(&Arguments::from_args(), trials).exit()
}
