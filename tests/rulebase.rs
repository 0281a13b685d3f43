//! The 625-state rule base: the shipped file is reproducible, and a reduced build behaves as a
//! traffic engineer expects.

use sifrc::control::fuzzy::{Levels, RuleBase, RuleRow};
use sifrc::control::rulebase;
use sifrc::control::rulebase::{Build, BuildSpec, Builder};
use sifrc::engine::batch::Reused;
use sifrc::engine::cpu::CpuBackend;
use sifrc::model::scenario::Scenario;
use sifrc::output::checkpoint::Checkpoint;
use sifrc::shard::Units;

const SHIPPED: &str = include_str!("../configs/rulebase-abshar.csv");

fn shipped() -> RuleBase {
    RuleBase::parse(SHIPPED, "configs/rulebase-abshar.csv", 5..=107).unwrap()
}

const PAPER: Levels = Levels::PAPER;

/// The paper's build settings with `reps` and `seed`.
fn spec(reps: usize, seed: u64) -> BuildSpec {
    BuildSpec { reps, seed, levels: PAPER }
}

fn rows(builder: &Builder, indices: &[usize]) -> Vec<RuleRow> {
    let levels = builder.levels();
    let states: Vec<_> = indices.iter().map(|&s| (s as u64, levels.state_densities(s))).collect();
    let evals = builder.evaluate(&states, &CpuBackend::default(), &mut Reused::default()).unwrap();
    indices.iter().zip(&evals).map(|(&s, e)| e.row(s, builder.scenario(), levels)).collect()
}

#[test]
fn shipped_rows_regenerate_exactly() {
    let rb = shipped();
    assert!(
        SHIPPED.contains("# made by: sifrc rulebase --reps 100 --seed 1 --out configs/rulebase-abshar.csv")
    );
    let scn = Scenario::builtin();
    let builder = Builder::new(&scn, spec(100, 1));
    let sample = [0, 131, 312, 499, 624];
    for (s, row) in sample.iter().zip(rows(&builder, &sample)) {
        assert_eq!(rb.rows[*s], row, "state {:?}", PAPER.state_levels(*s));
    }
}

#[test]
fn shipped_table_covers_every_state_once() {
    let rb = shipped();
    assert_eq!(rb.rows.len(), PAPER.states());
    for (index, row) in rb.rows.iter().enumerate() {
        let levels = row.levels().map(|l| l as usize - 1);
        assert_eq!(PAPER.state_index(levels), index);
        assert_eq!(row.reps, Some(100));
    }
}

/// The built-in scenario with the same turning shares on every approach, so that swapping the
/// phases' densities is a true symmetry.
fn symmetric_scenario() -> Scenario {
    let mut scn = Scenario::builtin();
    for a in &mut scn.approaches {
        a.left.fill(0.1);
        a.through.fill(0.8);
        a.right.fill(0.1);
    }
    scn
}

#[test]
fn symmetric_states_get_a_balanced_split() {
    let scn = symmetric_scenario();
    let builder = Builder::new(&scn, spec(100, 3));
    // Phase A (roads 1, 3) and phase B (roads 2, 4) see the same pair of densities, none past
    // 1.5: where an approach is far past capacity one period's optimum depends on which phase
    // the replication's start position serves first (docs/rulebase.md).
    let states: Vec<usize> = [[0, 0, 0, 0], [1, 1, 1, 1], [2, 2, 2, 2], [1, 2, 2, 1], [0, 2, 2, 0]]
        .iter()
        .map(|&l| PAPER.state_index(l))
        .collect();
    for (s, row) in states.iter().zip(rows(&builder, &states)) {
        assert!(
            (row.green_a - 56.0).abs() <= 2.0,
            "state {:?}: green {} not within 2 s of 56",
            PAPER.state_levels(*s),
            row.green_a
        );
    }
}

#[test]
fn more_phase_a_demand_never_means_much_less_phase_a_green() {
    let scn = Scenario::builtin();
    let reps = 12;
    let builder = Builder::new(&scn, spec(reps, 4));
    for (b2, b4) in [(0, 0), (1, 2), (3, 1)] {
        for road3 in [0, 2] {
            let states: Vec<usize> = (0..5).map(|l1| PAPER.state_index([l1, b2, road3, b4])).collect();
            let r = rows(&builder, &states);
            for w in r.windows(2) {
                let se = ((w[0].green_std.unwrap().powi(2) + w[1].green_std.unwrap().powi(2)) / reps as f64)
                    .sqrt();
                assert!(
                    w[1].green_a >= w[0].green_a - 3.0 * se - 1e-9,
                    "{:?} -> {:?}: {} then {} (noise {se:.2})",
                    w[0].levels(),
                    w[1].levels(),
                    w[0].green_a,
                    w[1].green_a
                );
            }
        }
    }
}

#[test]
fn an_interrupted_build_resumes_to_the_same_table() {
    let scn = Scenario::builtin();
    let settings = spec(1, 8);
    let builder = Builder::new(&scn, settings.clone());
    let fingerprint = rulebase::fingerprint(&rulebase::header(&scn, &settings, "test"), &scn);
    let dir = tempfile::tempdir().unwrap();
    let job = |fingerprint: &str, path: &std::path::Path, resume: bool| Build {
        builder: &builder,
        states: Units::all(625),
        chunk: 150,
        checkpoint: Checkpoint { path: path.to_path_buf(), fingerprint: fingerprint.to_string(), resume },
    };
    let (full_ckpt, ckpt) = (dir.path().join("full.partial"), dir.path().join("x.partial"));
    let full =
        rulebase::build(&job(&fingerprint, &full_ckpt, false), &CpuBackend::default(), |_| {}).unwrap();

    // Interrupt after the second batch of 150 states (its rows are on disk by then).
    let mut seen = 0;
    let interrupted = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        rulebase::build(&job(&fingerprint, &ckpt, false), &CpuBackend::default(), |n| {
            seen += n;
            assert!(seen < 300, "interrupted");
        })
    }));
    assert!(interrupted.is_err());
    let saved = std::fs::read_to_string(&ckpt).unwrap();
    assert_eq!(saved.lines().count(), 1 + 300);
    // A kill in the middle of the next row leaves it cut: it is dropped and built again.
    let next = saved.lines().nth(1).unwrap();
    std::fs::write(&ckpt, format!("{saved}{}", &next[..next.len() / 2])).unwrap();

    let mut resumed_from = None;
    let resumed = rulebase::build(&job(&fingerprint, &ckpt, true), &CpuBackend::default(), |n| {
        resumed_from.get_or_insert(n);
    })
    .unwrap();
    assert_eq!(resumed_from, Some(300), "it started from the checkpoint");
    assert_eq!(resumed, full);
    let lines: Vec<String> = std::fs::read_to_string(&ckpt).unwrap().lines().map(String::from).collect();
    assert_eq!(
        lines,
        std::fs::read_to_string(&full_ckpt).unwrap().lines().map(String::from).collect::<Vec<_>>()
    );

    // A checkpoint from other settings is refused.
    let other = rulebase::fingerprint(&rulebase::header(&scn, &spec(2, 8), "test"), &scn);
    let err = rulebase::build(&job(&other, &ckpt, true), &CpuBackend::default(), |_| {}).unwrap_err();
    assert!(err.to_string().contains("other settings"), "{err}");
}

/// The realistic scenarios' shipped rule bases are what `sifrc rulebase` makes of them.
#[test]
fn shipped_realistic_rows_regenerate_exactly() {
    let shipped = [
        ("abshar-realistic", include_str!("../configs/rulebase-abshar-realistic.csv")),
        ("undersaturated", include_str!("../configs/rulebase-undersaturated.csv")),
        ("oversaturated", include_str!("../configs/rulebase-oversaturated.csv")),
    ];
    for (name, text) in shipped {
        let made_by = format!(
            "# made by: sifrc rulebase --config configs/{name}.toml --reps 100 --seed 1 --out configs/rulebase-{name}.csv"
        );
        assert!(text.contains(&made_by), "{name}");
        let path = format!("{}/configs/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let scn = Scenario::load(std::path::Path::new(&path)).unwrap();
        let rb = RuleBase::parse(text, name, scn.feasible_greens(scn.cycle)).unwrap();
        assert_eq!(rb.rows.len(), PAPER.states());
        let builder = Builder::new(&scn, spec(100, 1));
        let sample = [0, 131, 312, 499, 624];
        for (s, row) in sample.iter().zip(rows(&builder, &sample)) {
            assert_eq!(rb.rows[*s], row, "{name}: state {:?}", PAPER.state_levels(*s));
        }
    }
}

/// A coarser base (three levels, 81 states) builds, says its levels in its header, reads back
/// as three levels, and is not a checkpoint of the paper's five.
#[test]
fn a_three_level_base_builds_and_reads_back() {
    let scn = Scenario::builtin();
    let three = BuildSpec { levels: Levels::new(3).unwrap(), ..spec(2, 5) };
    let builder = Builder::new(&scn, three.clone());
    let dir = tempfile::tempdir().unwrap();
    let build = Build {
        builder: &builder,
        states: Units::all(81),
        chunk: 81,
        checkpoint: Checkpoint { path: dir.path().join("b.partial"), fingerprint: "3".into(), resume: false },
    };
    let built = rulebase::build(&build, &CpuBackend::default(), |_| {}).unwrap();
    let header = rulebase::header(&scn, &three, "test");
    assert!(header.iter().any(|h| h.contains("density level 1-3 of each approach (set centres 0.3 1.5 2.7")));
    assert_ne!(header, rulebase::header(&scn, &spec(2, 5), "test"));
    let rb = RuleBase { origin: "built".into(), digest: 0, levels: three.levels, rows: built };
    let text = String::from_utf8(rb.to_csv(&header).unwrap()).unwrap();
    let back = RuleBase::parse(&text, "three.csv", scn.feasible_greens(scn.cycle)).unwrap();
    assert_eq!((back.levels, back.rows), (three.levels, rb.rows));
}
