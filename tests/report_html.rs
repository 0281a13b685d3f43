//! `report.html` of `compare` and `sweep` in a real browser (headless Chromium): it renders
//! every method's row, its tables and its plots, and loads nothing over the network. The
//! screenshots and network logs are kept under the target folder's test scratch space.
//!
//! Ignored with the reason when no Chromium is installed, unless SIFRC_REQUIRE_BROWSER=1 (as in
//! CI), which makes a missing browser a failure.

mod common;

use common::tools::{self, Tool};
use std::path::{Path, PathBuf};
use std::process::Command;

const METHODS: [&str; 10] = [
    "fixed",
    "pretimed",
    "segmented",
    "fuzzy",
    "realtime",
    "fuzzy-real",
    "actuated",
    "max-pressure",
    "realtime-cycle",
    "fuzzy-real-cycle",
];

fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser", "google-chrome", "chrome"] {
        for dir in std::env::split_paths(&path) {
            let candidate = dir.join(name);
            if candidate.is_file() {
                return Some(candidate);
            }
        }
    }
    None
}

fn main() {
    let missing = chromium()
        .is_none()
        .then(|| "no chromium on the PATH (install Debian's chromium to run the report test)".to_string());
    let browser = Tool { require: "SIFRC_REQUIRE_BROWSER", missing };
    tools::run(vec![browser.trial(
        "reports_render_every_method_with_no_network_request",
        reports_render_every_method_with_no_network_request,
    )]);
}

fn sifrc(args: &[&str], dir: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_sifrc")).args(args).current_dir(dir).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

/// Headless Chromium on `page` with no DNS (a request would fail, not leave the machine),
/// its network log written to `net_log`; `what` is `--dump-dom` or `--screenshot=FILE`.
fn headless(browser: &Path, page: &Path, what: &str, net_log: Option<&Path>) -> String {
    let mut cmd = Command::new(browser);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--no-first-run",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        "--window-size=1280,3600",
        what,
    ]);
    if let Some(log) = net_log {
        cmd.arg(format!("--log-net-log={}", log.display()));
    }
    let out = cmd.arg(format!("file://{}", page.display())).output().unwrap();
    assert!(out.status.success(), "chromium: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The URLs the page itself asked for (not the browser's own background requests, which have
/// no file:// page behind them), other than file: and data: ones.
fn page_requests(net_log: &Path) -> Vec<String> {
    let log: serde_json::Value = serde_json::from_slice(&std::fs::read(net_log).unwrap()).unwrap();
    let start_job = &log["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"];
    log["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| &e["type"] == start_job)
        .filter(|e| e["params"]["network_isolation_key"].as_str().is_some_and(|k| k.starts_with("file://")))
        .filter_map(|e| e["params"]["url"].as_str())
        .filter(|u| !u.starts_with("file:") && !u.starts_with("data:"))
        .map(str::to_string)
        .collect()
}

/// Render `report`, keep its screenshot and network log as `name.*` in `keep`, and check it,
/// and that it shows every one of `shows` (headings, plots' titles).
fn check_report(browser: &Path, report: &Path, keep: &Path, name: &str, rows: &[&str], shows: &[&str]) {
    let net_log = keep.join(format!("{name}.netlog.json"));
    let dom = headless(browser, report, "--dump-dom", Some(&net_log));
    for method in rows {
        assert!(dom.contains(&format!("<tr data-key=\"{method}\"")), "{name}: no row for {method}");
    }
    assert!(dom.matches("<table>").count() >= 4, "{name}: tables");
    assert!(dom.contains("<svg"), "{name}: inline plots");
    for shown in shows {
        assert!(dom.contains(shown), "{name}: no {shown}");
    }
    let requests = page_requests(&net_log);
    assert!(requests.is_empty(), "{name} asked the network for {requests:?}");
    let shot = keep.join(format!("{name}.png"));
    headless(browser, report, &format!("--screenshot={}", shot.display()), None);
    let bytes = std::fs::metadata(&shot).unwrap().len();
    assert!(bytes > 50_000, "{name}: a screenshot of {bytes} bytes shows next to nothing");
    println!(
        "{name}: {} rows, no network request; screenshot {} ({bytes} bytes)",
        rows.len(),
        shot.display()
    );
}

fn reports_render_every_method_with_no_network_request() {
    let browser = chromium().expect("found when the tests began");
    let keep = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-html");
    std::fs::create_dir_all(&keep).unwrap();

    // The check can fail: a page that fetches an image and a stylesheet is caught.
    let control = keep.join("control.html");
    std::fs::write(
        &control,
        "<html><body><img src=\"http://example.invalid/x.png\"><link rel=stylesheet href=\"https://fonts.example.invalid/f.css\"></body></html>",
    )
    .unwrap();
    let control_log = keep.join("control.netlog.json");
    headless(&browser, &control, "--dump-dom", Some(&control_log));
    assert_eq!(page_requests(&control_log).len(), 2, "the network check sees a page's requests");

    // A short day: the atspm package's real sample, imported.
    let dir = tempfile::tempdir().unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/atspm");
    let (log, map) = (data.join("sample_slice.parquet"), data.join("detector_map.toml"));
    sifrc(
        &["import", "atspm", log.to_str().unwrap(), "--map", map.to_str().unwrap(), "--out", "imp"],
        dir.path(),
    );
    sifrc(
        &["rulebase", "--config", "imp/scenario.toml", "--reps", "2", "--backend", "cpu", "--out", "rb.csv"],
        dir.path(),
    );
    let quick = [
        "--config",
        "imp/scenario.toml",
        "--rules",
        "rb.csv",
        "--internal-reps",
        "2",
        "--cycles",
        "60:120:30",
        "--backend",
        "cpu",
    ];
    sifrc(&[&["compare", "--out", "cmp"], &quick[..]].concat(), dir.path());
    // Two demand levels, so the sweep's page has its delay-against-demand plot, and its days'
    // ATSPM measures.
    sifrc(
        &[&["sweep", "--days", "2", "--demand-scale", "0.9:1:0.1", "--atspm", "--out", "sw"], &quick[..]]
            .concat(),
        dir.path(),
    );
    // The ATSPM plots of the method with the least delay, a coordination diagram per phase with
    // arrivals (the imported scenario runs the paper's phasing; phase 8's west approach has no
    // detector in the sample, so no demand and no diagram).
    let atspm = [
        "ATSPM measures",
        "Purdue coordination diagram, phase 2",
        "Purdue coordination diagram, phase 4",
        "Purdue coordination diagram, phase 6",
        "Split monitor",
        "Timing and actuations",
    ];
    check_report(&browser, &dir.path().join("cmp/report.html"), &keep, "compare", &METHODS, &atspm);
    // The sweep's ATSPM table, a row per method and phase.
    let sweep_atspm = ["<h2>ATSPM measures</h2>", "<tr data-key=\"fixed-2\"", "<tr data-key=\"actuated-6\""];
    check_report(&browser, &dir.path().join("sw/report.html"), &keep, "sweep", &METHODS, &sweep_atspm);
}
