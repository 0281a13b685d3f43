//! The module graph of `src/`: every `crate::` and `super::` path of every file (in `use`
//! lines and inline alike) is read, and the imports must form no cycle and must run one way,
//! down the layers declared here once: a folder of `src/` (or a file at its top) may import
//! only from the folders below it, and the files of one folder from each other without a
//! circle. Also where `unsafe` may live, and that the README's map names every folder. Plain
//! Rust: it reads the sources as text.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The top-level modules (folders of `src/`, or files at its top), from the bottom up.
const LAYERS: &[&str] = &[
    "error",    // What can go wrong, with its exit status.
    "output",   // Files and formats, nothing of the domain.
    "engine",   // The plant, the lockstep kernel, the CPU backend and batches.
    "gpu",      // The wgpu backend, and the choice between it and the CPU.
    "model",    // The intersection, its demand and signal plans, seeded streams, detector faults.
    "ingest",   // Real data in.
    "shard",    // Cutting a command into shards and checking a set of them.
    "control",  // The timing methods, the days they run, the rule base.
    "report",   // The engineers' measures and the statistics of many days.
    "export",   // Simulated days out: SUMO scenarios, event logs, timing tables.
    "study",    // Sweeps over many days and levels (measured as the exports log them).
    "bench",    // What `sifrc bench` measures.
    "commands", // The command line: options in, one call per command.
];

/// The modules allowed `unsafe` code, each for one reason.
const UNSAFE: &[(&str, &str)] = &[
    ("engine::simd::x86", "SIMD intrinsics behind a detected-CPU token"),
    ("engine::simd::x86::avx512bw", "the same, for AVX-512BW (the safety argument is its parent's)"),
    ("output::folder", "renameat2, the atomic swap of an output folder"),
];

/// Module path (`engine::plant`, `gpu` for gpu/mod.rs) -> its code, comments left out.
type Tree = BTreeMap<String, String>;

/// Every `.rs` file under `src/` but lib.rs and main.rs.
fn read_tree(src: &Path) -> Tree {
    fn walk(dir: &Path, prefix: &[String], tree: &mut Tree) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            if path.is_dir() {
                walk(&path, &[prefix, &[name]].concat(), tree);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs")
                || (prefix.is_empty() && ["lib", "main"].contains(&&*name))
            {
                continue;
            }
            let module = if name == "mod" { prefix.to_vec() } else { [prefix, &[name]].concat() };
            tree.insert(module.join("::"), code(&std::fs::read_to_string(&path).unwrap()));
        }
    }
    let mut tree = Tree::new();
    walk(src, &[], &mut tree);
    tree
}

/// `text` without its `//` comments.
fn code(text: &str) -> String {
    text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
}

/// The `a::b::c` at the start of `rest`, as segments, and what follows it.
fn segments(mut rest: &str) -> (Vec<String>, &str) {
    let ident = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
    let mut out = Vec::new();
    loop {
        let id = ident(rest);
        if id.is_empty() {
            break;
        }
        rest = &rest[id.len()..];
        out.push(id);
        match rest.strip_prefix("::") {
            Some(r) => rest = r,
            None => break,
        }
    }
    (out, rest)
}

/// The paths (as segments) that follow `prefix` in `code`: `crate::a::b::C` gives [a, b, C];
/// a group `crate::{a, b::c}` gives [a] and [b, c].
fn paths_after(code: &str, prefix: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (at, _) in code.match_indices(prefix) {
        if code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':') {
            continue; // `sifrc_crate::` or `a::super::`
        }
        let (head, rest) = segments(&code[at + prefix.len()..]);
        match rest.strip_prefix('{') {
            Some(group) => {
                let group = &group[..group.find('}').unwrap_or(group.len())];
                for item in group.split(',') {
                    let (tail, _) = segments(item.trim());
                    out.push([head.clone(), tail].concat());
                }
            }
            None => out.push(head),
        }
    }
    out
}

/// Module -> the other modules it names: each path resolved to the longest module it starts
/// with (`crate::engine::plant::Walk` names `engine::plant`).
fn imports(tree: &Tree) -> BTreeMap<String, BTreeSet<String>> {
    let resolve = |segments: &[String]| -> Option<String> {
        (1..=segments.len()).rev().map(|n| segments[..n].join("::")).find(|m| tree.contains_key(m))
    };
    tree.iter()
        .map(|(module, code)| {
            let parent: Vec<String> = module.split("::").map(String::from).collect();
            let parent = &parent[..parent.len().saturating_sub(1)];
            let mut used: BTreeSet<String> =
                paths_after(code, "crate::").iter().filter_map(|p| resolve(p)).collect();
            used.extend(paths_after(code, "super::").iter().filter_map(|p| resolve(&[parent, p].concat())));
            used.remove(module);
            (module.clone(), used)
        })
        .collect()
}

fn top(module: &str) -> &str {
    module.split("::").next().unwrap()
}

/// Imports against the layer order, and top-level modules in no layer (or layers naming none).
fn layer_violations(tree: &Tree, layers: &[&str]) -> Vec<String> {
    let layer_of = |m: &str| layers.iter().position(|l| *l == top(m));
    let mut wrong = Vec::new();
    let tops: BTreeSet<&str> = tree.keys().map(|m| top(m)).collect();
    wrong.extend(tops.iter().filter(|t| !layers.contains(t)).map(|t| format!("src/{t} is in no layer")));
    wrong.extend(
        layers.iter().filter(|l| !tops.contains(*l)).map(|l| format!("layer {l} names nothing in src/")),
    );
    for (module, used) in imports(tree) {
        let Some(mine) = layer_of(&module) else { continue };
        for u in used {
            match layer_of(&u) {
                Some(theirs) if theirs < mine || top(&u) == top(&module) => {}
                Some(theirs) => wrong.push(format!("{module} (layer {mine}) imports {u} (layer {theirs})")),
                None => wrong.push(format!("{module} imports {u}, which is in no layer")),
            }
        }
    }
    wrong
}

/// Every import cycle, as `a -> b -> a` (depth-first; a module met again on the current path
/// closes one).
fn cycles(tree: &Tree) -> Vec<String> {
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
        found: &mut Vec<String>,
    ) {
        if let Some(k) = path.iter().position(|p| p == m) {
            found.push([&path[k..], &[m.to_string()]].concat().join(" -> "));
            return;
        }
        if !done.insert(m.to_string()) {
            return;
        }
        path.push(m.to_string());
        for next in graph.get(m).into_iter().flatten() {
            visit(next, graph, path, done, found);
        }
        path.pop();
    }
    let graph = imports(tree);
    let (mut done, mut found) = (BTreeSet::new(), Vec::new());
    for m in graph.keys() {
        visit(m, &graph, &mut Vec::new(), &mut done, &mut found);
    }
    found
}

/// Modules with `unsafe` that may not have it, and modules allowed it that no longer need it.
fn unsafe_violations(tree: &Tree, allowed: &[(&str, &str)]) -> Vec<String> {
    let allowed: BTreeSet<&str> = allowed.iter().map(|(m, _)| *m).collect();
    let with: BTreeSet<&str> =
        tree.iter().filter(|(_, c)| c.contains("unsafe")).map(|(m, _)| m.as_str()).collect();
    let mut wrong: Vec<String> =
        with.difference(&allowed).map(|m| format!("{m} has `unsafe` code; only {allowed:?} may")).collect();
    wrong.extend(allowed.difference(&with).map(|m| format!("{m} is allowed `unsafe` but no longer has any")));
    wrong
}

fn src_tree() -> Tree {
    read_tree(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"))
}

#[test]
fn imports_run_down_the_layers() {
    let wrong = layer_violations(&src_tree(), LAYERS);
    assert!(wrong.is_empty(), "imports against the layer order:\n{}", wrong.join("\n"));
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let found = cycles(&src_tree());
    assert!(found.is_empty(), "import cycles:\n{}", found.join("\n"));
}

#[test]
fn unsafe_code_stays_in_its_modules() {
    let wrong = unsafe_violations(&src_tree(), UNSAFE);
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn the_readme_maps_every_folder() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let tree = src_tree();
    let folders: BTreeSet<&str> = tree
        .keys()
        .filter(|m| tree.keys().any(|k| k.starts_with(&format!("{m}::"))))
        .map(|m| top(m))
        .collect();
    for folder in folders {
        assert!(
            readme.contains(&format!("- `src/{folder}/`")),
            "README's \"Where things are\" has no line for src/{folder}/"
        );
    }
}

#[test]
fn the_reader_sees_use_lines_groups_inline_and_super_paths() {
    let tree: Tree = [
        ("a", "use crate::b::X;\nuse crate::{c, d::Y};\nfn f() { crate::e::g(); } // crate::z\n"),
        ("f::one", "use super::two::Z;"),
        ("f::two", ""),
        ("b", ""),
        ("c", ""),
        ("d", ""),
        ("e", ""),
    ]
    .into_iter()
    .map(|(m, t)| (m.to_string(), code(t)))
    .collect();
    let graph = imports(&tree);
    assert_eq!(graph["a"], ["b", "c", "d", "e"].map(String::from).into_iter().collect());
    assert_eq!(graph["f::one"], ["f::two".to_string()].into_iter().collect());
}

#[test]
fn the_checker_refuses_an_import_up_the_layers_and_a_circle() {
    let tree: Tree = [
        ("low", "use crate::high::X;"),
        ("mid::a", "use crate::mid::b::Y;"),
        ("mid::b", "use crate::mid::a::Z;"),
        ("high", "use crate::low::W;\nuse crate::mid::a::V;"),
        ("stray", ""),
    ]
    .into_iter()
    .map(|(m, t)| (m.to_string(), code(t)))
    .collect();
    let layers = ["low", "mid", "high", "gone"];
    let wrong = layer_violations(&tree, &layers);
    assert!(wrong.contains(&"low (layer 0) imports high (layer 2)".to_string()), "{wrong:?}");
    assert!(wrong.contains(&"src/stray is in no layer".to_string()), "{wrong:?}");
    assert!(wrong.contains(&"layer gone names nothing in src/".to_string()), "{wrong:?}");
    assert_eq!(wrong.len(), 3, "{wrong:?}");
    let found = cycles(&tree);
    assert!(found.iter().any(|c| c == "mid::a -> mid::b -> mid::a"), "{found:?}");
    assert!(
        found.iter().any(|c| c.contains("low -> high -> low") || c.contains("high -> low -> high")),
        "{found:?}"
    );
    let unsafe_tree: Tree = [("x", "unsafe { f() }".to_string()), ("y", String::new())]
        .into_iter()
        .map(|(m, t)| (m.to_string(), t))
        .collect();
    assert_eq!(unsafe_violations(&unsafe_tree, &[("y", "")]).len(), 2);
}

/// The three twins of the plant, which keep every rule of a second in one file each.
const TWINS: [&str; 3] = ["src/engine/plant.rs", "src/engine/lockstep.rs", "shaders/plant.wgsl"];

#[test]
fn no_file_is_over_500_lines_but_the_plants_twins_which_say_so() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                files(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs" || e == "wgsl") {
                out.push(path);
            }
        }
    }
    let mut all = Vec::new();
    files(&root.join("src"), &mut all);
    files(&root.join("shaders"), &mut all);
    for path in all {
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.strip_prefix(root).unwrap().to_string_lossy().into_owned();
        if TWINS.contains(&name.as_str()) {
            let head: String = text.lines().take_while(|l| l.starts_with("//")).collect::<Vec<_>>().join(" ");
            assert!(
                head.contains("one of the") || head.contains("One of the"),
                "{name} does not say it is a twin"
            );
        } else {
            assert!(text.lines().count() <= 500, "{name} has {} lines (at most 500)", text.lines().count());
        }
    }
}

#[test]
fn command_line_parsing_stays_in_the_commands_layer() {
    for (module, code) in src_tree() {
        if top(&module) != "commands" {
            assert!(
                !code.contains("clap"),
                "{module} uses clap: the domain takes plain settings from commands/"
            );
        }
    }
}
