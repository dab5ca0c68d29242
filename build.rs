//! Build script: records which build this is, for `summary.json`'s `build`
//! (so `merge` can refuse shards of different builds): the commit
//! (`git rev-parse HEAD`, "unknown" outside a git checkout or without git)
//! and the target's CPU features (`CARGO_CFG_TARGET_FEATURE`, set by
//! `-C target-cpu` / `-C target-feature`, see `.cargo/config.toml`).

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    let text = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (out.status.success() && !text.is_empty()).then_some(text)
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    // Rebuild when HEAD moves: HEAD itself (a branch switch) and the
    // branch's ref (a commit), wherever this checkout keeps it. Only files
    // that exist are watched: Cargo re-runs a build script on every build
    // for a watched path that is missing, and the whole crate recompiles.
    // A branch whose ref is packed is watched through `packed-refs` and the
    // folder its loose ref would appear in (the next commit writes it).
    let mut watch = Vec::new();
    if let Some(head) = git(&["rev-parse", "--git-path", "HEAD"]) {
        watch.push(head);
    }
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"])
        && let Some(path) = git(&["rev-parse", "--git-path", &branch])
    {
        if Path::new(&path).is_file() {
            watch.push(path);
        } else {
            if let Some(packed) = git(&["rev-parse", "--git-path", "packed-refs"]) {
                watch.push(packed);
            }
            if let Some(folder) = Path::new(&path).parent() {
                watch.push(folder.display().to_string());
            }
        }
    }
    for path in watch.iter().filter(|p| Path::new(p).exists()) {
        println!("cargo:rerun-if-changed={path}");
    }
    println!("cargo:rerun-if-changed=build.rs");
    let features = std::env::var("CARGO_CFG_TARGET_FEATURE").unwrap_or_default();
    let target = std::env::var("TARGET").unwrap_or_else(|_| "unknown".into());
    println!("cargo:rustc-env=GREYHOUND_BUILD_COMMIT={commit}");
    println!("cargo:rustc-env=GREYHOUND_BUILD_TARGET={target}");
    println!("cargo:rustc-env=GREYHOUND_BUILD_FEATURES={features}");
}
