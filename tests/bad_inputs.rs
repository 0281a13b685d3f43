//! The bad-input corpus of tests/data/bad (made by its make.py): scenarios, rule bases,
//! detector maps, count CSVs, checkpoints and command lines, each with one defect and the text its error must contain.
//! Every one must give exit status 2, one line on stderr naming the file (or the option) and
//! what is wrong, no panic, nothing written, and all in a few seconds; and the whole line must be
//! the one recorded in `tests/data/bad/messages/` (`SIFRC_BLESS=1` records them anew).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use sifrc::control::method::Method;
use sifrc::control::policy::Controller;
use sifrc::control::settings::Settings;
use sifrc::model::scenario::Scenario;

fn bad_data(sub: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad").join(sub)
}

fn sifrc(args: &[&str], dir: &Path) -> (Output, Duration) {
    let t = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_sifrc")).args(args).current_dir(dir).output().unwrap();
    (out, t.elapsed())
}

/// One kind of case: what went wrong, and each case's message as recorded.
struct Corpus {
    kind: &'static str,
    failures: Vec<String>,
    messages: Vec<(String, String)>,
}

impl Corpus {
    fn new(kind: &'static str) -> Corpus {
        Corpus { kind, failures: Vec::new(), messages: Vec::new() }
    }

    /// The error of `args` in `dir` is one line with all of `expect`, and nothing else happened.
    fn reject(&mut self, case: &str, args: &[&str], dir: &Path, expect: &[&str]) {
        let (out, took) = sifrc(args, dir);
        let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
        let mut wrong = Vec::new();
        if out.status.code() != Some(2) {
            wrong.push(format!("exit {:?}", out.status.code()));
        }
        if err.lines().count() != 1 || !err.starts_with("sifrc: error: ") {
            wrong.push("not one error line".into());
        }
        if err.contains("panicked") {
            wrong.push("a panic".into());
        }
        for e in expect {
            if !err.contains(e) {
                wrong.push(format!("no {e:?}"));
            }
        }
        if took > Duration::from_secs(5) {
            wrong.push(format!("took {took:?}"));
        }
        if dir.join("res").exists() {
            wrong.push("wrote res/".into());
        }
        if !wrong.is_empty() {
            self.failures.push(format!("{case}: {} -- stderr: {err}", wrong.join(", ")));
        }
        self.messages.push((case.replace(['\t', '\n'], " "), recorded_form(&err, dir)));
    }

    /// Every case refused as it must be, and with the message recorded for it.
    fn finish(self, at_least: usize) {
        let cases = self.messages.len();
        assert!(cases >= at_least, "{}: only {cases} cases", self.kind);
        assert!(
            self.failures.is_empty(),
            "{} of {cases} {} cases failed:\n{}",
            self.failures.len(),
            self.kind,
            self.failures.join("\n")
        );
        let path = bad_data("messages").join(format!("{}.tsv", self.kind));
        let text: String = self.messages.iter().map(|(case, m)| format!("{case}\t{m}\n")).collect();
        if std::env::var("SIFRC_BLESS").as_deref() == Ok("1") {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, text).unwrap();
            return;
        }
        let recorded = std::fs::read_to_string(&path).unwrap_or_default();
        let changed: Vec<String> = text
            .lines()
            .zip(recorded.lines())
            .filter(|(now, then)| now != then)
            .map(|(now, then)| format!("now:  {now}\nthen: {then}"))
            .collect();
        assert!(
            changed.is_empty() && text.lines().count() == recorded.lines().count(),
            "{}: messages differ from {} ({} lines now, {} recorded; SIFRC_BLESS=1 records them anew):\n{}",
            self.kind,
            path.display(),
            text.lines().count(),
            recorded.lines().count(),
            changed.join("\n")
        );
    }
}

/// A message as `tests/data/bad/messages/` records it: the case's folder and the repository as
/// `<dir>` and `<repo>`, and the memory this machine has free as `<free>`.
fn recorded_form(err: &str, dir: &Path) -> String {
    let mut m =
        err.replace(&dir.display().to_string(), "<dir>").replace(env!("CARGO_MANIFEST_DIR"), "<repo>");
    if let Some(at) = m.find("has free ") {
        let from = at + "has free ".len();
        let to = m[from..].find(' ').map_or(m.len(), |k| from + k);
        m.replace_range(from..to, "<free>");
    }
    m.replace(['\t', '\n'], " ")
}

/// Files of `sub` with their `# expect: ...` first line.
fn expectations(sub: &str) -> Vec<(PathBuf, String)> {
    let mut cases: Vec<(PathBuf, String)> = std::fs::read_dir(bad_data(sub))
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            let text = std::fs::read(&p).unwrap();
            let first = String::from_utf8_lossy(&text).lines().next().unwrap_or("").to_string();
            let expect =
                first.strip_prefix("# expect: ").unwrap_or_else(|| panic!("{}: no expect line", p.display()));
            (p, expect.to_string())
        })
        .collect();
    cases.sort();
    cases
}

/// Every file of `sub`, copied into a fresh folder as `copy_as` and given to `args`.
fn file_cases(sub: &str, copy_as: &str, args: &[&str], kind: &'static str, at_least: usize) {
    let mut corpus = Corpus::new(kind);
    for (path, expect) in &expectations(sub) {
        let dir = tempfile::tempdir().unwrap();
        std::fs::copy(path, dir.path().join(copy_as)).unwrap();
        let name = path.file_name().unwrap().to_string_lossy();
        corpus.reject(&name, args, dir.path(), &[copy_as, expect]);
    }
    corpus.finish(at_least);
}

#[test]
fn bad_scenarios() {
    file_cases("config", "bad.toml", &["simulate", "--config", "bad.toml", "--out", "res"], "scenario", 90);
}

#[test]
fn bad_detector_maps() {
    let log = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/atspm/sample_slice.parquet");
    let args = ["import", "atspm", log.to_str().unwrap(), "--map", "map.toml", "--out", "res"];
    file_cases("maps", "map.toml", &args, "detector-map", 15);
}

#[test]
fn bad_count_csvs() {
    file_cases("counts", "tmc.csv", &["import", "counts", "tmc.csv", "--out", "res"], "count-CSV", 15);
}

#[test]
fn bad_rule_bases() {
    let args = ["compare", "--methods", "fuzzy", "--rules", "rules.csv", "--out", "res"];
    file_cases("rules", "rules.csv", &args, "rule-base", 20);
}

/// `name<TAB>expect` lines of a .tsv file.
fn table(path: &Path) -> Vec<(String, String)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let (a, b) = l.split_once('\t').unwrap();
            (a.to_string(), b.to_string())
        })
        .collect()
}

#[test]
fn bad_checkpoints() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(bad_data("checkpoints/small.toml"), d.join("small.toml")).unwrap();
    // The fingerprints of the two runs the checkpoints pretend to come from, from real runs.
    let sweep = ["sweep", "--config", "small.toml", "--days", "2", "--methods", "fixed,pretimed,realtime"];
    let sweep: Vec<&str> =
        sweep.iter().copied().chain(["--internal-reps", "1", "--backend", "cpu", "--out", "sw"]).collect();
    let rules = ["rulebase", "--reps", "1", "--chunk", "625", "--backend", "cpu", "--out", "rb"];
    let (out, _) = sifrc(&sweep, d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("sw/sweep.json")).unwrap()).unwrap();
    let sweep_fingerprint = json["sweep"].as_str().unwrap().to_string();
    std::fs::remove_dir_all(d.join("sw")).unwrap();
    let (out, _) = sifrc(&rules, d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let header: Vec<String> = std::fs::read_to_string(d.join("rb"))
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("# ").map(String::from))
        .collect();
    let rules_fingerprint = sifrc::control::rulebase::fingerprint(&header, &Scenario::builtin());
    let small = Scenario::load(&d.join("small.toml")).unwrap();
    let pretimed = Controller::new(Method::Pretimed, &small, &Settings::default(), None).unwrap();
    let pretimed_green = serde_json::to_string(&pretimed.scheduled(0).unwrap().green).unwrap();

    let mut corpus = Corpus::new("checkpoint");
    for (name, expect) in &table(&bad_data("checkpoints/expect.tsv")) {
        let text = std::fs::read_to_string(bad_data("checkpoints").join(name)).unwrap();
        let (fingerprint, args, checkpoint) = match name.starts_with("sweep") {
            true => (&sweep_fingerprint, &sweep, "sw.partial.jsonl"),
            false => (&rules_fingerprint, &rules.to_vec(), "rb.partial.jsonl"),
        };
        let text = text
            .replacen("\"FINGERPRINT\"", &serde_json::to_string(fingerprint).unwrap(), 1)
            .replace("\"PRETIMED\"", &pretimed_green);
        std::fs::write(d.join(checkpoint), text).unwrap();
        let _ = std::fs::remove_dir_all(d.join("sw"));
        let resume: Vec<&str> = args.iter().copied().chain(["--resume"]).collect();
        corpus.reject(name, &resume, d, &[checkpoint, expect]);
    }
    corpus.finish(30);
}

/// A command line of args.tsv: words split at spaces; `''` is an empty word, `$'...'` one
/// with `\n` escapes, and `configs/...` a file of the repository's configs folder.
fn words(line: &str) -> Vec<String> {
    line.split(' ')
        .map(|w| match w.strip_prefix("$'").and_then(|w| w.strip_suffix('\'')) {
            Some(w) => w.replace("\\n", "\n"),
            None if w == "''" => String::new(),
            None if w.starts_with("configs/") => format!("{}/{w}", env!("CARGO_MANIFEST_DIR")),
            None => w.to_string(),
        })
        .collect()
}

#[test]
fn bad_command_lines() {
    let mut corpus = Corpus::new("command-line");
    for (expect, line) in &table(&bad_data("args.tsv")) {
        let dir = tempfile::tempdir().unwrap();
        let args = words(line);
        let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
        if !args.contains(&"--out") {
            args.extend(["--out", "res"]);
        }
        corpus.reject(line, &args, dir.path(), &[expect]);
    }
    corpus.finish(40);
}
