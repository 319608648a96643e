//! The harness's layout by role holds: its top-level modules (`host-harness/src/*.rs`
//! and folders) form no import circle, nor do the modules inside a folder, so that each
//! part can be read with only the parts below it. The references counted are the
//! `crate::NAME` paths (and `super::NAME` inside a folder) outside comments; a circle is
//! reported with its members.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../host-harness/src")
}

/// The text of `p` without `//` comments (line and doc comments; the harness has no
/// `//` inside string literals that names a module path) and without its unit tests
/// (from a `#[cfg(test)]` line followed by `mod`: a test may use any part).
fn code(p: &Path) -> String {
    let text = std::fs::read_to_string(p).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let end = (0..lines.len())
        .find(|&i| {
            lines[i].trim() == "#[cfg(test)]"
                && lines
                    .get(i + 1)
                    .is_some_and(|l| l.trim_start().starts_with("mod "))
        })
        .unwrap_or(lines.len());
    lines[..end]
        .iter()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `.rs` file under `dir`.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    out
}

/// The identifiers following `prefix` in `text` (`crate::runner::x` → `runner`).
fn names_after(text: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find(prefix) {
        rest = &rest[i + prefix.len()..];
        let n: String = rest
            .chars()
            .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')
            .collect();
        if !n.is_empty() {
            out.insert(n);
        }
    }
    out
}

/// The strongly connected components with more than one member (Tarjan).
fn circles(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct T<'a> {
        g: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let i = t.index.len();
        t.index.insert(v, i);
        t.low.insert(v, i);
        t.stack.push(v);
        t.on.insert(v);
        for w in t.g[v].iter().filter(|w| t.g.contains_key(*w)) {
            let w = w.as_str();
            if !t.index.contains_key(w) {
                visit(t, w);
                let l = t.low[v].min(t.low[w]);
                t.low.insert(v, l);
            } else if t.on.contains(w) {
                let l = t.low[v].min(t.index[w]);
                t.low.insert(v, l);
            }
        }
        if t.low[v] == t.index[v] {
            let mut c = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                c.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if c.len() > 1 {
                c.sort();
                t.out.push(c);
            }
        }
    }
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

#[test]
fn the_harness_modules_form_no_import_circle() {
    let root = src();
    // Top level: each file or folder is a module; main.rs and lib.rs only dispatch.
    let mut top: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    // Inside each folder: its files.
    let mut inner: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for f in files(&root) {
        let rel = f.strip_prefix(&root).unwrap();
        let parts: Vec<String> = rel
            .iter()
            .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
            .collect();
        if parts.len() == 1 && (parts[0] == "main" || parts[0] == "lib") {
            continue;
        }
        let text = code(&f);
        let module = parts[0].clone();
        let refs = names_after(&text, "crate::");
        top.entry(module.clone())
            .or_default()
            .extend(refs.iter().filter(|r| **r != module).cloned());
        if parts.len() == 2 && parts[1] != "mod" {
            let mut within = names_after(&text, "super::");
            within.extend(
                names_after(&text, &format!("crate::{module}::"))
                    .into_iter()
                    .filter(|n| *n != parts[1]),
            );
            within.remove(&parts[1]);
            inner
                .entry(module)
                .or_default()
                .insert(parts[1].clone(), within);
        }
    }
    assert!(
        top.len() > 20,
        "{} modules: not the harness's source",
        top.len()
    );
    let c = circles(&top);
    assert!(
        c.is_empty(),
        "import circles among host-harness/src's modules: {c:?}"
    );
    for (folder, g) in &inner {
        let c = circles(g);
        assert!(
            c.is_empty(),
            "import circles inside host-harness/src/{folder}/: {c:?}"
        );
    }
}

/// The check finds a circle when there is one.
#[test]
fn a_circle_is_found() {
    let g: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a", "d"]),
        ("d", vec![]),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(circles(&g), vec![vec!["a", "b", "c"]]);
}
