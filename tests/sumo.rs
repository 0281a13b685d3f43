//! The SUMO export runs in Eclipse SUMO as it is: the network and the signal program load
//! without warnings and every exported vehicle arrives; the validation's jam detector
//! (scripts/sumo_runs.py) tells a run that locks up from one that clears; and the validation
//! (scripts/validate-sumo.py) runs, on one small state at two cycles; and the permitted-left
//! experiment (scripts/left-capacity-sumo.py) measures and fits SUMO's left-turners. Without SUMO these
//! are ignored with the reason, unless SIFRC_REQUIRE_SUMO=1 (as in CI, which installs it)
//! makes that a failure.

mod common;

use common::tools::{self, Tool};
use std::process::Command;

fn main() {
    let found = Command::new("sumo").arg("--version").output().is_ok_and(|o| o.status.success());
    let missing =
        (!found).then(|| "`sumo` is not on the PATH (pip install eclipse-sumo==1.28.0)".to_string());
    let sumo = Tool { require: "SIFRC_REQUIRE_SUMO", missing };
    tools::run(vec![
        sumo.trial(
            "an_exported_day_runs_in_sumo_and_every_vehicle_arrives",
            an_exported_day_runs_in_sumo_and_every_vehicle_arrives,
        ),
        sumo.trial(
            "pedestrians_cross_on_their_walk_and_wait_as_the_cycle_says",
            pedestrians_cross_on_their_walk_and_wait_as_the_cycle_says,
        ),
        sumo.trial(
            "the_jam_detector_flags_a_run_made_to_lock_up",
            the_jam_detector_flags_a_run_made_to_lock_up,
        ),
        sumo.trial(
            "the_validation_runs_a_small_state_on_two_cycles",
            the_validation_runs_a_small_state_on_two_cycles,
        ),
        sumo.trial(
            "sumo_left_turners_take_fewer_gaps_as_the_opposing_flow_grows",
            sumo_left_turners_take_fewer_gaps_as_the_opposing_flow_grows,
        ),
    ]);
}

/// What `scripts/sumo_runs.py` says of a SUMO run in `ex`, run with the validation's options.
fn sumo_outcome(ex: &std::path::Path) -> String {
    let sumo_args = ["--no-step-log", "--no-warnings", "--tripinfo-output.write-undeparted", "true"];
    let run =
        Command::new("sumo").args(["-c", "sifrc.sumocfg"]).args(sumo_args).current_dir(ex).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/sumo_runs.py");
    let out = Command::new("python3").arg(script).arg(ex.join("summary.xml")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

/// Half an hour of the built-in day's morning at a 56-s green clears; the same vehicles under a
/// program held at red (the network rebuilt with it) fill the approaches and stand still to the
/// end: a lock-up, which the detector must flag rather than average in.
fn the_jam_detector_flags_a_run_made_to_lock_up() {
    let dir = tempfile::tempdir().unwrap();
    let export = Command::new(env!("CARGO_BIN_EXE_sifrc"))
        .args(["export-sumo", "--plan", "56", "--periods", "2", "--tail-s", "900", "--backend", "cpu"])
        .args(["--out", "ex"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(export.status.success(), "{}", String::from_utf8_lossy(&export.stderr));
    let ex = dir.path().join("ex");
    let clears = sumo_outcome(&ex);
    assert!(clears == "clear" || clears == "spill-back", "the signalized run: {clears}");
    let tll = std::fs::read_to_string(ex.join("sifrc.tll.xml")).unwrap();
    let red: String = tll
        .split("state=\"")
        .enumerate()
        .map(|(k, part)| match (k, part.split_once('"')) {
            (1.., Some((state, rest))) => format!("{}\"{rest}", "r".repeat(state.len())),
            _ => part.to_string(),
        })
        .collect::<Vec<_>>()
        .join("state=\"");
    assert_ne!(red, tll);
    std::fs::write(ex.join("sifrc.tll.xml"), red).unwrap();
    let readme = std::fs::read_to_string(ex.join("README.md")).unwrap();
    let netconvert = readme.lines().map(str::trim).find(|l| l.starts_with("netconvert ")).unwrap();
    let built = Command::new("sh").args(["-c", netconvert]).current_dir(&ex).output().unwrap();
    assert!(built.status.success(), "{}", String::from_utf8_lossy(&built.stderr));
    assert_eq!(sumo_outcome(&ex), "deadlock", "every signal red");
}

/// The built network gives every signal link the index the export gave it, so the program's
/// `g` (yield) is the permissive lefts' and `G` the throughs' and rights'.
fn assert_links_keep_their_indices(ex: &std::path::Path) {
    let attr = |line: &str, name: &str| {
        line.split(&format!(" {name}=\"")).nth(1).map(|v| v.split('"').next().unwrap_or("").to_string())
    };
    let link = |line: &str| {
        let key = (attr(line, "from")?, attr(line, "to")?, attr(line, "fromLane")?);
        Some((key, attr(line, "linkIndex")?))
    };
    let read = |name: &str| -> std::collections::BTreeMap<_, _> {
        let text = std::fs::read_to_string(ex.join(name)).unwrap();
        text.lines()
            .filter(|l| l.contains("<connection ") && l.contains("tl=\"C\""))
            .filter_map(link)
            .collect()
    };
    let (exported, built) = (read("sifrc.con.xml"), read("sifrc.net.xml"));
    assert_eq!(exported.len(), 20, "{exported:?}");
    assert_eq!(built, exported, "netconvert renumbered the signal's links");
}

fn an_exported_day_runs_in_sumo_and_every_vehicle_arrives() {
    let dir = tempfile::tempdir().unwrap();
    for (flag, method) in
        [("--method", "fixed"), ("--method", "fuzzy-real"), ("--method", "actuated"), ("--plan", "70")]
    {
        let out = format!("ex-{method}");
        let export = Command::new(env!("CARGO_BIN_EXE_sifrc"))
            .args(["export-sumo", flag, method, "--periods", "3", "--backend", "cpu", "--out", &out])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(export.status.success(), "{}", String::from_utf8_lossy(&export.stderr));
        let ex = dir.path().join(&out);
        assert!(ex.join("sifrc.net.xml").exists(), "netconvert built the network");
        assert_links_keep_their_indices(&ex);
        let run = Command::new("sumo")
            .args(["-c", "sifrc.sumocfg", "--no-step-log"])
            .current_dir(&ex)
            .output()
            .unwrap();
        let log = String::from_utf8_lossy(&run.stderr).to_string() + &String::from_utf8_lossy(&run.stdout);
        assert!(run.status.success(), "{log}");
        // Drivers braking hard when the yellow starts is traffic, not a fault of the network or
        // the program; every other warning is.
        let warnings: Vec<&str> = log
            .lines()
            .filter(|l| {
                (l.contains("Warning") || l.contains("Error")) && !l.contains("performs emergency braking")
            })
            .collect();
        assert!(warnings.is_empty(), "{method}: {}", warnings.join("\n"));
        let routes = std::fs::read_to_string(ex.join("sifrc.rou.xml")).unwrap();
        let trips = std::fs::read_to_string(ex.join("tripinfo.xml")).unwrap();
        let vehicles = routes.matches("<vehicle ").count();
        assert!(vehicles > 500, "{vehicles} vehicles");
        assert_eq!(trips.matches("<tripinfo id=").count(), vehicles, "{method}: every vehicle arrives");
        // The signal really holds vehicles back: some lose time.
        assert!(
            trips.split("waitingTime=\"").skip(1).any(|w| !w.starts_with("0.00\"")),
            "{method}: nobody waited"
        );
    }
}

/// The realistic scenario's first hour with its pedestrians (`--pedestrians`): the crossings
/// keep the signal links the export gave them, every vehicle and every pedestrian arrives, and
/// a pedestrian, arriving at random and allowed to start only in the walk, waits on average
/// what a walk of w seconds a cycle C gives, (C - w)^2 / 2C.
fn pedestrians_cross_on_their_walk_and_wait_as_the_cycle_says() {
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/abshar-realistic.toml");
    let dir = tempfile::tempdir().unwrap();
    let export = Command::new(env!("CARGO_BIN_EXE_sifrc"))
        .args(["export-sumo", "-c", config, "--plan", "webster", "--periods", "4", "--tail-s", "600"])
        .args(["--pedestrians", "--backend", "cpu", "--out", "ex"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(export.status.success(), "{}", String::from_utf8_lossy(&export.stderr));
    let ex = dir.path().join("ex");
    let net = std::fs::read_to_string(ex.join("sifrc.net.xml")).unwrap();
    assert_eq!(net.matches("function=\"crossing\"").count(), 4, "a crossing per crosswalk");
    for k in 20..24 {
        assert!(net.contains(&format!("tl=\"C\" linkIndex=\"{k}\" dir=\"s\"")), "crossing link {k}");
    }
    let detectors = std::fs::read_to_string(ex.join("sifrc.add.xml")).unwrap();
    assert!(!detectors.contains("_0\" pos"), "no stop-line loop on a sidewalk");
    assert_eq!(sumo_outcome(&ex), "clear");
    let routes = std::fs::read_to_string(ex.join("sifrc.rou.xml")).unwrap();
    let trips = std::fs::read_to_string(ex.join("tripinfo.xml")).unwrap();
    let people = routes.matches("<person ").count();
    assert!(people > 200, "{people} pedestrians");
    assert_eq!(trips.matches("<personinfo id=").count(), people, "every pedestrian arrives");
    assert_eq!(trips.matches("<tripinfo id=").count(), routes.matches("<vehicle ").count());
    let waits: Vec<f64> = (trips.split("<personinfo ").skip(1))
        .map(|p| p.split("waitingTime=\"").nth(1).unwrap().split('"').next().unwrap().parse().unwrap())
        .collect();
    let scn = sifrc::model::scenario::Scenario::load(std::path::Path::new(config)).unwrap();
    let (cycle, walk) = (scn.cycle as f64, scn.crosswalks[0].walk as f64);
    assert!(scn.crosswalks.iter().all(|c| c.walk as f64 == walk));
    assert!(waits.iter().all(|&w| w < cycle), "nobody misses a walk: {waits:?}");
    let mean = waits.iter().sum::<f64>() / waits.len() as f64;
    let expected = (cycle - walk).powi(2) / (2.0 * cycle);
    assert!((mean / expected - 1.0).abs() < 0.15, "mean wait {mean:.1} s, (C - w)^2 / 2C = {expected:.1} s");
}

/// Runs `scripts/SCRIPT` with this build of sifrc, the realistic scenario, `args` and an
/// output folder of its own; returns that folder and the JSON file `json` written there.
fn run_script(script: &str, args: &[&str], json: &str) -> (tempfile::TempDir, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    let run = Command::new("python3")
        .arg(format!("{root}/scripts/{script}"))
        .args(["--sifrc", env!("CARGO_BIN_EXE_sifrc")])
        .arg("--config")
        .arg(format!("{root}/configs/abshar-realistic.toml"))
        .args(args)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(run.status.success(), "{script}: {}", String::from_utf8_lossy(&run.stderr));
    let json = serde_json::from_str(&std::fs::read_to_string(dir.path().join(json)).unwrap()).unwrap();
    (dir, json)
}

/// scripts/validate-sumo.py on the light state of the realistic scenario at 60 and 80 s
/// (Webster's splits), one seed, no split grids: both models' delays at both cycles, SUMO's
/// runs classified, its table written.
fn the_validation_runs_a_small_state_on_two_cycles() {
    let args = [
        "--states",
        "light",
        "--cycles",
        "60:80:20",
        "--seeds",
        "1",
        "--split-cycles",
        "none",
        "--jobs",
        "2",
    ];
    let (out, json) = run_script("validate-sumo.py", &args, "validation.json");
    let cycles = &json["states"][0]["cycles"];
    assert_eq!(cycles["points"], serde_json::json!([60, 80]), "{cycles}");
    assert_eq!(cycles["locked"], serde_json::json!([]), "the light state does not lock up");
    for (sumo, ours) in
        cycles["curve_sumo"].as_array().unwrap().iter().zip(cycles["curve_sifrc"].as_array().unwrap())
    {
        let (sumo, ours) = (sumo.as_f64().unwrap(), ours.as_f64().unwrap());
        assert!(
            sumo > 0.0 && ours > 0.0 && (0.3..3.0).contains(&(ours / sumo)),
            "sifrc {ours} veh·h, SUMO {sumo}"
        );
    }
    let table = std::fs::read_to_string(out.path().join("validation.md")).unwrap();
    assert!(table.lines().any(|l| l.starts_with("| light |")), "{table}");
}

/// scripts/left-capacity-sumo.py at a light and a heavy opposing flow, one seed: SUMO's
/// left-turners find fewer gaps in the heavier stream, and the plant's setting that fits best
/// (docs/validation.md, "The permitted-left capacity in SUMO") follows them at both flows.
fn sumo_left_turners_take_fewer_gaps_as_the_opposing_flow_grows() {
    let (out, json) = run_script(
        "left-capacity-sumo.py",
        &["--seeds", "1", "--opposing", "200,1200"],
        "left-capacity.json",
    );
    let sumo = |v: &str| json["sumo"][v].as_f64().unwrap();
    assert!(sumo("200") > 2.0 * sumo("1200") && sumo("1200") > 0.0, "{}", json["sumo"]);
    let best = &json["plant"][0];
    assert!(best["mean_abs_error"].as_f64().unwrap() < 0.15, "{best}");
    assert!(out.path().join("left-capacity.md").exists());
}
