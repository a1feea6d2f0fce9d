//! The shape of the source tree: the layers ([`LAYERS`]: a module imports only from the
//! layers below its own), the explorer's state apart from its view, no two modules that
//! import each other (directly or through others), and a portable release build.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every module of `src/` by its path (`explorer::app`), with its source outside comments
/// and test modules.
fn modules() -> BTreeMap<String, String> {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    let mut mods = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap().with_extension("");
        let mut parts: Vec<String> = rel.iter().map(|c| c.to_string_lossy().into()).collect();
        if parts.last().is_some_and(|l| l == "mod") {
            parts.pop();
        }
        let name = parts.join("::");
        // A test module in a file of its own (`#[cfg(test)] mod tests;`) is no layer's code.
        if name == "lib" || name == "main" || name.ends_with("::tests") {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let text = text.split("#[cfg(test)]").next().unwrap_or("");
        let code: String = text
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        mods.insert(name, code);
    }
    mods
}

/// The modules `code` (of module `me`) names through `crate::` and `super::` paths.
fn imports(me: &str, code: &str, mods: &BTreeMap<String, String>) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let bytes = code.as_bytes();
    for start in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(i) = code[from..].find(start) {
            let at = from + i;
            from = at + start.len();
            if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_') {
                continue;
            }
            let path: String = code[at..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            let mut parts: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
            let mut base: Vec<&str> = if parts[0] == "crate" {
                parts.remove(0);
                Vec::new()
            } else {
                let mut b: Vec<&str> = me.split("::").collect();
                while parts.first() == Some(&"super") {
                    parts.remove(0);
                    b.pop();
                }
                b
            };
            base.extend(parts);
            for k in (1..=base.len()).rev() {
                let mut m = base[..k].join("::");
                if let Some(code) = mods.get(&m) {
                    // An item a folder's mod.rs re-exports (`pub use params::Params;`)
                    // comes from that submodule.
                    // A `pub use crate::a::b::item;` comes from `a::b`.
                    if let Some(sub) = base.get(k).and_then(|item| reexported_from(code, item)) {
                        m = match sub.strip_prefix("crate::") {
                            Some(absolute) => absolute.to_string(),
                            None => format!("{m}::{sub}"),
                        };
                    }
                    if m != me {
                        out.insert(m);
                    }
                    break;
                }
            }
        }
    }
    out
}

/// The submodule a `pub use sub::…::item;` (or `pub use sub::{…, item, …};`) of `code`
/// takes `item` from; for `pub use crate::a::b::item;` the module `crate::a::b`.
fn reexported_from(code: &str, item: &str) -> Option<String> {
    code.split(';').find_map(|stmt| {
        let rest = stmt.trim().strip_prefix("pub use ")?;
        if let Some(absolute) = rest.strip_prefix("crate::") {
            let (module, last) = absolute.rsplit_once("::")?;
            return (last.trim() == item).then(|| format!("crate::{module}"));
        }
        let (sub, names) = rest.split_once("::")?;
        let named = names
            .trim_matches(|c| c == '{' || c == '}')
            .split([',', ':', '{', '}'])
            .any(|n| n.trim() == item);
        named.then(|| sub.trim().to_string())
    })
}

fn related(a: &str, b: &str) -> bool {
    a.starts_with(&format!("{b}::")) || b.starts_with(&format!("{a}::"))
}

/// The layers of `src/`, lowest first: a module imports only from its own top-level module
/// and from the layers below it (two modules of one layer not from each other). The table is
/// docs/src/contributing.md's.
const LAYERS: &[&[&str]] = &[
    &["numerics"],
    &["model"],
    &["presets"],
    &["sim"],
    &["artifacts"],
    &["plot"],
    &["study"],
    &["stats", "analysis"],
    &["report"],
    &["lesson"],
    &["explorer"],
    &["cli"],
];

/// The explorer's state: what `update` changes, tested without a terminal. None of it may
/// name the view (`explorer::ui`, `explorer::picture`): the view reads the state, never the
/// other way round.
const EXPLORER_STATE: &[&str] = &[
    "explorer::app",
    "explorer::event",
    "explorer::history",
    "explorer::keymap",
    "explorer::knobs",
    "explorer::overlays",
    "explorer::scale",
    "explorer::worker",
];

/// The explorer's view, which its state must not name.
const EXPLORER_VIEW: &[&str] = &["explorer::ui", "explorer::picture"];

/// The layer of a module path: its top-level module's row of [`LAYERS`].
fn layer(module: &str) -> Option<usize> {
    let top = module.split("::").next()?;
    LAYERS.iter().position(|row| row.contains(&top))
}

/// `module` is `of` or one of its submodules.
fn within(module: &str, of: &str) -> bool {
    module == of || module.starts_with(&format!("{of}::"))
}

/// Every import of `mods` that breaks the layers or names the explorer's view from its
/// state, as "from → to (why)".
fn violations(mods: &BTreeMap<String, String>) -> Vec<String> {
    let mut out = Vec::new();
    for (m, code) in mods {
        let Some(from) = layer(m) else {
            out.push(format!("{m}: in no layer of LAYERS"));
            continue;
        };
        let top = m.split("::").next().unwrap_or_default();
        for t in imports(m, code, mods) {
            let t_top = t.split("::").next().unwrap_or_default();
            if t_top == top {
                let state = EXPLORER_STATE.iter().any(|s| within(m, s));
                if state && EXPLORER_VIEW.iter().any(|v| within(&t, v)) {
                    out.push(format!("{m} → {t} (the explorer's state names its view)"));
                }
                continue;
            }
            match layer(&t) {
                Some(to) if to < from => {}
                Some(to) if to == from => out.push(format!("{m} → {t} (one layer)")),
                _ => out.push(format!("{m} → {t} (points up)")),
            }
        }
    }
    out
}

#[test]
fn imports_follow_the_layers() {
    let mods = modules();
    let tops: BTreeSet<&str> = mods.keys().filter_map(|m| m.split("::").next()).collect();
    let table: BTreeSet<&str> = LAYERS.iter().flat_map(|r| r.iter().copied()).collect();
    let bad = violations(&mods);
    assert!(
        bad.is_empty(),
        "imports against the layers:\n{}",
        bad.join("\n")
    );
    assert_eq!(
        tops, table,
        "the top-level modules of src/ and LAYERS differ"
    );
}

/// The check itself finds what it is for: an import that points up, one within a layer,
/// and the explorer's state naming its view.
#[test]
fn the_layer_check_finds_each_kind_of_violation() {
    let mods: BTreeMap<String, String> = [
        ("model", "use crate::sim::Simulation;"),
        ("sim", "use crate::model::Params;"),
        ("stats", "use crate::analysis::x;"),
        ("analysis", ""),
        ("explorer", ""),
        ("explorer::app", "use super::ui::draw;"),
        ("explorer::ui", "use super::app::App;"),
    ]
    .into_iter()
    .map(|(m, c)| (m.to_string(), c.to_string()))
    .collect();
    assert_eq!(
        violations(&mods),
        [
            "explorer::app → explorer::ui (the explorer's state names its view)",
            "model → sim (points up)",
            "stats → analysis (one layer)",
        ]
    );
}

#[test]
fn no_two_modules_import_each_other() {
    let mods = modules();
    let edges: BTreeMap<String, BTreeSet<String>> = mods
        .iter()
        .map(|(m, code)| {
            // A module and its own submodules share one file tree: not a cycle.
            let to = imports(m, code, &mods)
                .into_iter()
                .filter(|t| !related(m, t))
                .collect();
            (m.clone(), to)
        })
        .collect();
    // From every module, is there a path back to it?
    let mut cycles = Vec::new();
    for start in edges.keys() {
        let mut stack = vec![(start.clone(), vec![start.clone()])];
        let mut seen = BTreeSet::new();
        while let Some((node, path)) = stack.pop() {
            for next in &edges[&node] {
                if next == start {
                    cycles.push(path.join(" → ") + " → " + start);
                } else if seen.insert(next.clone()) {
                    let mut p = path.clone();
                    p.push(next.clone());
                    stack.push((next.clone(), p));
                }
            }
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_release_build_runs_on_any_x86_64() {
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join(".cargo/config.toml");
    let text = std::fs::read_to_string(config).unwrap_or_default();
    assert!(
        !text.contains("target-cpu"),
        ".cargo/config.toml picks a CPU: a binary built so may not start on an older one"
    );
}
