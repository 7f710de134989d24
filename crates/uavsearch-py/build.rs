//! The source hash of the compiled core: SHA-256 over the Rust sources of both
//! crates, their manifests and the workspace's Cargo.lock (the code that makes
//! a run's numbers). `uavsearch.provenance` adds the Python modules on the run
//! path and forms the code version that every stored run is keyed by.

use sha2::{Digest, Sha256};
use std::fs;
use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn main() {
    let here = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let core = here.join("../uavsearch-core");
    let root = here.join("../..");
    let mut list = Vec::new();
    for dir in [core.join("src"), here.join("src")] {
        println!("cargo:rerun-if-changed={}", dir.display());
        files(&dir, &mut list);
    }
    for f in [core.join("Cargo.toml"), here.join("Cargo.toml"), here.join("build.rs"), root.join("Cargo.toml"), root.join("Cargo.lock")] {
        println!("cargo:rerun-if-changed={}", f.display());
        if f.is_file() {
            list.push(f);
        }
    }
    // Names relative to the workspace root, sorted: the hash does not depend on where the tree lies.
    let base = root.canonicalize().unwrap_or(root.clone());
    let mut named: Vec<(String, PathBuf)> = list
        .into_iter()
        .map(|p| {
            let c = p.canonicalize().unwrap_or(p.clone());
            let name = c.strip_prefix(&base).map(|r| r.to_string_lossy().replace('\\', "/")).unwrap_or_else(|_| c.to_string_lossy().into_owned());
            (name, c)
        })
        .collect();
    named.sort();
    let mut h = Sha256::new();
    for (name, path) in &named {
        let body = fs::read(path).unwrap_or_default();
        h.update(name.as_bytes());
        h.update([0u8]);
        h.update((body.len() as u64).to_le_bytes());
        h.update(&body);
    }
    let digest: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    println!("cargo:rustc-env=UAVSEARCH_SOURCE_HASH={digest}");
}
