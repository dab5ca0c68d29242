//! `deploy/slurm/` on a real Slurm: a single-node cluster (munged,
//! slurmctld, slurmd) started as root in a scratch folder runs 200 default
//! races as a 4-task job array with the dependent merge, byte for byte the
//! files of one `batch --races 200`; then a shard made to fail: the array
//! reports it, the merge is held (`DependencyNeverSatisfied`) and cancelled,
//! a merge by hand is marked incomplete naming the shard, and re-running
//! that shard alone (`--array=3`) and merging gives the same files again.
//! Then a sweep (`deploy/slurm/submit-sweep.sh`: shards, a merge per point,
//! the summary) gives the files of the same sweep run locally, and
//! re-submitted reuses every point.
//!
//! Needs root and the Debian packages `slurmctld slurmd slurm-client munge`
//! (`cargo xtask test` installs them); without them the test says why and
//! passes, except under `cargo xtask test` as root, where it fails. The
//! daemons are stopped by the PIDs this test started, and the scratch
//! folder removed, by a drop guard, so also when the test fails.

mod common;
#[path = "slurm_cluster/sweep.rs"]
mod sweep;
use common::{bin_path, root};
use std::net::TcpListener;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const RACES: u64 = 200;
const SHARDS: u64 = 4;
/// The shard made to fail.
const FAILING: u64 = 3;
/// Longest wait for the cluster or a job.
const PATIENCE: Duration = Duration::from_secs(150);
const FILES: [&str; 5] = [
    "results.csv",
    "sections.csv",
    "events.csv",
    "scenario.toml",
    "summary.json",
];

/// Output of a command that ran at all (a missing program is a panic).
fn output(cmd: &mut Command) -> Output {
    cmd.output().unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"))
}

fn stdout(cmd: &mut Command) -> String {
    let o = output(cmd);
    assert!(
        o.status.success(),
        "{cmd:?}: {}\n{}{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `name`'s path on PATH or in the sbin folders (root's tools).
fn tool(name: &str) -> Option<PathBuf> {
    let path = std::env::var("PATH").unwrap_or_default();
    path.split(':')
        .chain(["/usr/sbin", "/sbin", "/usr/bin"])
        .map(|d| Path::new(d).join(name))
        .find(|p| p.is_file())
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Why this machine cannot run the cluster, if it cannot.
fn cannot_run() -> Option<String> {
    if !is_root() {
        return Some("not root: a single-node Slurm needs root (CI runs `cargo xtask test` as root)".into());
    }
    let missing: Vec<&str> = [
        "munged",
        "munge",
        "slurmctld",
        "slurmd",
        "sbatch",
        "scontrol",
        "squeue",
        "scancel",
        "sinfo",
    ]
    .into_iter()
    .filter(|t| tool(t).is_none())
    .collect();
    if !missing.is_empty() {
        return Some(format!(
            "{} not installed (apt-get install -y --no-install-recommends slurmctld slurmd slurm-client munge)",
            missing.join(", ")
        ));
    }
    if !Path::new("/etc/munge/munge.key").exists() {
        return Some("no /etc/munge/munge.key (the munge package creates it)".into());
    }
    None
}

/// A free TCP port (bound, then let go).
fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn id_of(flag: &str, user: &str) -> u32 {
    stdout(Command::new("id").args([flag, user])).trim().parse().unwrap()
}

/// The single-node cluster; dropping it cancels the jobs it submitted,
/// stops its daemons by their PIDs and removes its scratch folder.
struct Cluster {
    scratch: PathBuf,
    conf: PathBuf,
    /// Daemons, in start order.
    daemons: Vec<(&'static str, Child)>,
    jobs: Vec<String>,
}

impl Cluster {
    fn start() -> Self {
        let scratch = std::env::temp_dir().join(format!("gs-slurm-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&scratch);
        let munge_dir = scratch.join("munge");
        for d in ["state", "spool", "munge", "logs"] {
            std::fs::create_dir_all(scratch.join(d)).unwrap();
        }
        let mode = |p: &Path, m: u32| {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(p, std::fs::Permissions::from_mode(m)).unwrap();
        };
        // munged (as munge) must reach its socket: others may traverse.
        mode(&scratch, 0o755);
        let (uid, gid) = (id_of("-u", "munge"), id_of("-g", "munge"));
        std::os::unix::fs::chown(&munge_dir, Some(uid), Some(gid)).unwrap();
        mode(&munge_dir, 0o711);
        let mut cluster = Self {
            conf: scratch.join("slurm.conf"),
            scratch,
            daemons: Vec::new(),
            jobs: Vec::new(),
        };
        let socket = munge_dir.join("munge.socket");
        let mut munged = Command::new(tool("munged").unwrap());
        munged
            .arg("--foreground")
            .arg(format!("--socket={}", socket.display()))
            .arg(format!("--pid-file={}", munge_dir.join("munged.pid").display()))
            .arg(format!("--log-file={}", munge_dir.join("munged.log").display()))
            .arg(format!("--seed-file={}", munge_dir.join("munged.seed").display()))
            .uid(uid)
            .gid(gid);
        cluster.spawn("munged", munged);
        cluster.wait_for("munged", || {
            socket.exists()
                && Command::new(tool("munge").unwrap())
                    .args(["-n", "-S"])
                    .arg(&socket)
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .status()
                    .is_ok_and(|s| s.success())
        });
        let host = stdout(Command::new("hostname").arg("-s")).trim().to_string();
        // This machine's CPUs and memory, as slurmd sees them.
        let node = stdout(Command::new(tool("slurmd").unwrap()).arg("-C"))
            .lines()
            .next()
            .unwrap()
            .to_string();
        let s = cluster.scratch.display().to_string();
        let conf = format!(
            "ClusterName=gstest\nSlurmctldHost={host}\nSlurmctldPort={}\nSlurmdPort={}\n\
             SlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\nCredType=cred/munge\n\
             AuthInfo=socket={}\nStateSaveLocation={s}/state\nSlurmdSpoolDir={s}/spool\n\
             SlurmctldPidFile={s}/slurmctld.pid\nSlurmdPidFile={s}/slurmd.pid\n\
             SlurmctldLogFile={s}/logs/slurmctld.log\nSlurmdLogFile={s}/logs/slurmd.log\n\
             ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
             SelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n\
             JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n\
             MailProg=/bin/true\nSchedulerParameters=sched_min_interval=0,batch_sched_delay=0\n\
             ReturnToService=2\n{node} State=UNKNOWN\n\
             PartitionName=main Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n",
            free_port(),
            free_port(),
            socket.display()
        );
        std::fs::write(&cluster.conf, conf).unwrap();
        for daemon in ["slurmctld", "slurmd"] {
            let mut cmd = Command::new(tool(daemon).unwrap());
            cmd.arg("-D").arg("-f").arg(&cluster.conf);
            cluster.spawn(daemon, cmd);
        }
        cluster.wait_for("the node idle", || {
            let ping = cluster.slurm("scontrol").arg("ping").output();
            let idle = cluster.slurm("sinfo").args(["-h", "-o", "%t"]).output();
            ping.is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("is UP"))
                && idle.is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "idle")
        });
        cluster
    }

    /// Starts `cmd` in the background, its output in `logs/NAME.out`.
    fn spawn(&mut self, name: &'static str, mut cmd: Command) {
        let log = std::fs::File::create(self.scratch.join(format!("logs/{name}.out"))).unwrap();
        cmd.stdin(Stdio::null())
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .env("SLURM_CONF", &self.conf);
        let child = cmd.spawn().unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
        self.daemons.push((name, child));
    }

    /// A Slurm client command on this cluster.
    fn slurm(&self, name: &str) -> Command {
        let mut cmd = Command::new(tool(name).unwrap_or_else(|| name.into()));
        cmd.env("SLURM_CONF", &self.conf)
            .env("GREYHOUND_SIM", bin_path())
            .current_dir(&self.scratch);
        cmd
    }

    /// Polls `ready` until true; panics with the logs after [`PATIENCE`].
    fn wait_for(&self, what: &str, mut ready: impl FnMut() -> bool) {
        let start = Instant::now();
        while !ready() {
            if let Some((name, _)) = self.daemons.iter().find(|(_, c)| ended(c.id())) {
                panic!("{name} ended while waiting for {what}\n{}", self.logs());
            }
            assert!(
                start.elapsed() < PATIENCE,
                "waited {PATIENCE:?} for {what}\n{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// The tail of every log, for a failure message.
    fn logs(&self) -> String {
        let mut all = String::new();
        let mut files: Vec<PathBuf> = walk(&self.scratch)
            .into_iter()
            .filter(|p| p.extension().is_some_and(|e| e == "log" || e == "out"))
            .collect();
        files.sort();
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap_or_default();
            let lines: Vec<&str> = text.lines().collect();
            let tail = lines[lines.len().saturating_sub(15)..].join("\n");
            all.push_str(&format!("--- {}\n{tail}\n", f.display()));
        }
        all
    }

    /// `sbatch --parsable ARGS`: the job id.
    fn sbatch(&mut self, args: &[&str]) -> String {
        let id = stdout(self.slurm("sbatch").arg("--parsable").args(args));
        let id = id.trim().split(';').next().unwrap().to_string();
        self.jobs.push(id.clone());
        id
    }

    /// `deploy/slurm/submit.sh - RACES SHARDS out`: the array's and the
    /// merge's job ids.
    fn submit(&mut self, out: &Path) -> (String, String) {
        let said = stdout(
            self.slurm("bash")
                .arg(root().join("deploy/slurm/submit.sh"))
                .args(["-", &RACES.to_string(), &SHARDS.to_string()])
                .arg(out),
        );
        let id = |key: &str| {
            said.lines()
                .find_map(|l| l.strip_prefix(key))
                .unwrap_or_else(|| panic!("no `{key}` in {said}"))
                .trim()
                .to_string()
        };
        let (array, merge) = (id("array "), id("merge "));
        self.jobs.extend([array.clone(), merge.clone()]);
        (array, merge)
    }

    /// Each job of `scontrol show job ID` (an array: one per task) as
    /// `(ArrayTaskId, JobState, Reason, ExitCode)`.
    fn jobs_of(&self, id: &str) -> Vec<[String; 4]> {
        let said = stdout(self.slurm("scontrol").args(["show", "job", "-o", id]));
        said.lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                let get = |key: &str| {
                    l.split_whitespace()
                        .find_map(|f| f.strip_prefix(key))
                        .unwrap_or("")
                        .to_string()
                };
                [get("ArrayTaskId="), get("JobState="), get("Reason="), get("ExitCode=")]
            })
            .collect()
    }

    /// Waits until every task of job `id` (`tasks` of them) has ended; their
    /// `(task, state, exit code)`, in task order.
    fn finished(&self, id: &str, tasks: usize) -> Vec<(String, String, String)> {
        let ended = |s: &str| !matches!(s, "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING" | "SUSPENDED");
        let mut jobs = Vec::new();
        self.wait_for(&format!("job {id}"), || {
            jobs = self.jobs_of(id);
            jobs.len() == tasks && jobs.iter().all(|j| ended(&j[1]))
        });
        let mut done: Vec<(String, String, String)> = jobs.into_iter().map(|[t, s, _, e]| (t, s, e)).collect();
        done.sort();
        done
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if !self.jobs.is_empty() {
            let _ = self.slurm("scancel").args(&self.jobs).output();
            // Let slurmd end what the cancel killed before it stops itself.
            let start = Instant::now();
            while start.elapsed() < Duration::from_secs(10)
                && self
                    .slurm("squeue")
                    .args(["-h", "-t", "RUNNING,COMPLETING"])
                    .output()
                    .is_ok_and(|o| o.status.success() && !o.stdout.is_empty())
            {
                std::thread::sleep(Duration::from_millis(200));
            }
        }
        // Stop the daemons by their PIDs, last started first: SIGTERM, then
        // SIGKILL after 10 s.
        for (_, child) in self.daemons.iter_mut().rev() {
            let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
            let start = Instant::now();
            while child.try_wait().ok().flatten().is_none() {
                if start.elapsed() > Duration::from_secs(10) {
                    let _ = child.kill();
                    let _ = child.wait();
                    break;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
        }
        let _ = std::fs::remove_dir_all(&self.scratch);
    }
}

/// Whether process `pid` (a child of this test) has ended: gone, or a
/// zombie not yet waited for.
fn ended(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).map_or(true, |s| {
        s.rsplit(')')
            .next()
            .is_some_and(|rest| rest.trim_start().starts_with('Z'))
    })
}

/// Every file under `dir`.
fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `merged` holds the same files as `reference`, byte for byte.
fn same_files(merged: &Path, reference: &Path, what: &str) {
    for f in FILES {
        assert!(
            read(&merged.join(f)) == read(&reference.join(f)),
            "{what}: {f} differs from one batch --races {RACES}"
        );
    }
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(p)).unwrap()
}

#[test]
fn a_slurm_job_array_and_its_merge_equal_one_batch_and_a_failed_shard_reruns() {
    if let Some(why) = cannot_run() {
        // Under `cargo xtask test` as root the packages are installed first:
        // there the test must run.
        assert!(
            !(std::env::var_os("GREYHOUND_XTASK").is_some() && is_root()),
            "cargo xtask test as root must run the Slurm test: {why}"
        );
        eprintln!("slurm_cluster: not run: {why}");
        return;
    }
    let started = Instant::now();
    let mut cluster = Cluster::start();
    let up = started.elapsed();
    let s = cluster.scratch.clone();
    // Submitted first: Slurm runs the shards while the reference runs here.
    let ok = s.join("study");
    let (array, merge) = cluster.submit(&ok);

    let reference = s.join("reference");
    let o = output(
        Command::new(bin_path())
            .args(["batch", "--races", &RACES.to_string(), "--out"])
            .arg(&reference),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let tasks = cluster.finished(&array, SHARDS as usize);
    for (i, (task, state, exit)) in tasks.iter().enumerate() {
        assert_eq!(
            (task.as_str(), state.as_str(), exit.as_str()),
            ((i + 1).to_string().as_str(), "COMPLETED", "0:0"),
            "{}",
            cluster.logs()
        );
    }
    let done = cluster.finished(&merge, 1);
    assert_eq!(done[0].1, "COMPLETED", "{}", cluster.logs());
    for i in 1..=SHARDS {
        let shard = json(&ok.join(format!("shard-{i}/summary.json")));
        assert_eq!(shard["shard"], serde_json::json!([i, SHARDS]));
        assert_eq!(shard["races"], RACES / SHARDS);
    }
    same_files(&ok.join("merged"), &reference, "the array's merge");
    let merged = json(&ok.join("merged/summary.json"));
    assert_eq!((&merged["races"], &merged["complete"]), (&RACES.into(), &true.into()));

    // A shard that fails: its output path is a file (root ignores folder
    // permissions). The array says so; the merge is held, never run.
    let fail = s.join("failing");
    std::fs::create_dir_all(&fail).unwrap();
    let blocker = fail.join(format!("shard-{FAILING}"));
    std::fs::write(&blocker, "not a folder\n").unwrap();
    let (array, merge) = cluster.submit(&fail);
    let tasks = cluster.finished(&array, SHARDS as usize);
    for (task, state, exit) in &tasks {
        let expected = if *task == FAILING.to_string() {
            ("FAILED", "2:0")
        } else {
            ("COMPLETED", "0:0")
        };
        assert_eq!(
            (state.as_str(), exit.as_str()),
            expected,
            "task {task}\n{}",
            cluster.logs()
        );
    }
    let log = String::from_utf8(read(&fail.join(format!("logs/shard-{FAILING}.out")))).unwrap();
    assert!(log.contains("output path exists and is not a folder"), "{log}");
    cluster.wait_for("the merge held", || {
        cluster
            .jobs_of(&merge)
            .first()
            .is_some_and(|j| j[1] == "PENDING" && j[2] == "DependencyNeverSatisfied")
    });
    stdout(cluster.slurm("scancel").arg(&merge));
    let cancelled = cluster.finished(&merge, 1);
    assert_eq!(cancelled[0].1, "CANCELLED");
    assert!(!fail.join("merged").exists(), "the held merge ran");

    // The merge script run by hand: the shards there, marked incomplete.
    let said = stdout(
        cluster
            .slurm("bash")
            .arg(root().join("deploy/slurm/merge.sbatch"))
            .arg(&fail)
            .arg(SHARDS.to_string()),
    );
    assert!(said.contains("shard 3/4 not given"), "{said}");
    let partial = json(&fail.join("merged/summary.json"));
    assert_eq!(
        (&partial["complete"], &partial["races"], &partial["missing"]),
        (
            &false.into(),
            &(RACES / SHARDS * (SHARDS - 1)).into(),
            &serde_json::json!(["shard 3/4 not given"])
        )
    );

    // That shard alone, re-run with the same arguments, then the merge.
    std::fs::remove_file(&blocker).unwrap();
    let logs = format!("--output={}/logs/shard-%a.out", fail.display());
    let shard_script = root().join("deploy/slurm/shard.sbatch").display().to_string();
    let (races, shards, out) = (RACES.to_string(), SHARDS.to_string(), fail.display().to_string());
    let rerun = cluster.sbatch(&[
        &format!("--array={FAILING}"),
        &logs,
        &shard_script,
        "-",
        &races,
        &shards,
        &out,
    ]);
    let merge_script = root().join("deploy/slurm/merge.sbatch").display().to_string();
    let merge = cluster.sbatch(&[
        &format!("--dependency=afterok:{rerun}"),
        &format!("--output={out}/logs/merge.out"),
        &merge_script,
        &out,
        &shards,
    ]);
    let again = cluster.finished(&rerun, 1);
    assert_eq!(
        again,
        vec![(FAILING.to_string(), "COMPLETED".to_string(), "0:0".to_string())],
        "{}",
        cluster.logs()
    );
    let done = cluster.finished(&merge, 1);
    assert_eq!(done[0].1, "COMPLETED", "{}", cluster.logs());
    // Shard 3 of 4, though the re-run's array has one task.
    let shard = json(&fail.join(format!("shard-{FAILING}/summary.json")));
    assert_eq!(shard["shard"], serde_json::json!([FAILING, SHARDS]));
    same_files(&fail.join("merged"), &reference, "the merge after the re-run");

    sweep::sweep_on_the_cluster(&mut cluster, &s);

    drop(cluster);
    assert!(!s.exists(), "scratch folder left behind");
    eprintln!(
        "slurm_cluster: cluster up in {:.1} s, whole test {:.1} s",
        up.as_secs_f64(),
        started.elapsed().as_secs_f64()
    );
}
