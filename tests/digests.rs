//! Every shipped world's recorded outputs are pinned by SHA-256: `trace.csv` (and each further
//! robot's `trace_<id>.csv`), `crowd.csv`, and the metrics of `summary.json`. A refactor must
//! leave them byte-identical; a change that alters them on purpose re-accepts them in one commit
//! that says why, with `PROXEMIC_ACCEPT_DIGESTS=1 cargo test --test digests`.

use proxemic::record::{RunOptions, run_headless};
use proxemic::world::World;
use rayon::prelude::*;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

const DIGESTS: &str = "tests/digests.txt";

fn hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// `(world/file, digest)` of every recorded output of one world's headless run.
fn digests_of(world_path: &Path) -> Vec<(String, String)> {
    let stem = world_path
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let dir = tempfile::tempdir().unwrap();
    let world = World::load(world_path).unwrap_or_else(|e| panic!("{e}"));
    let report = run_headless(world, dir.path(), RunOptions::default()).unwrap();
    let mut out = Vec::new();
    let mut files: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    for file in files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        out.push((
            format!("{stem}/{name}"),
            hex(&std::fs::read(&file).unwrap()),
        ));
    }
    let s = &report.summary;
    let robots: Vec<_> = s.robots.iter().map(|r| (&r.id, &r.metrics)).collect();
    let metrics = serde_json::to_string(&(&s.metrics, robots)).unwrap();
    out.push((format!("{stem}/summary.metrics"), hex(metrics.as_bytes())));
    out
}

#[test]
fn every_shipped_worlds_recordings_keep_their_digests() {
    let mut worlds: Vec<_> = std::fs::read_dir("worlds")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    worlds.sort();
    assert!(worlds.len() >= 15, "shipped worlds went missing");
    let actual: BTreeMap<String, String> =
        worlds.par_iter().flat_map_iter(|w| digests_of(w)).collect();
    let text: String = actual.iter().map(|(k, v)| format!("{v}  {k}\n")).collect();
    if std::env::var_os("PROXEMIC_ACCEPT_DIGESTS").is_some() {
        std::fs::write(DIGESTS, &text).unwrap();
        return;
    }
    let expected: BTreeMap<String, String> = std::fs::read_to_string(DIGESTS)
        .expect("tests/digests.txt (accept with PROXEMIC_ACCEPT_DIGESTS=1)")
        .lines()
        .map(|l| {
            let (v, k) = l.split_once("  ").expect("`digest  world/file` lines");
            (k.to_string(), v.to_string())
        })
        .collect();
    let changed: Vec<String> = expected
        .keys()
        .chain(actual.keys())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .filter(|k| expected.get(*k) != actual.get(*k))
        .map(|k| format!("  {k}: {:?} -> {:?}", expected.get(k), actual.get(k)))
        .collect();
    assert!(
        changed.is_empty(),
        "recorded outputs changed:\n{}",
        changed.join("\n")
    );
}
