//! The shape of the source tree: no two modules import each other (directly or through
//! others), and the release build is portable.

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
        if name == "lib" || name == "main" {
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

#[test]
fn the_explorer_s_state_does_not_name_its_ui() {
    // The state and what it is made of: the app and its parts, what it remembers, the
    // worker and the events, the overlays' state and the keys.
    let state = [
        "explorer::app",
        "explorer::event",
        "explorer::history",
        "explorer::keymap",
        "explorer::knobs",
        "explorer::overlays",
        "explorer::view",
        "explorer::worker",
    ];
    let mods = modules();
    let mut named = Vec::new();
    for (m, code) in &mods {
        if !state
            .iter()
            .any(|s| m == s || m.starts_with(&format!("{s}::")))
        {
            continue;
        }
        for t in imports(m, code, &mods) {
            if t == "explorer::ui" || t.starts_with("explorer::ui::") {
                named.push(format!("{m} → {t}"));
            }
        }
    }
    assert!(
        named.is_empty(),
        "state modules naming the UI:\n{}",
        named.join("\n")
    );
}
