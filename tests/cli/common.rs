//! Helpers shared by every module of the integration suite.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

/// The `yawdyn` binary under test. `cargo_bin` honours the target runner (qemu-aarch64 in
/// `.ci/aarch64`); the fault-injection and progress variables of the environment are removed so
/// that a developer's shell cannot change what a test sees.
pub fn yawdyn() -> Command {
    let mut c = Command::cargo_bin("yawdyn").unwrap();
    c.env_remove("YAWDYN_FAULT_WRITE_AFTER")
        .env_remove("YAWDYN_PROGRESS_SECS");
    c
}

/// The same binary as a plain [`std::process::Command`], for tests that spawn it and signal or
/// kill the child.
pub fn yawdyn_process() -> std::process::Command {
    use assert_cmd::cargo::CommandCargoExt;
    let mut c = std::process::Command::cargo_bin("yawdyn").unwrap();
    c.env_remove("YAWDYN_FAULT_WRITE_AFTER")
        .env_remove("YAWDYN_PROGRESS_SECS");
    c
}

/// A path inside the repository (configs, sources, docs).
pub fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A finished process's standard error, as text.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
