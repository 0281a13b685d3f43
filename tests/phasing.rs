//! `sifrc phasing` and the protected-left scenario: the ring-barrier plan an engineer reads,
//! and a scenario that is the realistic day on another intersection.

use std::path::Path;
use std::process::Command;

use sifrc::model::intersection::LeftTurn;
use sifrc::model::scenario::Scenario;

fn root(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

#[test]
fn phasing_times_the_protected_left_intersection() {
    let dir = tempfile::tempdir().unwrap();
    let config = root("configs/abshar-protected.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_sifrc"))
        .args([
            "phasing",
            "-c",
            config.to_str().unwrap(),
            "--cycle",
            "100",
            "--split-step",
            "5",
            "--plan",
            "fixed",
            "--out",
            "res",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        stdout.contains("ring 1: 1 2 | 4")
            && stdout.contains("left protected on 5 (leading), permitted on 2"),
        "{stdout}"
    );
    assert!(stdout.contains(
        "N left: 149 x 1800 = 267911 against 110000 (3 opposing lanes): protect (here: protected)"
    ));
    assert!(stdout.contains("E left: 149 x 614 = 91672 against 110000 (3 opposing lanes): permitted will do"));
    let res = dir.path().join("res");
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(res.join("plan.json")).unwrap()).unwrap();
    // Side 1: 1 + 2 and 5 + 6, each (100 - 3 x 6) / 3 = 27 s on the critical path 1, 2, 4.
    assert_eq!(plan["green_s"], serde_json::json!([27, 27, 0, 28, 27, 27, 0, 28]));
    assert_eq!(plan["split_step_s"], 5);
    let csv = std::fs::read_to_string(res.join("states.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 101);
    assert!(rows[0].starts_with("second,N left,N through,N right,E left"));
    // The leading lefts together, then the throughs with the lefts permitted, then the
    // minor street; each with its yellow and all-red (6 s).
    assert_eq!(rows[1], "0,G,r,r,r,r,r,G,r,r,r,r,r");
    assert_eq!(rows[1 + 33], "33,g,G,G,r,r,r,g,G,G,r,r,r");
    assert_eq!(rows[1 + 66], "66,r,r,r,g,G,G,r,r,r,g,G,G");
    let svg = std::fs::read_to_string(res.join("ring-barrier.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("Φ5 27 s") && svg.trim_end().ends_with("</svg>"));
}

#[test]
fn the_protected_scenario_is_the_realistic_day_on_another_intersection() {
    let realistic = Scenario::load(&root("configs/abshar-realistic.toml")).unwrap();
    let protected = Scenario::load(&root("configs/abshar-protected.toml")).unwrap();
    for (a, b) in realistic.approaches.iter().zip(&protected.approaches) {
        assert_eq!(
            (&a.arrivals, &a.left, &a.through, &a.right),
            (&b.arrivals, &b.left, &b.through, &b.right)
        );
    }
    assert_eq!(realistic.phases, protected.phases);
    assert_eq!(realistic.crosswalks, protected.crosswalks);
    assert_eq!(realistic.plant_params(), protected.plant_params());
    assert_eq!((realistic.headways, realistic.bunching), (protected.headways, protected.bunching));
    assert!(realistic.intersection.is_paper() && !protected.intersection.is_paper());
    let legs = &protected.intersection.legs;
    assert_eq!(
        legs.map(|l| l.left),
        [
            LeftTurn::ProtectedPermitted(5),
            LeftTurn::Permitted,
            LeftTurn::ProtectedPermitted(1),
            LeftTurn::Permitted
        ]
    );
    // Every phase's minimum: the walk and clearance of the crosswalks walking with it.
    let mins: Vec<u32> = [1, 2, 4, 5, 6, 8].iter().map(|&p| protected.phase_times[p - 1].min_green).collect();
    assert_eq!(mins, [5, 21, 26, 5, 21, 26]);
}
