//! The sweep on the single-node cluster of `tests/slurm_cluster.rs`:
//! `deploy/slurm/submit-sweep.sh` against the same sweep run locally.

use super::{Cluster, output, read, stdout};
use crate::common::{bin_path, root};
use std::path::Path;
use std::process::Command;

/// The sweep of [`SWEEP`], 2 points x 3 shards, submitted by
/// `submit-sweep.sh`: the summary job's files are those of the same sweep
/// run here; re-submitted, every shard and merge finds its point complete
/// and the files stay as they were.
const SWEEP: [&str; 4] = ["--vary", "lure.target_separation=8,12", "--races", "30"];

/// `submit-sweep.sh OUT 3 SWEEP...`: every job id it printed, the summary last.
fn submit_sweep(cluster: &mut Cluster, out: &Path) -> Vec<String> {
    let said = stdout(
        cluster
            .slurm("bash")
            .arg(root().join("deploy/slurm/submit-sweep.sh"))
            .arg(out)
            .arg("3")
            .args(SWEEP),
    );
    assert!(said.contains("points 2"), "{said}");
    let ids: Vec<String> = ["shards ", "merges ", "summary "]
        .iter()
        .flat_map(|key| {
            said.lines()
                .find_map(|l| l.strip_prefix(key))
                .unwrap_or_else(|| panic!("no `{key}` in {said}"))
                .split_whitespace()
                .map(str::to_string)
                .collect::<Vec<_>>()
        })
        .collect();
    cluster.jobs.extend(ids.iter().cloned());
    ids
}

pub(super) fn sweep_on_the_cluster(cluster: &mut Cluster, s: &Path) {
    let out = s.join("sweep");
    let ids = submit_sweep(cluster, &out);
    let local = s.join("sweep-local");
    let o = output(
        Command::new(bin_path())
            .arg("sweep")
            .args(SWEEP)
            .arg("--out")
            .arg(&local),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // 6 shard tasks in one array, 2 merges in one array, the summary.
    let tasks = [6, 2, 1];
    for (id, n) in ids.iter().zip(tasks) {
        for (task, state, exit) in cluster.finished(id, n) {
            assert_eq!(
                (state.as_str(), exit.as_str()),
                ("COMPLETED", "0:0"),
                "job {id} task {task}\n{}",
                cluster.logs()
            );
        }
    }
    for f in ["sweep.csv", "sweep.md"] {
        assert!(
            read(&out.join(f)) == read(&local.join(f)),
            "{f}: the cluster's differs from the local sweep's"
        );
    }
    for point in ["000_lure.target_separation=8", "001_lure.target_separation=12"] {
        for f in ["results.csv", "sections.csv", "events.csv"] {
            let p = format!("points/{point}/{f}");
            assert!(read(&out.join(&p)) == read(&local.join(&p)), "{p}");
        }
    }
    // Re-submitted: nothing runs again.
    let before = std::fs::metadata(out.join("points/000_lure.target_separation=8/results.csv"))
        .unwrap()
        .modified()
        .unwrap();
    let again = submit_sweep(cluster, &out);
    for (id, n) in again.iter().zip(tasks) {
        for (task, state, _) in cluster.finished(id, n) {
            assert_eq!(state, "COMPLETED", "job {id} task {task}\n{}", cluster.logs());
        }
    }
    let log = String::from_utf8(read(&out.join("logs/merge-0-1.out"))).unwrap();
    assert!(log.contains("complete already, reused"), "{log}");
    let after = std::fs::metadata(out.join("points/000_lure.target_separation=8/results.csv"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(before, after, "a complete point was run again");
    assert!(read(&out.join("sweep.csv")) == read(&local.join("sweep.csv")));
}
