//! The module layers of ARCHITECTURE.md, checked on every source file under src/
//! (issue 25; issue 14 asked for the first five layers).
//!
//! 1. Every top-level module of the library (a file or folder under src/) and the
//!    binary's `cli` belongs to exactly one layer of [`LAYERS`]; a module may name (by a
//!    `use` statement or a path in code) only modules of its own layer or below. Doc
//!    comments and comments may link anywhere.
//! 2. No two files import each other, directly or through other files (the file import
//!    graph has no cycle), inside a layer as across layers. A module naming one of its
//!    own sub-modules (`mod x; use x::…`, a parent owning its children) is not an edge;
//!    a child naming its parent (`super::…`) is.
//! 3. No file under src/ is longer than [`MAX_LINES`] lines (STYLE: small modules).
//!
//! The import graph is read from the code lines: `use` statements (with their `{…}`
//! groups, over several lines), `crate::a::b` and `super::a` paths in code, and, in
//! the binary, `gearsweep::a` paths. A path names the deepest source file it reaches.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The layers from the bottom, each with the top-level modules it holds. A module may
/// name the modules of its own layer and of the layers before it.
const LAYERS: &[(&str, &[&str])] = &[
    // leaves: know nothing of the crate
    ("leaf", &["plot", "run_up"]),
    ("config", &["config"]),
    ("physics", &["gear", "shaft", "bearing", "samples"]),
    // the crate-wide error wraps the errors of config and physics
    ("error", &["error"]),
    // the file formats: REXS model import/export into a validated config
    ("interop", &["interop"]),
    ("batch", &["batch"]),
    ("kernels", &["kernels"]),
    ("gpu", &["gpu"]),
    ("backend", &["backend"]),
    ("dynamics", &["dynamics"]),
    // the result directory of every tool: lock, atomic manifest, resume check, JSON-lines logs
    ("result_dir", &["result_dir"]),
    // the generic search core and the result-directory vocabulary: knows no gears
    ("search", &["search"]),
    ("sweep", &["sweep"]),
    // the HTML page builder shared by the tools' reports
    ("page", &["page"]),
    ("tools", &["calibrate", "optimize"]),
    // `gearsweep report`: one page of any result directory
    ("report", &["report"]),
    ("cli", &["cli"]),
];

/// Layers hidden behind the one above them: only the listed layers may name them
/// (the backend is the one door to the GPU and its kernels; issue 25: the sweep named
/// `gpu::hardware_available` and the kernels' fault hooks).
/// `gearsweep bench` (cli) times the GPU executor itself, below the backend.
const SEALED: &[(&str, &[&str])] = &[
    ("kernels", &["kernels", "gpu", "backend"]),
    ("gpu", &["gpu", "backend", "cli"]),
];

/// Upward imports still open, each (file, layer named, reason): the test fails on any
/// other, and on one of these that is gone (so that the list only shrinks).
const OPEN_BREACHES: &[(&str, &str, &str)] = &[];

/// Import cycles between files that are accepted, each with its reason. Empty: every
/// cycle is a defect.
const ALLOWED_CYCLES: &[(&str, &str, &str)] = &[];

/// The longest source file (lines) STYLE allows.
const MAX_LINES: usize = 600;

/// Files over [`MAX_LINES`] still to split (issue 25, open), with the length they may
/// not exceed: the test fails on any other long file, on one of these growing, and on
/// one that is short now (so that the list only shrinks).
const STILL_LONG: &[(&str, usize)] = &[];

/// The longest function (lines, signature to closing brace) STYLE allows.
const MAX_FUNCTION_LINES: usize = 150;

/// Functions over [`MAX_FUNCTION_LINES`] that stay long, each (file, function, reason).
const LONG_FUNCTIONS: &[(&str, &str, &str)] = &[(
    "src/kernels/reynolds.rs",
    "reynolds_workgroup",
    "the CPU twin of shaders/reynolds.wgsl's entry point, statement for statement (the kernels' rule): split only together with the kernel",
)];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of `text` with comments and string literals removed (line comments, block
/// comments, "…" strings; raw strings are rare in this crate and are read as code).
fn strip(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if b[i] == '\n' {
                        out.push('\n');
                    }
                    i += 1;
                }
            }
        } else if c == '"' {
            out.push_str("\"\"");
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                if i < b.len() && b[i] == '\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
        } else if c == '\'' && next.is_some() && b.get(i + 2) == Some(&'\'') {
            // a char literal such as '"'
            out.push_str("' '");
            i += 3;
        } else if c == '\'' && next == Some('\\') {
            // an escaped char literal such as '\n' or '\''
            out.push_str("' '");
            i += 2;
            while i < b.len() && b[i] != '\'' {
                i += 1;
            }
            i += 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Expands a `use` tree (`a::{b, c::{d, e}}`) into its paths.
fn expand(tree: &str) -> Vec<String> {
    // `x as y`: the alias is dropped
    let mut tree = tree.replace(['\n', '\t'], " ");
    while let Some(k) = tree.find(" as ") {
        let tail = &tree[k + 4..];
        let alias = tail.trim_start().chars().take_while(|&c| is_ident(c)).count();
        let skip = tail.len() - tail.trim_start().len() + alias;
        tree = format!("{}{}", &tree[..k], &tree[k + 4 + skip..]);
    }
    let tree: String = tree.chars().filter(|c| !c.is_whitespace()).collect();
    let Some(open) = tree.find('{') else {
        return vec![tree];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (k, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.is_empty())
        .flat_map(|p| expand(p).into_iter().map(move |q| format!("{prefix}{q}")))
        .collect()
}

/// The paths (as segment lists, `crate`/`super`/`self`/`gearsweep` first) that the code
/// `code` names, with the line of each.
fn paths(code: &str) -> Vec<(usize, Vec<String>)> {
    let line_of = |at: usize| code[..at].matches('\n').count() + 1;
    let mut out = Vec::new();
    // `use` statements, over several lines
    let mut k = 0;
    while let Some(p) = code[k..].find("use ") {
        let at = k + p;
        k = at + 4;
        let before = code[..at].chars().next_back();
        if before.is_some_and(is_ident) {
            continue;
        }
        let Some(end) = code[at..].find(';') else { break };
        let tree = code[at + 4..at + end].trim();
        for path in expand(tree) {
            let path = path.split(" as ").next().unwrap().to_string();
            let segs: Vec<String> = path.split("::").map(|s| s.trim().to_string()).collect();
            out.push((line_of(at), segs));
        }
    }
    // paths in code
    for root in ["crate::", "super::", "gearsweep::"] {
        let mut k = 0;
        while let Some(p) = code[k..].find(root) {
            let at = k + p;
            k = at + root.len();
            let before = code[..at].chars().next_back();
            if before.is_some_and(|c| is_ident(c) || c == ':') {
                continue;
            }
            let rest: String = code[at..].chars().take_while(|&c| is_ident(c) || c == ':').collect();
            let segs: Vec<String> = rest.split("::").filter(|s| !s.is_empty()).map(String::from).collect();
            out.push((line_of(at), segs));
        }
    }
    out
}

/// A source file as its module path (`["sweep", "runner"]`; `[]` for a crate root).
fn module_path(root: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(root).unwrap();
    let mut segs: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    let last = segs.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" && stem != "main" {
        segs.push(stem.to_string());
    }
    segs
}

struct Crate {
    /// module path → file
    files: BTreeMap<Vec<String>, PathBuf>,
}

impl Crate {
    /// The deepest file that the absolute module path `segs` reaches.
    fn resolve(&self, segs: &[String]) -> Option<Vec<String>> {
        (1..=segs.len())
            .rev()
            .map(|n| segs[..n].to_vec())
            .find(|p| self.files.contains_key(p))
    }
}

/// One import edge: from file to file, with where it was seen.
struct Edge {
    from: Vec<String>,
    to: Vec<String>,
    at: String,
}

/// The import edges between the files of the library and of the binary. The binary's
/// files (main.rs, cli/) are put under a module path starting with "cli".
fn edges() -> (Vec<Edge>, Vec<PathBuf>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    sources(&src, &mut all);
    all.sort();
    let bin = |f: &Path| f.starts_with(src.join("cli")) || f == src.join("main.rs");
    let mut lib = Crate { files: BTreeMap::new() };
    let mut binary = Crate { files: BTreeMap::new() };
    for f in &all {
        if bin(f) {
            binary.files.insert(module_path(&src, f), f.clone());
        } else {
            lib.files.insert(module_path(&src, f), f.clone());
        }
    }
    let mut out = Vec::new();
    for f in &all {
        let is_bin = bin(f);
        let own = module_path(&src, f);
        let mut here = own.clone();
        let code = strip(&fs::read_to_string(f).unwrap());
        for (line, segs) in paths(&code) {
            let Some(first) = segs.first() else { continue };
            let (krate, abs): (&Crate, Vec<String>) = match first.as_str() {
                "crate" => (if is_bin { &binary } else { &lib }, segs[1..].to_vec()),
                "gearsweep" => (&lib, segs[1..].to_vec()),
                "super" => {
                    // `super` of a module file is its parent module (a mod.rs file is
                    // its folder's module, so the same rule holds)
                    here.clone_from(&own);
                    let mut rest = &segs[..];
                    while rest.first().is_some_and(|s| s == "super") {
                        here.pop();
                        rest = &rest[1..];
                    }
                    let mut p = here.clone();
                    p.extend(rest.iter().cloned());
                    (if is_bin { &binary } else { &lib }, p)
                }
                "self" => {
                    let mut p = own.clone();
                    p.extend(segs[1..].iter().cloned());
                    (if is_bin { &binary } else { &lib }, p)
                }
                _ => {
                    // `use child::…` in a module naming its own sub-module: not an edge
                    continue;
                }
            };
            // the library's root re-exports `error::{Error, Result}`
            let abs = if abs.len() == 1 && (abs[0] == "Error" || abs[0] == "Result") && std::ptr::eq(krate, &lib) {
                vec!["error".to_string()]
            } else {
                abs
            };
            let Some(to) = krate.resolve(&abs) else { continue };
            let mut from = own.clone();
            let mut to = to;
            if is_bin {
                from.insert(0, "cli".into());
                if std::ptr::eq(krate, &binary) {
                    to.insert(0, "cli".into());
                }
            }
            // a parent naming its own sub-module (or itself) is no edge
            if to.starts_with(&from) {
                continue;
            }
            let rel = f.strip_prefix(src.parent().unwrap()).unwrap().display().to_string();
            out.push(Edge {
                from,
                to,
                at: format!("{rel}:{line}"),
            });
        }
    }
    (out, all)
}

fn layer_of(module: &[String]) -> Option<(usize, &'static str)> {
    let top = module.first().map(String::as_str).unwrap_or("");
    LAYERS
        .iter()
        .enumerate()
        .find(|(_, (_, ms))| ms.contains(&top))
        .map(|(k, (name, _))| (k, *name))
}

#[test]
fn every_module_is_in_one_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut missing = Vec::new();
    for e in fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        if name == "lib" || name == "main" {
            continue;
        }
        let n = LAYERS.iter().filter(|(_, ms)| ms.contains(&name.as_str())).count();
        if n != 1 {
            missing.push(format!("src/{name}: in {n} layers"));
        }
    }
    for (_, ms) in LAYERS {
        for m in *ms {
            assert!(
                src.join(m).is_dir() || src.join(format!("{m}.rs")).is_file(),
                "layer module {m} has no source"
            );
        }
    }
    assert!(
        missing.is_empty(),
        "modules not in exactly one layer:\n{}",
        missing.join("\n")
    );
}

#[test]
fn no_module_names_a_layer_above_it() {
    let (edges, _) = edges();
    let mut breaches = BTreeSet::new();
    let mut open_seen = BTreeSet::new();
    for e in &edges {
        let (Some((lf, nf)), Some((lt, nt))) = (layer_of(&e.from), layer_of(&e.to)) else {
            continue;
        };
        let file = e.at.rsplit_once(':').map_or(e.at.as_str(), |(f, _)| f);
        if lt > lf && OPEN_BREACHES.iter().any(|(f, l, _)| *f == file && *l == nt) {
            open_seen.insert((file.to_string(), nt));
            continue;
        }
        if lt > lf {
            breaches.insert(format!("{} ({nf} names {nt}: {})", e.at, e.to.join("::")));
        } else if let Some((_, who)) = SEALED.iter().find(|(s, _)| *s == nt) {
            if !who.contains(&nf) {
                breaches.insert(format!(
                    "{} ({nf} names {nt}, which only {} may name: {})",
                    e.at,
                    who.join("/"),
                    e.to.join("::")
                ));
            }
        }
    }
    let breaches: Vec<String> = breaches.into_iter().collect();
    assert!(
        breaches.is_empty(),
        "layering breaches ({}):\n{}",
        breaches.len(),
        breaches.join("\n")
    );
}

/// Tarjan's strongly connected components of the file graph: each component of more
/// than one file is a cycle.
fn cycles(nodes: &BTreeSet<Vec<String>>, adj: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<Vec<String>>> {
    struct T<'a> {
        adj: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<Vec<String>, usize>,
        low: BTreeMap<Vec<String>, usize>,
        stack: Vec<Vec<String>>,
        on: BTreeSet<Vec<String>>,
        out: Vec<Vec<Vec<String>>>,
    }
    fn visit(t: &mut T, v: &Vec<String>) {
        let n = t.index.len();
        t.index.insert(v.clone(), n);
        t.low.insert(v.clone(), n);
        t.stack.push(v.clone());
        t.on.insert(v.clone());
        let next: Vec<Vec<String>> = t.adj.get(v).map(|s| s.iter().cloned().collect()).unwrap_or_default();
        for w in &next {
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = t.stack.pop().unwrap();
                t.on.remove(&w);
                let done = &w == v;
                comp.push(w);
                if done {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        adj,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: vec![],
        on: BTreeSet::new(),
        out: vec![],
    };
    for v in nodes {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

#[test]
fn no_import_cycle_between_files() {
    let (edges, _) = edges();
    let allowed = |a: &[String], b: &[String]| {
        let (a, b) = (a.join("/"), b.join("/"));
        ALLOWED_CYCLES
            .iter()
            .any(|(x, y, _)| (*x == a && *y == b) || (*x == b && *y == a))
    };
    let mut nodes = BTreeSet::new();
    let mut adj: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for e in &edges {
        nodes.insert(e.from.clone());
        nodes.insert(e.to.clone());
        adj.entry(e.from.clone()).or_default().insert(e.to.clone());
    }
    // an allowed pair's edge back is dropped
    let pairs: Vec<(Vec<String>, Vec<String>)> = adj
        .iter()
        .flat_map(|(a, bs)| bs.iter().map(move |b| (a.clone(), b.clone())))
        .filter(|(a, b)| allowed(a, b) && a > b)
        .collect();
    for (a, b) in pairs {
        adj.get_mut(&a).unwrap().remove(&b);
    }
    let found = cycles(&nodes, &adj);
    let text: Vec<String> = found
        .iter()
        .map(|comp| {
            let names: Vec<String> = comp.iter().map(|m| m.join("/")).collect();
            let inner: BTreeSet<&str> = edges
                .iter()
                .filter(|e| comp.contains(&e.from) && comp.contains(&e.to))
                .map(|e| e.at.as_str())
                .collect();
            let inner: Vec<&str> = inner.into_iter().collect();
            format!("cycle {{{}}} at {}", names.join(", "), inner.join(", "))
        })
        .collect();
    assert!(text.is_empty(), "import cycles ({}):\n{}", text.len(), text.join("\n"));
}

#[test]
fn no_source_file_over_the_line_limit() {
    let (_, all) = edges();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut long: Vec<String> = Vec::new();
    for f in &all {
        let n = fs::read_to_string(f).unwrap().lines().count();
        let rel = f.strip_prefix(root).unwrap().display().to_string();
        match STILL_LONG.iter().find(|(p, _)| *p == rel) {
            Some((_, max)) if n > *max => long.push(format!("{rel}: {n} lines, more than its {max}")),
            Some(_) if n <= MAX_LINES => long.push(format!("{rel}: {n} lines now: drop it from STILL_LONG")),
            Some(_) => {}
            None if n > MAX_LINES => long.push(format!("{rel}: {n} lines")),
            None => {}
        }
    }
    assert!(long.is_empty(), "files over {MAX_LINES} lines:\n{}", long.join("\n"));
}

/// Every `fn` item of rustfmt-formatted `code` as (name, first line, lines from the
/// signature to the closing brace at the signature's indent); declarations without a
/// body (trait methods ending in `;`) are skipped.
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = code.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let indent = &l[..l.len() - t.len()];
        let mut rest = t;
        for q in [
            "pub(crate) ",
            "pub(super) ",
            "pub ",
            "const ",
            "async ",
            "unsafe ",
            "extern \"C\" ",
        ] {
            rest = rest.strip_prefix(q).unwrap_or(rest);
        }
        let Some(sig) = rest.strip_prefix("fn ") else { continue };
        let name: String = sig.chars().take_while(|c| is_ident(*c)).collect();
        // A one-line function (`fn f() -> u8 { 1 }`) is short.
        if name.is_empty() || (t.contains('{') && t.trim_end().ends_with('}')) {
            continue;
        }
        // The signature ends at the first line ending in `{` (a body) or `;` (a
        // declaration, as a trait's method over several lines).
        let end = (i..lines.len()).find(|&j| {
            let x = lines[j].trim_end();
            x.ends_with('{') || x.ends_with(';')
        });
        if end.is_none_or(|j| lines[j].trim_end().ends_with(';')) {
            continue;
        }
        let close = format!("{indent}}}");
        if let Some(j) = (i + 1..lines.len()).find(|&j| lines[j] == close) {
            out.push((name, i + 1, j - i + 1));
        }
    }
    out
}

#[test]
fn no_function_over_the_line_limit() {
    let (_, all) = edges();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut long: Vec<String> = Vec::new();
    let mut kept = BTreeSet::new();
    for f in &all {
        let rel = f.strip_prefix(root).unwrap().display().to_string();
        for (name, at, n) in functions(&fs::read_to_string(f).unwrap()) {
            if n <= MAX_FUNCTION_LINES {
                continue;
            }
            if LONG_FUNCTIONS.iter().any(|(p, fname, _)| *p == rel && *fname == name) {
                kept.insert((rel.clone(), name));
            } else {
                long.push(format!("{rel}:{at}: fn {name}: {n} lines"));
            }
        }
    }
    for (p, name, why) in LONG_FUNCTIONS {
        assert!(!why.is_empty());
        if !kept.contains(&(p.to_string(), name.to_string())) {
            long.push(format!(
                "{p}: fn {name} is short now (or gone): drop it from LONG_FUNCTIONS"
            ));
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines:\n{}",
        long.join("\n")
    );
}

/// The function reader measures a body to its closing brace and skips declarations.
#[test]
fn the_function_reader_measures_bodies() {
    let code = "trait T {\n    fn a(&self) -> u8;\n    fn c(\n        &self,\n    ) -> u8;\n}\n\npub fn b(\n    x: u8,\n) -> u8 {\n    x\n}\n";
    assert_eq!(functions(code), vec![("b".to_string(), 8, 5)]);
}

/// The reader sees what it must: a multi-line `use` group and a `super::` path.
#[test]
fn the_import_reader_reads_groups_and_super() {
    let code =
        strip("use crate::{\n    a::b,\n    c::{d, e as f},\n};\nlet s = \"crate::x::y\"; // crate::z\nsuper::g::h();");
    let ps: Vec<String> = paths(&code).into_iter().map(|(_, p)| p.join("::")).collect();
    assert!(ps.contains(&"crate::a::b".to_string()), "{ps:?}");
    assert!(ps.contains(&"crate::c::d".to_string()), "{ps:?}");
    assert!(ps.contains(&"crate::c::e".to_string()), "{ps:?}");
    assert!(ps.contains(&"super::g::h".to_string()), "{ps:?}");
    assert!(!ps.iter().any(|p| p.contains('x') || p.contains('z')), "{ps:?}");
}
