//! The module graph of `src/`: every `crate::` path (in `use` lines and inline alike) is read,
//! and the imports must form no cycle and must run one way, down the layer order declared
//! here once. Plain Rust: it reads the sources as text.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// From the bottom up. A module may import only modules of lower layers (not its own).
const LAYERS: &[&[&str]] = &[
    &["error"],
    // Leaves that know nothing of the domain.
    &["output", "plots", "stats", "layout", "eventlog", "html", "simd"],
    // The plant, the arithmetic of signal plans, the random streams.
    &["plant", "signal", "streams", "budget", "detectors", "tmc"],
    // The plant for many candidates at once.
    &["lockstep", "faults"],
    // Which CPU plant walks a batch, and how it is cut into groups of candidates.
    &["cpu"],
    &["scenario"],
    &["arrivals"],
    // Jobs and batches, and the backends that run them.
    &["engine"],
    &["schedule"],
    &["gpu"],
    &["backend"],
    &["common", "fuzzy", "checkpoint"],
    &["controllers", "shard"],
    // The day runner and its summaries.
    &["day"],
    &["report"],
    // A sweep's statistics over its days, and their tables.
    &["sweep_stats"],
    // Commands, each owning its options and its output.
    &["rulebase", "compare", "sweep", "simulate", "bench", "sumo", "import"],
    // Putting the shards of a command back together, through that command's own outputs.
    &["merge"],
    &["cli"],
];

/// The modules allowed `unsafe` code, each for one reason.
const UNSAFE: &[(&str, &str)] = &[
    ("simd", "SIMD intrinsics behind a detected-CPU token"),
    ("output", "renameat2, the atomic swap of an output folder"),
];

/// Every `src/*.rs` but lib.rs and main.rs: (module name, text).
fn sources() -> Vec<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if path.extension().is_none_or(|e| e != "rs") || name == "lib" || name == "main" {
            continue;
        }
        out.push((name, std::fs::read_to_string(&path).unwrap()));
    }
    out
}

/// `text` without its `//` comments.
fn code(text: &str) -> String {
    text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
}

/// Module name -> the modules it names through `crate::`.
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    sources()
        .into_iter()
        .map(|(name, text)| {
            let used = crate_paths(&text).into_iter().filter(|m| *m != name).collect();
            (name, used)
        })
        .collect()
}

/// The first segment of every `crate::` path in `text`, comments left out; `crate::{a, b::c}`
/// names `a` and `b`.
fn crate_paths(text: &str) -> BTreeSet<String> {
    let code = code(text);
    let ident = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
    let mut out = BTreeSet::new();
    for (at, _) in code.match_indices("crate::") {
        if code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
            continue; // `sifrc_crate::` or the like
        }
        let rest = &code[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let group = &group[..group.find('}').unwrap_or(group.len())];
            out.extend(group.split(',').map(|p| ident(p.trim())).filter(|m| !m.is_empty()));
        } else {
            out.insert(ident(rest));
        }
    }
    out
}

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

#[test]
fn every_module_has_a_layer() {
    let graph = imports();
    for module in graph.keys() {
        assert!(layer_of(module).is_some(), "src/{module}.rs is in no layer of tests/architecture.rs");
    }
    for module in LAYERS.iter().flat_map(|l| l.iter()) {
        assert!(
            graph.contains_key(*module),
            "tests/architecture.rs names {module}, which src/ does not have"
        );
    }
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let graph = imports();
    // Depth-first search; a module met again on the current path closes a cycle.
    fn visit<'a>(
        m: &'a str,
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
    ) {
        if let Some(k) = path.iter().position(|&p| p == m) {
            let cycle = [&path[k..], &[m]].concat().join(" -> ");
            panic!("import cycle: {cycle}");
        }
        if !done.insert(m) {
            return;
        }
        path.push(m);
        for next in graph.get(m).into_iter().flatten() {
            visit(next, graph, path, done);
        }
        path.pop();
    }
    let mut done = BTreeSet::new();
    for m in graph.keys() {
        visit(m, &graph, &mut Vec::new(), &mut done);
    }
}

#[test]
fn imports_run_down_the_layers() {
    let mut wrong = Vec::new();
    for (module, used) in imports() {
        let Some(mine) = layer_of(&module) else { continue };
        for u in used {
            match layer_of(&u) {
                Some(theirs) if theirs < mine => {}
                Some(_) => wrong
                    .push(format!("{module} (layer {mine}) imports {u} (layer {})", layer_of(&u).unwrap())),
                None => wrong.push(format!("{module} imports {u}, which is in no layer")),
            }
        }
    }
    assert!(wrong.is_empty(), "imports against the layer order:\n{}", wrong.join("\n"));
}

#[test]
fn the_reader_sees_use_lines_groups_and_inline_paths() {
    let text = "use crate::a::X;\nuse crate::{b, c::Y};\nfn f() { crate::d::g(); } // crate::e\n";
    assert_eq!(crate_paths(text), ["a", "b", "c", "d"].map(String::from).into_iter().collect());
}

#[test]
fn unsafe_code_stays_in_its_modules() {
    let allowed: BTreeSet<&str> = UNSAFE.iter().map(|(m, _)| *m).collect();
    let mut with_unsafe = BTreeSet::new();
    for (module, text) in sources() {
        if code(&text).contains("unsafe") {
            assert!(
                allowed.contains(module.as_str()),
                "src/{module}.rs has `unsafe` code; only {UNSAFE:?} may"
            );
            with_unsafe.insert(module);
        }
    }
    assert_eq!(
        with_unsafe,
        allowed.iter().map(|m| m.to_string()).collect(),
        "a module listed in UNSAFE no longer needs it"
    );
}
