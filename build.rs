//! Build script: records which build this is, for `summary.json`'s `build`
//! (so `merge` can refuse shards of different builds): the commit
//! (`git rev-parse HEAD`, "unknown" outside a git checkout or without git)
//! and the target's CPU features (`CARGO_CFG_TARGET_FEATURE`, set by
//! `-C target-cpu` / `-C target-feature`, see `.cargo/config.toml`).

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    let text = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (out.status.success() && !text.is_empty()).then_some(text)
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    // Rebuild when HEAD moves: HEAD itself (a branch switch), the branch's
    // ref (a commit) and packed-refs, wherever this checkout keeps them.
    if let Some(head) = git(&["rev-parse", "--git-path", "HEAD"]) {
        println!("cargo:rerun-if-changed={head}");
    }
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"])
        && let Some(path) = git(&["rev-parse", "--git-path", &branch])
    {
        println!("cargo:rerun-if-changed={path}");
    }
    if let Some(packed) = git(&["rev-parse", "--git-path", "packed-refs"]) {
        println!("cargo:rerun-if-changed={packed}");
    }
    println!("cargo:rerun-if-changed=build.rs");
    let features = std::env::var("CARGO_CFG_TARGET_FEATURE").unwrap_or_default();
    let target = std::env::var("TARGET").unwrap_or_else(|_| "unknown".into());
    println!("cargo:rustc-env=GREYHOUND_BUILD_COMMIT={commit}");
    println!("cargo:rustc-env=GREYHOUND_BUILD_TARGET={target}");
    println!("cargo:rustc-env=GREYHOUND_BUILD_FEATURES={features}");
}
