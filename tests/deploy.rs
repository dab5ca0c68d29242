//! `deploy/` without a scheduler: the Kubernetes manifests parse as the
//! Indexed Job and merge Job they claim to be (with one shard count, volume
//! and image between them), and their shell commands, run here for each
//! index with `/study` a scratch folder, write the shards and a merge equal
//! to one batch; the Slurm scripts refuse bad arguments with exit 2 and a
//! message, and the shard script refuses to run outside a job array.
//! (`tests/slurm_cluster.rs` runs the Slurm scripts on a real Slurm.)

mod common;
use common::{bin_path, root, scratch};
use serde_norway::Value;
use std::path::Path;
use std::process::{Command, Output};

fn manifest(name: &str) -> Value {
    let path = root().join("deploy/k8s").join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    serde_norway::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The Job's one container.
fn container(job: &Value) -> &Value {
    let c = job["spec"]["template"]["spec"]["containers"].as_sequence().unwrap();
    assert_eq!(c.len(), 1);
    &c[0]
}

fn env<'a>(job: &'a Value, name: &str) -> &'a str {
    container(job)["env"]
        .as_sequence()
        .unwrap()
        .iter()
        .find(|e| e["name"] == name)
        .and_then(|e| e["value"].as_str())
        .unwrap_or_else(|| panic!("no env {name}"))
}

/// The container's `sh -c` script, with `/study` moved to `study`.
fn script(job: &Value, study: &Path) -> String {
    let c = container(job);
    assert_eq!(c["command"], serde_norway::from_str::<Value>("[sh, -c]").unwrap());
    let args = c["args"].as_sequence().unwrap();
    assert_eq!(args.len(), 1);
    args[0]
        .as_str()
        .unwrap()
        .replace("/study", &study.display().to_string())
}

/// `sh -c script` with greyhound-sim on PATH and `vars` set.
fn sh(script: &str, vars: &[(&str, String)], path_dir: &Path) -> Output {
    let path = format!("{}:{}", path_dir.display(), std::env::var("PATH").unwrap_or_default());
    let o = Command::new("sh")
        .args(["-c", script])
        .env("PATH", path)
        .envs(vars.iter().map(|(k, v)| (k, v)))
        .output()
        .unwrap();
    assert!(o.status.success(), "{script}: {}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
fn the_k8s_indexed_job_and_merge_job_parse_and_their_commands_merge_into_one_batch() {
    let shards = manifest("shards.yaml");
    let merge = manifest("merge.yaml");
    for (job, name) in [(&shards, "greyhound-shards"), (&merge, "greyhound-merge")] {
        assert_eq!((&job["apiVersion"], &job["kind"]), (&"batch/v1".into(), &"Job".into()));
        assert_eq!(job["metadata"]["name"], name);
        let pod = &job["spec"]["template"]["spec"];
        assert_eq!(pod["restartPolicy"], "Never");
        assert_eq!(
            pod["volumes"][0]["persistentVolumeClaim"]["claimName"],
            "greyhound-study"
        );
        assert_eq!(container(job)["volumeMounts"][0]["mountPath"], "/study");
        assert_eq!(
            container(job)["image"],
            container(&shards)["image"],
            "one image, one build"
        );
    }
    let spec = &shards["spec"];
    assert_eq!(spec["completionMode"], "Indexed");
    let k = spec["completions"].as_u64().unwrap();
    assert_eq!(env(&shards, "SHARDS"), k.to_string(), "SHARDS is the completions");
    assert_eq!(env(&merge, "SHARDS"), k.to_string(), "merge.yaml's SHARDS");
    assert!(spec["parallelism"].as_u64().unwrap() <= k);
    let races: u64 = env(&shards, "RACES").parse().unwrap();
    assert!(k <= races);

    // The commands as the pods run them, a smaller study: each index, then
    // the merge, equal one batch of those races.
    let dir = scratch("k8s");
    let tools = dir.join("bin");
    std::fs::create_dir_all(&tools).unwrap();
    std::os::unix::fs::symlink(bin_path(), tools.join("greyhound-sim")).unwrap();
    let study = dir.join("study");
    let shard = script(&shards, &study);
    assert!(shard.contains("JOB_COMPLETION_INDEX"), "{shard}");
    // Outside an Indexed Job (no JOB_COMPLETION_INDEX, no SHARD) the pod
    // refuses with exit 2 instead of running shard 1.
    for index in [None, Some("x"), Some("$(id)")] {
        let mut cmd = Command::new("sh");
        cmd.args(["-c", &shard])
            .env_remove("JOB_COMPLETION_INDEX")
            .env_remove("SHARD")
            .env("RACES", "8")
            .env("SHARDS", k.to_string())
            .env(
                "PATH",
                format!("{}:{}", tools.display(), std::env::var("PATH").unwrap_or_default()),
            );
        if let Some(i) = index {
            cmd.env("JOB_COMPLETION_INDEX", i);
        }
        let o = cmd.output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "index {index:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(String::from_utf8_lossy(&o.stderr).contains("JOB_COMPLETION_INDEX"));
        assert!(!study.join("shard-1").exists(), "index {index:?}: ran shard 1");
    }
    let races = "8".to_string();
    for index in 0..k {
        sh(
            &shard,
            &[
                ("JOB_COMPLETION_INDEX", index.to_string()),
                ("RACES", races.clone()),
                ("SHARDS", k.to_string()),
            ],
            &tools,
        );
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(study.join(format!("shard-{}/summary.json", index + 1))).unwrap(),
        )
        .unwrap();
        assert_eq!(summary["shard"], serde_json::json!([index + 1, k]));
    }
    sh(&script(&merge, &study), &[("SHARDS", k.to_string())], &tools);
    let one = dir.join("one");
    let o = Command::new(bin_path())
        .args(["batch", "--races", &races, "--out"])
        .arg(&one)
        .output()
        .unwrap();
    assert!(o.status.success());
    for f in ["results.csv", "sections.csv", "events.csv", "summary.json"] {
        assert!(
            std::fs::read(study.join("merged").join(f)).unwrap() == std::fs::read(one.join(f)).unwrap(),
            "{f}: the k8s merge differs from one batch"
        );
    }
    // A shard re-run alone (SHARD set, as the manifest says), then a merge
    // missing one shard: written, incomplete, naming it.
    std::fs::remove_dir_all(study.join("shard-2")).unwrap();
    sh(
        &shard,
        &[
            ("JOB_COMPLETION_INDEX", "0".into()),
            ("SHARD", "2".into()),
            ("RACES", races.clone()),
            ("SHARDS", k.to_string()),
        ],
        &tools,
    );
    assert!(study.join("shard-2/summary.json").exists());
    std::fs::remove_dir_all(study.join("shard-4")).unwrap();
    let o = sh(&script(&merge, &study), &[("SHARDS", k.to_string())], &tools);
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard-4 missing"));
    let partial: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(study.join("merged/summary.json")).unwrap()).unwrap();
    assert_eq!(partial["complete"], false);
    assert_eq!(
        partial["missing"],
        serde_json::json!([format!("shard 4/{k} not given")])
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// `bash deploy/slurm/SCRIPT args`, its exit code and stderr.
fn slurm_script(script: &str, args: &[&str], vars: &[(&str, &str)]) -> (Option<i32>, String) {
    let o = Command::new("bash")
        .arg(root().join("deploy/slurm").join(script))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .envs(vars.iter().copied())
        .env("GREYHOUND_SIM", bin_path())
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn the_slurm_scripts_refuse_bad_arguments_with_exit_2() {
    let dir = scratch("slurm-args");
    let out = dir.join("study").display().to_string();
    // A scenario that `scenario --check` refuses: nothing is submitted.
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[race]\ndistance = -1.0\n").unwrap();
    let bad = bad.display().to_string();
    for (args, says) in [
        (vec!["-", "200", "4"], "usage: submit.sh"),
        (vec!["-", "0", "4", &out], "RACES `0`"),
        (vec!["-", "-5", "4", &out], "RACES `-5`"),
        (vec!["-", "200", "x", &out], "SHARDS `x`"),
        (
            vec!["-", "3", "4", &out],
            "SHARDS `4` is not a whole number in 1..=RACES (3)",
        ),
        (vec!["/no/such.toml", "200", "4", &out], "SCENARIO `/no/such.toml`"),
        // Above the program's own --races limit (read from its help).
        (
            vec!["-", "100000001", "4", &out],
            "RACES `100000001` is not a whole number in 1..=100000000",
        ),
        (
            vec!["-", "99999999999999999999", "4", &out],
            "RACES `99999999999999999999`",
        ),
        (vec![bad.as_str(), "200", "4", &out], "is not valid"),
    ] {
        let (code, err) = slurm_script("submit.sh", &args, &[]);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: `{says}` not in {err}");
    }
    assert!(!dir.join("study").exists(), "nothing submitted, nothing made");
    // The sweep's: its arguments are checked by the program's plan before
    // anything is made or submitted.
    for (args, says) in [
        (vec![out.as_str(), "3"], "usage: submit-sweep.sh"),
        (
            vec![out.as_str(), "x", "--vary", "boxes.angle=0,3", "--races", "4"],
            "SHARDS `x`",
        ),
        (
            vec![out.as_str(), "3", "--vary", "track.nonsense=0,3", "--races", "4"],
            "--vary track.nonsense=0,3",
        ),
        (
            vec![out.as_str(), "3", "--vary", "boxes.angle=0:3:0", "--races", "4"],
            "step",
        ),
    ] {
        let (code, err) = slurm_script("submit-sweep.sh", &args, &[]);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: `{says}` not in {err}");
    }
    assert!(!dir.join("study").exists(), "nothing submitted, nothing made");
    let (code, err) = slurm_script("sweep-shard.sbatch", &[&out, "3", "0", "--races", "4"], &[]);
    assert_eq!((code, err.contains("not a job array task")), (Some(2), true), "{err}");
    let (code, err) = slurm_script(
        "sweep-merge.sbatch",
        &[&out, "3", "x", "--races", "4"],
        &[("SLURM_ARRAY_TASK_ID", "0")],
    );
    assert_eq!((code, err.contains("whole numbers")), (Some(2), true), "{err}");
    // A step run on a folder no sweep prepared is refused by the program.
    let (code, err) = slurm_script(
        "sweep-shard.sbatch",
        &[&out, "3", "0", "--vary", "boxes.angle=0,3", "--races", "4"],
        &[("SLURM_ARRAY_TASK_ID", "1")],
    );
    assert_eq!((code, err.contains("--prepare-shards")), (Some(2), true), "{err}");
    // The shard script outside a job array, and with a bad shard count.
    let (code, err) = slurm_script("shard.sbatch", &["-", "8", "4", &out], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("not a job array task"), "{err}");
    let (code, err) = slurm_script("shard.sbatch", &["-", "8", "9", &out], &[("SLURM_ARRAY_TASK_ID", "1")]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--shard"), "{err}");
    let (code, err) = slurm_script("merge.sbatch", &[&out], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("usage"), "{err}");
    let (code, err) = slurm_script("merge.sbatch", &[&out, "4"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no shard folder"), "{err}");
    // K is checked before bash arithmetic sees it: no command substitution
    // runs, a name does not loop forever, a word is exit 2, not 1.
    let pwned = dir.join("PWNED");
    let injected = format!("i[$(touch {})]", pwned.display());
    for k in [injected.as_str(), "i", "abc", "0", "-3", "1e3"] {
        let (code, err) = slurm_script("merge.sbatch", &[&out, k], &[]);
        assert_eq!(code, Some(2), "K {k}: {err}");
        assert!(err.contains("is not a whole number"), "K {k}: {err}");
    }
    assert!(!pwned.exists(), "the shard count ran a command");
    for (args, task, says) in [
        (["-", "x", "4", out.as_str()], "1", "RACES `x`"),
        (["-", "8", "i", out.as_str()], "1", "K `i`"),
        (["-", "8", "4", out.as_str()], "$(id)", "SLURM_ARRAY_TASK_ID `$(id)`"),
    ] {
        let (code, err) = slurm_script("shard.sbatch", &args, &[("SLURM_ARRAY_TASK_ID", task)]);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: `{says}` not in {err}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}
