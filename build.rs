//! Build script: the version string names the git commit when built from a checkout.
//!
//! Sets `YAWDYN_VERSION` for the binary: `0.1.0 (git 69a871e)`, `0.1.0 (git 69a871e-dirty)` when
//! tracked files differed from that commit, or plain `0.1.0` when there is no git, no repository,
//! or the repository is not this package's own (a crate tarball unpacked inside another
//! checkout, `cargo package`'s verification build). Also `YAWDYN_TARGET` (the target triple).
//!
//! The script reruns when HEAD moves (checkout, commit, reset: `HEAD`, the branch's ref,
//! `packed-refs`), not on every edit, so that editing a source file does not rebuild the library.
//! The dirty flag is therefore the state when HEAD last moved (or at the first build); a fresh
//! checkout, CI and `cargo install --path .` after a commit get it right.

use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let version = env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let full = match git_commit() {
        Some(commit) => format!("{version} (git {commit})"),
        None => version,
    };
    println!("cargo:rustc-env=YAWDYN_VERSION={full}");
    println!(
        "cargo:rustc-env=YAWDYN_TARGET={}",
        env::var("TARGET").unwrap_or_default()
    );
}

/// Runs git in the package directory; its trimmed stdout when it succeeds.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .env("GIT_OPTIONAL_LOCKS", "0")
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(String::from_utf8(out.stdout).ok()?.trim().to_string())
}

/// The short commit hash, with `-dirty` when tracked files differ from it; `None` outside this
/// package's own checkout.
fn git_commit() -> Option<String> {
    let manifest_dir = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR")?);
    let top = PathBuf::from(git(&["rev-parse", "--show-toplevel"])?);
    if top.canonicalize().ok()? != manifest_dir.canonicalize().ok()? {
        return None;
    }
    watch_head(&manifest_dir);
    let hash = git(&["rev-parse", "--short", "HEAD"])?;
    // `git diff --quiet HEAD`: exit 0 clean, 1 differences (staged or not), other codes errors.
    let dirty = Command::new("git")
        .args(["diff", "--quiet", "HEAD", "--"])
        .env("GIT_OPTIONAL_LOCKS", "0")
        .status()
        .ok()
        .and_then(|s| s.code());
    Some(match dirty {
        Some(1) => format!("{hash}-dirty"),
        _ => hash,
    })
}

/// Reruns the script when HEAD moves. Only existing files are named (Cargo reruns on every build
/// for a path that does not exist). `--git-path` resolves worktrees (`.git` as a file) and the
/// common directory that holds the refs.
fn watch_head(manifest_dir: &Path) {
    let mut paths = vec!["HEAD".to_string(), "packed-refs".to_string()];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        paths.push(branch);
    }
    for p in paths {
        if let Some(resolved) = git(&["rev-parse", "--git-path", &p]) {
            let path = manifest_dir.join(resolved);
            if path.exists() {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
    }
}
