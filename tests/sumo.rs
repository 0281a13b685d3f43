//! The SUMO export runs in Eclipse SUMO as it is: the network and the signal program load
//! without warnings and every exported vehicle arrives. Without SUMO this is ignored with the
//! reason, unless SIFRC_REQUIRE_SUMO=1 (as in CI, which installs it) makes that a failure.

mod common;

use common::tools::{self, Tool};
use std::process::Command;

fn main() {
    let found = Command::new("sumo").arg("--version").output().is_ok_and(|o| o.status.success());
    let missing =
        (!found).then(|| "`sumo` is not on the PATH (pip install eclipse-sumo==1.28.0)".to_string());
    let sumo = Tool { require: "SIFRC_REQUIRE_SUMO", missing };
    tools::run(vec![sumo.trial(
        "an_exported_day_runs_in_sumo_and_every_vehicle_arrives",
        an_exported_day_runs_in_sumo_and_every_vehicle_arrives,
    )]);
}

fn an_exported_day_runs_in_sumo_and_every_vehicle_arrives() {
    let dir = tempfile::tempdir().unwrap();
    for (flag, method) in [("--method", "fixed"), ("--method", "fuzzy-real"), ("--plan", "70")] {
        let out = format!("ex-{method}");
        let export = Command::new(env!("CARGO_BIN_EXE_sifrc"))
            .args(["export-sumo", flag, method, "--periods", "3", "--backend", "cpu", "--out", &out])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(export.status.success(), "{}", String::from_utf8_lossy(&export.stderr));
        let ex = dir.path().join(&out);
        assert!(ex.join("sifrc.net.xml").exists(), "netconvert built the network");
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
