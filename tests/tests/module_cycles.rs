//! No import cycle between the modules of one crate.
//!
//! Every `crate::…`, `self::…` and `super::…` path in a crate's sources (in `use` trees and
//! written inline; `super::` inside an inline `mod` resolved from it) is an edge from the
//! file's module to the deepest module the path names. A cycle in that graph means a shared
//! type lives in the wrong module: the fix is a leaf module both sides import, never a
//! workaround in this test. The crate root (`lib.rs`, the facade) is not a node.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const CRATES: &[&str] = &[
    "avatar", "ik", "sim", "input", "render", "scenes", "eval", "app",
];

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(PathBuf::from)
        .expect("tests/ sits below the workspace root")
}

/// Module path (`a::b`) of a source file below `src/`; `None` for the crate root and binaries.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop()?;
    let stem = last.strip_suffix(".rs")?;
    if parts.first().map(String::as_str) == Some("bin") {
        return None;
    }
    if stem != "mod" {
        parts.push(stem.to_owned());
    }
    if parts.is_empty() || (parts.len() == 1 && (parts[0] == "lib" || parts[0] == "main")) {
        return None;
    }
    Some(parts.join("::"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The source with comments, string and char literals blanked out, so that a `crate::` in a
/// doc comment or a message is not read as a path.
fn code_only(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < bytes.len() {
        let rest = &text[i..];
        if rest.starts_with("//") {
            let end = rest.find('\n').map_or(text.len(), |n| i + n);
            i = end;
        } else if rest.starts_with("/*") {
            let end = rest.find("*/").map_or(text.len(), |n| i + n + 2);
            i = end;
        } else if rest.starts_with("r#\"") || rest.starts_with("r\"") {
            let hashes = rest[1..].chars().take_while(|&c| c == '#').count();
            let close = format!("\"{}", "#".repeat(hashes));
            let body = i + 2 + hashes;
            i = text[body..]
                .find(&close)
                .map_or(text.len(), |n| body + n + close.len());
            out.push_str("\"\"");
        } else if bytes[i] == b'"' {
            let mut j = i + 1;
            while j < bytes.len() && bytes[j] != b'"' {
                j += if bytes[j] == b'\\' { 2 } else { 1 };
            }
            i = j + 1;
            out.push_str("\"\"");
        } else if bytes[i] == b'\''
            && i + 2 < bytes.len()
            && (bytes[i + 2] == b'\'' || bytes[i + 1] == b'\\')
        {
            // A char literal ('a', '\n', '\''); lifetimes ('a) have no closing quote here.
            let mut j = i + 1;
            if bytes[j] == b'\\' {
                j += 2;
            } else {
                j += 1;
            }
            while j < bytes.len() && bytes[j] != b'\'' {
                j += 1;
            }
            i = j + 1;
            out.push_str("' '");
        } else {
            let ch = rest.chars().next().unwrap_or(' ');
            out.push(ch);
            i += ch.len_utf8();
        }
    }
    out
}

/// Inline `mod name { … }` blocks of a file: (start, end, name), so that `super::` inside an
/// inline test module resolves to the file's own module.
fn inline_modules(code: &str) -> Vec<(usize, usize, String)> {
    let mut found = Vec::new();
    let mut from = 0;
    while let Some(n) = code[from..].find("mod ") {
        let start = from + n;
        from = start + 4;
        if code[..start]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
        {
            continue;
        }
        let mut pos = from;
        let Some(name) = ident(code, &mut pos) else {
            continue;
        };
        skip_ws(code, &mut pos);
        if !code[pos..].starts_with('{') {
            continue;
        }
        let mut depth = 0usize;
        let mut end = code.len();
        for (i, c) in code[pos..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = pos + i;
                        break;
                    }
                }
                _ => {}
            }
        }
        found.push((start, end, name));
    }
    found
}

/// Every module path a `crate::`, `self::` or `super::` use tree or inline path names, as
/// absolute segment lists, seen from the file's module `here`.
fn crate_paths(code: &str, here: &[String]) -> Vec<Vec<String>> {
    let inline = inline_modules(code);
    let mut paths = Vec::new();
    let mut from = 0;
    loop {
        let next = ["crate::", "super::", "self::"]
            .iter()
            .filter_map(|k| code[from..].find(k).map(|n| (from + n, *k)))
            .min();
        let Some((start, keyword)) = next else { break };
        from = start + keyword.len();
        let before = code[..start].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$' || c == ':') {
            continue; // `pub(crate)`, `$crate::`, `super::super::` or a longer identifier
        }
        let mut base: Vec<String> = here.to_vec();
        base.extend(
            inline
                .iter()
                .filter(|(s, e, _)| *s < start && start < *e)
                .map(|(_, _, name)| name.clone()),
        );
        let mut pos = start;
        let mut raw = Vec::new();
        parse_tree(code, &mut pos, Vec::new(), &mut raw);
        for segments in raw {
            let mut path: Vec<String> = Vec::new();
            let mut leading = true;
            for (i, seg) in segments.iter().enumerate() {
                match seg.as_str() {
                    "crate" if i == 0 => path.clear(),
                    "self" if leading => {
                        if i == 0 {
                            path = base.clone();
                        }
                    }
                    "super" if leading => {
                        if i == 0 {
                            path = base.clone();
                        }
                        path.pop();
                    }
                    _ => {
                        leading = false;
                        path.push(seg.clone());
                    }
                }
            }
            paths.push(path);
        }
        from = pos.max(from);
    }
    paths
}

fn skip_ws(code: &str, pos: &mut usize) {
    while code[*pos..].starts_with(|c: char| c.is_whitespace()) {
        *pos += 1;
    }
}

fn ident(code: &str, pos: &mut usize) -> Option<String> {
    skip_ws(code, pos);
    let len = code[*pos..]
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(code.len() - *pos);
    if len == 0 {
        return None;
    }
    let word = code[*pos..*pos + len].to_owned();
    *pos += len;
    Some(word)
}

/// Parses one use tree (`a::b::{c, d::e}` or an inline path) after `prefix`.
fn parse_tree(code: &str, pos: &mut usize, prefix: Vec<String>, out: &mut Vec<Vec<String>>) {
    let mut path = prefix;
    loop {
        skip_ws(code, pos);
        if code[*pos..].starts_with('{') {
            *pos += 1;
            loop {
                skip_ws(code, pos);
                if code[*pos..].starts_with('}') {
                    *pos += 1;
                    return;
                }
                let before = *pos;
                parse_tree(code, pos, path.clone(), out);
                skip_ws(code, pos);
                if code[*pos..].starts_with(',') {
                    *pos += 1;
                } else if *pos == before {
                    return; // malformed; give up on this tree
                }
            }
        }
        match ident(code, pos) {
            Some(word) => path.push(word),
            None => {
                if code[*pos..].starts_with('*') {
                    *pos += 1;
                }
                out.push(path);
                return;
            }
        }
        skip_ws(code, pos);
        if code[*pos..].starts_with("::") {
            *pos += 2;
        } else {
            out.push(path);
            return;
        }
    }
}

/// The deepest known module a path names.
fn resolve(modules: &BTreeSet<String>, path: &[String]) -> Option<String> {
    (1..=path.len())
        .rev()
        .map(|n| path[..n].join("::"))
        .find(|m| modules.contains(m))
}

/// Strongly connected components with more than one module (Tarjan).
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct State<'a> {
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        next: usize,
        found: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a str) {
        s.index.insert(v, s.next);
        s.low.insert(v, s.next);
        s.next += 1;
        s.stack.push(v);
        s.on_stack.insert(v);
        if let Some(targets) = s.graph.get(v) {
            for w in targets {
                let w = w.as_str();
                if !s.index.contains_key(w) {
                    visit(s, w);
                    let low = s.low[w].min(s.low[v]);
                    s.low.insert(v, low);
                } else if s.on_stack.contains(w) {
                    let low = s.index[w].min(s.low[v]);
                    s.low.insert(v, low);
                }
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.to_owned());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.found.push(component);
            }
        }
    }
    let mut state = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        next: 0,
        found: Vec::new(),
    };
    for v in graph.keys() {
        if !state.index.contains_key(v.as_str()) {
            visit(&mut state, v);
        }
    }
    state.found
}

/// The module graph of one crate: module → modules it names through `crate::` paths.
fn module_graph(crate_dir: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let src = crate_dir.join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let sources: Vec<(String, String)> = files
        .iter()
        .filter_map(|f| {
            let module = module_of(&src, f)?;
            let text = std::fs::read_to_string(f).ok()?;
            Some((module, code_only(&text)))
        })
        .collect();
    let modules: BTreeSet<String> = sources.iter().map(|(m, _)| m.clone()).collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (module, code) in &sources {
        let edges = graph.entry(module.clone()).or_default();
        let here: Vec<String> = module.split("::").map(str::to_owned).collect();
        for path in crate_paths(code, &here) {
            if let Some(target) = resolve(&modules, &path)
                && &target != module
            {
                edges.insert(target);
            }
        }
    }
    graph
}

#[test]
fn no_crate_has_a_module_cycle() {
    let root = workspace_root();
    let mut report = Vec::new();
    for name in CRATES {
        let dir = root.join(name);
        if !dir.join("src").is_dir() {
            continue;
        }
        let graph = module_graph(&dir);
        for component in cycles(&graph) {
            let edges: Vec<String> = component
                .iter()
                .flat_map(|m| {
                    graph[m]
                        .iter()
                        .filter(|t| component.contains(t))
                        .map(move |t| format!("{m} -> {t}"))
                })
                .collect();
            report.push(format!("{name}: {}", edges.join(", ")));
        }
    }
    assert!(
        report.is_empty(),
        "module import cycles (move the shared item into a leaf module):\n{}",
        report.join("\n")
    );
}

#[test]
fn the_cycle_finder_sees_a_cycle() {
    let code = code_only(
        "use crate::{a::{B, c::D}, e}; // crate::zzz\n fn f() { crate::g::h(); let s = \"crate::q\"; }\n\
         use super::{x, super::y}; mod tests { use super::*; }",
    );
    let here = ["m".to_owned(), "n".to_owned()];
    let paths: Vec<String> = crate_paths(&code, &here)
        .iter()
        .map(|p| p.join("::"))
        .collect();
    assert_eq!(paths, ["a::B", "a::c::D", "e", "g::h", "m::x", "y", "m::n"]);
    let mut graph = BTreeMap::new();
    graph.insert("a".to_owned(), BTreeSet::from(["b".to_owned()]));
    graph.insert("b".to_owned(), BTreeSet::from(["c".to_owned()]));
    graph.insert("c".to_owned(), BTreeSet::from(["a".to_owned()]));
    graph.insert("d".to_owned(), BTreeSet::from(["a".to_owned()]));
    assert_eq!(cycles(&graph), vec![vec!["a", "b", "c"]]);
}
