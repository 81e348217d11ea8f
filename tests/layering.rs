//! The module layers of ARCHITECTURE.md: config → physics → `batch` → `kernels` →
//! `gpu` → `backend` → `dynamics` → `sweep`. A module may name (by `use crate::…` or a
//! `crate::…` path in code) only layers below its own; doc comments may link anywhere.
//! Issue 14 asked for this order (the kernels used to import the backend's query types
//! and the GPU's error type, and re-exported the backend's packing).

use std::fs;
use std::path::Path;

/// The layers from the bottom, each with the source modules (files or folders under
/// src/) it holds.
const LAYERS: [(&str, &[&str]); 5] = [
    ("kernels", &["kernels"]),
    ("gpu", &["gpu"]),
    ("backend", &["backend"]),
    ("dynamics", &["dynamics"]),
    ("sweep", &["sweep"]),
];

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code lines of `path` (comment lines and trailing comments dropped).
fn code_lines(path: &Path) -> Vec<(usize, String)> {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .enumerate()
        .filter_map(|(i, l)| {
            let code = l.split("//").next().unwrap_or("").trim();
            (!code.is_empty()).then(|| (i + 1, code.to_string()))
        })
        .collect()
}

#[test]
fn no_layer_names_a_layer_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut breaches = Vec::new();
    for (k, (layer, modules)) in LAYERS.iter().enumerate() {
        let above: Vec<&str> = LAYERS[k + 1..].iter().map(|(name, _)| *name).collect();
        for m in *modules {
            let mut files = Vec::new();
            let dir = src.join(m);
            if dir.is_dir() {
                sources(&dir, &mut files);
            }
            let file = src.join(format!("{m}.rs"));
            if file.is_file() {
                files.push(file);
            }
            assert!(!files.is_empty(), "layer {layer}: no sources for {m}");
            for f in &files {
                for (n, line) in code_lines(f) {
                    for a in &above {
                        if line.contains(&format!("crate::{a}::")) || line.contains(&format!("crate::{a}{{")) {
                            breaches.push(format!("{}:{n} ({layer} names {a}): {line}", f.display()));
                        }
                    }
                }
            }
        }
    }
    assert!(breaches.is_empty(), "layering breaches:\n{}", breaches.join("\n"));
}
