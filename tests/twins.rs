//! The three plants read side by side: `src/engine/plant.rs`, the WGSL shader and the lockstep
//! kernel define the same rule functions, under the same names, in the same order. What one
//! of them does not have is listed here with the reason.

use std::path::Path;

fn source(path: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

/// The names of the functions `text` defines, in order (comments left out).
fn functions(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in text.lines().map(|l| l.split("//").next().unwrap_or("")) {
        for (at, _) in line.match_indices("fn ") {
            if line[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let name: String =
                line[at + 3..].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if !name.is_empty() && line[at + 3 + name.len()..].starts_with(['(', '<']) {
                out.push(name);
            }
        }
    }
    out
}

/// The scalar plant's functions that are not rules of a second: the walk's life around them,
/// and the two table reads the lockstep kernel shares.
const PLANT_ONLY: &[(&str, &str)] = &[
    ("event_time", "the table read both CPU plants share; the shader reads its cache (event_at)"),
    ("next_conflict_after", "the look-ahead both CPU plants share; the shader has it in next_conflict"),
    ("new", "a walk begins: the shader's run_jobs sets up its invocation's variables"),
    ("second", "one second of the walk: the shader's run_jobs loop"),
    ("end", "a walk ends: the shader's run_jobs writes its result"),
    ("run_job", "one job: the shader's entry point run_jobs"),
    ("first_intervals", "where a controller's day begins, set once (DayPlant), not a rule of a second"),
];

/// The shader's functions that are not rules: the layout helpers of `layout.rs` (WGSL has no
/// modules), its event cache, its entry point.
const SHADER_ONLY: &[(&str, &str)] = &[
    ("sequence_index", "layout.rs"),
    ("phase_bit", "layout.rs"),
    ("lane_index", "layout.rs"),
    ("vehicle_time", "layout.rs"),
    ("vehicle_approach", "layout.rs"),
    ("vehicle_lane", "layout.rs"),
    ("vehicle_movement", "layout.rs"),
    ("pack_cycle_queues", "layout.rs"),
    ("fill_cache", "the workgroup's cache of the table's events"),
    ("measure_approach", "measure's loop over approaches, unrolled (llvmpipe's limit on loop iterations)"),
    ("count_green", "measure's loop over phases, unrolled (llvmpipe's limit on loop iterations)"),
    ("approach_seen", "phase_seen's loop over approaches, unrolled (llvmpipe's limit on loop iterations)"),
    ("run_jobs", "the entry point: Walk::new, second and end of plant.rs"),
];

/// Rules of the scalar plant that the lockstep kernel has in another form.
const NOT_IN_LOCKSTEP: &[(&str, &str)] = &[
    ("side_phases", "a batch-wide mask: calls plant::side_phases"),
    ("event_entry", "the second's arrivals are the same for every candidate: read once, inline"),
    ("event_at", "likewise, through the shared event_time"),
    ("queue_changed", "critical lanes are recomputed from the queues in measure"),
    ("next_conflict", "one search for all candidates, through next_conflict_after in left_blocked"),
    ("left_clear", "a mask within left_blocked"),
    ("lane_detected", "within lane_seen, for every candidate at once"),
    ("join", "a stage's masks are set phase by phase"),
    ("ring_phase", "ring_at: a ring's interval tested against each of its places"),
    ("pedestrian_time_at", "the candidates' shared cursor calls plant::pedestrian_time_at"),
    ("drawn_lanes", "a batch-wide test: calls plant::drawn_lanes"),
    ("lane_l_ordered", "a batch-wide test: calls plant::lane_l_ordered"),
    ("lefts_overflow", "a batch-wide test: calls plant::lefts_overflow"),
    ("carries_throughs", "a batch-wide test: calls plant::carries_throughs"),
    (
        "discharge_group",
        "a group's first lane in discharge_approach, its further ones in discharge_further_lanes",
    ),
    ("record_cycle", "done by each candidate's scalar walk"),
    ("begin", "done by each candidate's scalar walk (Walk::new)"),
    ("finish", "done by each candidate's scalar walk (Walk::end)"),
];

/// The lockstep kernel's functions that the scalar plant has not: its life around the rules,
/// the masks of the per-candidate decisions (the phases shown, a stage of none, each
/// approach's rights of way, a ring at a place, the places of a ring, a call on a side), the
/// arrivals of one of the tables whose candidates share a vector, and a repeating plan's stages
/// read back from the cycle before.
const LOCKSTEP_ONLY: &[&str] = &[
    "new",
    "each_word",
    "each_wide_word",
    "shown",
    "second",
    "repeated_plan_stage",
    "plan_repeats",
    "empty_stage",
    "rights",
    "arrival_lanes",
    "lanes_of",
    "discharge_further_lanes",
    "ring_at",
    "places",
    "any_call",
    "admit_table_arrivals",
];

fn names(list: &[(&'static str, &'static str)]) -> Vec<&'static str> {
    list.iter().map(|(n, _)| *n).collect()
}

/// The scalar plant's rule functions, in order.
fn plant_rules() -> Vec<String> {
    let skip = names(PLANT_ONLY);
    functions(&source("src/engine/plant.rs")).into_iter().filter(|f| !skip.contains(&f.as_str())).collect()
}

#[test]
fn the_shader_defines_the_plants_rules_in_the_same_order() {
    let skip = names(SHADER_ONLY);
    let shader: Vec<String> = functions(&source("shaders/plant.wgsl"))
        .into_iter()
        .filter(|f| !skip.contains(&f.as_str()))
        .collect();
    assert_eq!(shader, plant_rules(), "plant.wgsl (left) against plant.rs (right)");
}

#[test]
fn the_lockstep_kernel_defines_the_plants_rules_in_the_same_order() {
    let text = source("src/engine/lockstep.rs");
    let start = text.find("> WideWalk<'a, S, BOUNDED, LOST> {").expect("the kernel's impl block");
    let kernel: Vec<String> =
        functions(&text[start..]).into_iter().filter(|f| !LOCKSTEP_ONLY.contains(&f.as_str())).collect();
    let folded = names(NOT_IN_LOCKSTEP);
    let rules: Vec<String> = plant_rules().into_iter().filter(|f| !folded.contains(&f.as_str())).collect();
    assert_eq!(kernel, rules, "lockstep.rs (left) against plant.rs (right)");
}

#[test]
fn the_reader_finds_functions_in_rust_and_wgsl() {
    let text = "fn a(x: u32) {}\n    pub(crate) fn b<'a>(\n// fn c()\nfn d() -> u32 { f() } // fn e(\nlet g = |x| x; nfn h()";
    assert_eq!(functions(text), ["a", "b", "d"]);
}
