//! The crate's layout: no import cycle between source files longer than a pair.
//!
//! Each file of `src/` (outside `src/bin/`, the CLI's own crate) is a node. A file depends on
//! another when it names an item through it: a `crate::a::b` or `super::b` path anywhere in its
//! code (test modules excepted), or, in a `mod.rs` or `lib.rs`, a `use child::…` of one of its
//! own sub-modules (a re-export). A path resolves to the longest module prefix that is a file
//! (`lib.rs` for an item defined at the crate root).
//! A parent declaring `mod child;` is not a dependency.
//!
//! A pair (a parent re-exporting a child that names the parent's own items, or two siblings that
//! share a helper each way) is allowed, and so is a star of such pairs around one parent; a
//! simple cycle through three files or more means a low module reaches back up through a higher
//! one, which this test reports file by file.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n != "bin") {
                rust_files(&path, out);
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// `src/a/b.rs` → `[a, b]`, `src/a/mod.rs` → `[a]`, `src/lib.rs` → `[]`.
fn module_of(src: &Path, file: &Path) -> Module {
    let rel = file.strip_prefix(src).expect("a file under src/").with_extension("");
    let mut parts: Module = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The code without comments and without its `#[cfg(test)]` module.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines()
        .map(|line| match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The paths named after `prefix` (`crate::`, `super::`, `use `): `a::b::c` gives one path,
/// `{a::b, c}` gives `a::b` and `c` (the first level of a group is enough to find the file).
fn paths_after(code: &str, prefix: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| is_ident(c) || c == ':') {
            continue;
        }
        out.extend(read_path(rest));
    }
    out
}

fn read_path(text: &str) -> Vec<Vec<String>> {
    let mut segs = Vec::new();
    let mut rest = text.trim_start();
    loop {
        if let Some(group) = rest.strip_prefix('{') {
            let end = matching_brace(group);
            let mut out = Vec::new();
            for item in split_top_level(&group[..end]) {
                for tail in read_path(item) {
                    out.push(segs.iter().cloned().chain(tail).collect());
                }
            }
            return out;
        }
        let len = rest.find(|c: char| !is_ident(c)).unwrap_or(rest.len());
        if len == 0 {
            break;
        }
        segs.push(rest[..len].to_owned());
        match rest[len..].strip_prefix("::") {
            Some(next) => rest = next,
            None => break,
        }
    }
    if segs.is_empty() {
        Vec::new()
    } else {
        vec![segs]
    }
}

fn matching_brace(text: &str) -> usize {
    let mut depth = 0;
    for (i, c) in text.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => return i,
            '}' => depth -= 1,
            _ => {}
        }
    }
    text.len()
}

fn split_top_level(text: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0, 0);
    for (i, c) in text.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&text[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&text[start..]);
    out
}

/// The file a path goes through: its longest prefix that is a module, or `lib.rs` (the empty
/// module) for an item defined there.
fn resolve(modules: &BTreeSet<Module>, path: &[String]) -> Option<Module> {
    (0..=path.len()).rev().map(|n| path[..n].to_vec()).find(|m| modules.contains(m))
}

fn dependency_graph(src: &Path) -> BTreeMap<Module, BTreeSet<Module>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let texts: BTreeMap<Module, (bool, String)> = files
        .iter()
        .map(|f| {
            let is_parent = f.file_name().is_some_and(|n| n == "mod.rs" || n == "lib.rs");
            (module_of(src, f), (is_parent, code_of(&std::fs::read_to_string(f).expect("a readable file"))))
        })
        .collect();
    let modules: BTreeSet<Module> = texts.keys().cloned().collect();
    let mut graph = BTreeMap::new();
    for (module, (is_parent, code)) in &texts {
        let mut named: Vec<Vec<String>> = paths_after(code, "crate::");
        for mut p in paths_after(code, "super::") {
            // `super` is the module's parent, whether the module is a file or a folder's mod.rs.
            let mut base = module.clone();
            base.pop();
            while p.first().is_some_and(|s| s == "super") {
                p.remove(0);
                base.pop();
            }
            named.push(base.into_iter().chain(p).collect());
        }
        if *is_parent {
            for p in paths_after(code, "use ") {
                let p = if p.first().is_some_and(|s| s == "self") { p[1..].to_vec() } else { p };
                if p.first().is_some_and(|s| s != "crate" && s != "super") {
                    named.push(module.iter().cloned().chain(p).collect());
                }
            }
        }
        let deps: BTreeSet<Module> = named.iter().filter_map(|p| resolve(&modules, p)).filter(|m| m != module).collect();
        graph.insert(module.clone(), deps);
    }
    graph
}

/// A simple cycle of three files or more, if there is one: a path u → v → w ⇝ u with w ≠ u,
/// where w reaches u without passing through v (then no file repeats). Pairs u ⇄ v, and stars
/// of pairs around a parent that re-exports its children, are not reported.
fn long_cycles(graph: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<Module>> {
    let path_avoiding = |from: &Module, to: &Module, avoid: &Module| -> Option<Vec<Module>> {
        // Breadth-first, so the path found is a shortest one and repeats no file.
        let mut previous: BTreeMap<&Module, &Module> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([from]);
        let mut seen: BTreeSet<&Module> = [from, avoid].into();
        while let Some(at) = queue.pop_front() {
            if at == to {
                let mut path = vec![to.clone()];
                let mut here = to;
                while let Some(&p) = previous.get(here) {
                    path.push(p.clone());
                    here = p;
                }
                path.reverse();
                return Some(path);
            }
            for next in &graph[at] {
                if seen.insert(next) {
                    previous.insert(next, at);
                    queue.push_back(next);
                }
            }
        }
        None
    };
    let mut found: Vec<Vec<Module>> = Vec::new();
    for (u, vs) in graph {
        for v in vs {
            for w in graph[v].iter().filter(|w| *w != u) {
                if let Some(back) = path_avoiding(w, u, v) {
                    let mut cycle = vec![u.clone(), v.clone()];
                    cycle.extend(back.into_iter().take_while(|m| m != u));
                    let mut key = cycle.clone();
                    key.sort();
                    if !found.iter().any(|c| {
                        let mut k = c.clone();
                        k.sort();
                        k == key
                    }) {
                        found.push(cycle);
                    }
                }
            }
        }
    }
    found
}

fn file_name(m: &Module) -> String {
    if m.is_empty() {
        "lib.rs".into()
    } else {
        m.join("/")
    }
}

#[test]
fn no_import_cycle_between_source_files_is_longer_than_a_pair() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let long: Vec<String> = long_cycles(&dependency_graph(&src))
        .iter()
        .map(|c| {
            let names: Vec<String> = c.iter().chain(c.first()).map(file_name).collect();
            format!("{} files: {}", c.len(), names.join(" → "))
        })
        .collect();
    assert!(long.is_empty(), "import cycles longer than a pair:\n{}", long.join("\n"));
}

/// The kinematics' files, in the order of their layers: each imports only files before it (its
/// `mod.rs`, which names the parts and re-exports them, is above them all). The robot model
/// (geometry, no error path), what can be wrong at a sample, the error, the checks of the
/// model's parameters, then the planning pipeline from the workspace and the task up to the
/// options and the pick-and-place pipeline that reads them.
const KINEMATICS_LAYERS: [&str; 17] = [
    "robot",
    "fk",
    "ik",
    "singularity",
    "safety",
    "phase",
    "sample_issue",
    "error",
    "checks",
    "workspace",
    "carry",
    "task",
    "path",
    "decimate",
    "export",
    "options",
    "pick_place",
];

#[test]
fn the_kinematics_files_form_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let graph = dependency_graph(&src);
    let layer = |m: &Module| -> Option<usize> {
        match m.as_slice() {
            [top, part] if top == "kinematics" => KINEMATICS_LAYERS.iter().position(|l| l == part),
            _ => None,
        }
    };
    let files: BTreeSet<&Module> = graph.keys().filter(|m| m.len() == 2 && m[0] == "kinematics").collect();
    let listed: BTreeSet<&str> = files.iter().map(|m| m[1].as_str()).collect();
    assert_eq!(listed, KINEMATICS_LAYERS.into_iter().collect(), "a new kinematics file needs its place in KINEMATICS_LAYERS");
    let upward: Vec<String> = files
        .iter()
        .flat_map(|m| {
            let at = layer(m).expect("listed");
            graph[*m].iter().filter(move |d| layer(d).is_some_and(|l| l >= at)).map(move |d| format!("{} → {}", file_name(m), file_name(d)))
        })
        .collect();
    assert!(upward.is_empty(), "kinematics files importing a file of their own layer or above:\n{}", upward.join("\n"));
}

#[test]
fn the_reader_finds_the_dependencies_it_is_meant_to() {
    // The checker itself: a `crate::` path, a `super::` path, a group and a parent's re-export.
    let code =
        code_of("use crate::{a::X, b};\nuse super::c::Y; // crate::ignored\npub use child::Z;\n#[cfg(test)]\nmod tests { use crate::d; }");
    assert_eq!(paths_after(&code, "crate::"), vec![vec!["a".to_owned(), "X".into()], vec!["b".into()]]);
    assert_eq!(paths_after(&code, "super::"), vec![vec!["c".to_owned(), "Y".into()]]);
    assert!(paths_after(&code, "use ").contains(&vec!["child".to_owned(), "Z".into()]));
    // A three-file cycle is found; a pair, and a star of pairs around a parent, are not.
    let m = |s: &str| vec![s.to_owned()];
    let graph: BTreeMap<Module, BTreeSet<Module>> = [
        (m("a"), [m("b")].into()),
        (m("b"), [m("c")].into()),
        (m("c"), [m("a")].into()),
        (m("p"), [m("x"), m("y")].into()),
        (m("x"), [m("p")].into()),
        (m("y"), [m("p")].into()),
    ]
    .into();
    let cycles = long_cycles(&graph);
    assert_eq!(cycles.len(), 1, "{cycles:?}");
    assert_eq!(cycles[0].len(), 3);
    assert!(cycles[0].iter().all(|f| ["a", "b", "c"].contains(&f[0].as_str())));
}
