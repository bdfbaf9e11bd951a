//! A one-node Slurm runs a two-shard suite through `sbatch --array`, and the merged folder is
//! byte-identical to an unsharded run (`scripts/slurm_one_node.sh`). Ignored by default: it
//! needs Debian's `slurm-wlm` (slurmctld, slurmd, munge) and root; run it with
//! `cargo test --test slurm -- --ignored`.

#[test]
#[ignore = "needs slurm-wlm and root: cargo test --test slurm -- --ignored"]
fn a_two_shard_suite_runs_through_a_slurm_job_array() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = std::process::Command::new(root.join("scripts/slurm_one_node.sh"))
        .arg(env!("CARGO_BIN_EXE_proxemic"))
        .arg(root.join("tests/suites/tiny"))
        .output()
        .expect("bash runs the script");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("Submitted batch job"), "{stdout}");
    assert!(
        stdout.contains("byte-identical to an unsharded run"),
        "{stdout}"
    );
}
