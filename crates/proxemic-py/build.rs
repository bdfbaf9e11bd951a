//! Embeds every shipped world (`worlds/*.toml` at the repository root) and the files they
//! name (`worlds/walks/*`) in the extension, so the installed package carries them without
//! a second copy in git.

use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The files in `dir` whose extension passes `keep`, sorted.
fn files(dir: &Path, keep: impl Fn(&str) -> bool) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && keep(&p.extension().unwrap_or_default().to_string_lossy()))
        .collect();
    files.sort();
    files
}

/// `(name, include_str!(file))` for each file, one line each.
fn entries(out: &mut String, files: &[PathBuf], name: impl Fn(&Path) -> String) {
    for f in files {
        println!("cargo:rerun-if-changed={}", f.display());
        let abs = f.canonicalize().unwrap();
        writeln!(
            out,
            "    ({:?}, include_str!({:?})),",
            name(f),
            abs.display().to_string()
        )
        .unwrap();
    }
}

fn main() {
    let dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap()).join("../../worlds");
    let walks = dir.join("walks");
    println!("cargo:rerun-if-changed={}", dir.display());
    println!("cargo:rerun-if-changed={}", walks.display());
    let mut out = String::from(
        "/// The shipped worlds: `(name, text)`, sorted by name.\npub const SHIPPED: &[(&str, &str)] = &[\n",
    );
    entries(&mut out, &files(&dir, |x| x == "toml"), |f| {
        f.file_stem().unwrap().to_string_lossy().into_owned()
    });
    out.push_str(
        "];\n\n/// The files the shipped worlds' replays name: `(name relative to worlds/, text)`.\n\
         pub const WALKS: &[(&str, &str)] = &[\n",
    );
    entries(&mut out, &files(&walks, |_| true), |f| {
        format!("walks/{}", f.file_name().unwrap().to_string_lossy())
    });
    out.push_str("];\n");
    let dest = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("worlds.rs");
    std::fs::write(dest, out).unwrap();
}
