//! `yawdyn merge DIR... --out DIR`: joins the shards of one run (`sweep|map|basins --shard
//! K/N`) into the output of the unsharded run, byte for byte: the CSVs, the figures and
//! `run.toml`'s totals.
//!
//! Checked before anything is written (exit 2): every folder is a finished shard; all have the
//! same version, config hash, kernel, mode and grid; their index ranges cover the grid exactly
//! once (the missing or overlapping indices are named); each shard's journal holds exactly its
//! points; the config file still has the text the shards ran.

use crate::cmd_common::{lock_dir, out_dir};
use crate::cmd_sweep::{FULL_VERSION, Loaded, load, write_set};
use crate::{Failure, input};
use anyhow::anyhow;
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use yawdyn::config::Override;
use yawdyn::output::Command;
use yawdyn::output::journal::{self, Entry, JOURNAL_FILE};
use yawdyn::output::rundir;
use yawdyn::output::shard::{Manifest, ShardInfo, check_cover};
use yawdyn::sweep::{SweepPoint, SweepResult};

/// `yawdyn merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard folders (written by `yawdyn sweep|map|basins --shard K/N`), in any order.
    #[arg(required = true, value_hint = clap::ValueHint::DirPath)]
    pub shards: Vec<PathBuf>,
    /// The folder of the merged output.
    #[arg(long, required = true)]
    pub out: PathBuf,
    /// No summary line; only errors.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(a: &MergeArgs) -> Result<(), Failure> {
    let t0 = Instant::now();
    let same = |a: &std::path::Path, b: &std::path::Path| match (a.canonicalize(), b.canonicalize())
    {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    };
    if let Some(d) = a.shards.iter().find(|d| same(d, &a.out)) {
        return Err(input(anyhow!(
            "--out {} is one of the shards: merge into another folder",
            d.display()
        )));
    }
    let mut manifests = Vec::new();
    for d in &a.shards {
        let m = Manifest::read(d).map_err(|e| {
            input(anyhow!(
                "{} is not a finished shard of `yawdyn sweep|map|basins --shard K/N`: {e}",
                d.display()
            ))
        })?;
        manifests.push(m);
    }
    let first = manifests[0].shard.clone();
    let name = |k: usize| a.shards[k].display().to_string();
    let kernels: Vec<String> = manifests
        .iter()
        .enumerate()
        .map(|(k, m)| format!("{} ({})", name(k), m.shard.kernel))
        .collect();
    if manifests.iter().any(|m| m.shard.kernel != first.kernel) {
        return Err(input(anyhow!(
            "the shards were computed by different kernels: {}; kernels round differently, so \
             their points must not be mixed: rerun the odd shards with the kernel pinned \
             (--set sweep.kernel=NAME, or map.kernel, basins.kernel; see docs/cluster.md)",
            kernels.join(", ")
        )));
    }
    for (k, m) in manifests.iter().enumerate() {
        let s = &m.shard;
        let differs = [
            ("mode", &s.mode, &first.mode),
            ("version", &s.version, &first.version),
            ("config hash", &s.config_hash, &first.config_hash),
        ]
        .into_iter()
        .find(|(_, x, y)| x != y)
        .map(|(w, x, y)| format!("its {w} is {x}, {}'s is {y}", name(0)))
        .or_else(|| {
            (s.grid_points != first.grid_points).then(|| {
                format!(
                    "its grid has {} points, {}'s {}",
                    s.grid_points,
                    name(0),
                    first.grid_points
                )
            })
        });
        if let Some(why) = differs {
            return Err(input(anyhow!(
                "{} is not a shard of the same run as {}: {why}",
                name(k),
                name(0)
            )));
        }
    }
    if first.version != FULL_VERSION {
        return Err(input(anyhow!(
            "the shards were made by yawdyn {}, this is {FULL_VERSION}: merge them with the \
             program that made them",
            first.version
        )));
    }
    let parts: Vec<_> = manifests
        .iter()
        .enumerate()
        .map(|(k, m)| (name(k), m.shard.first..m.shard.end))
        .collect();
    check_cover(first.grid_points, &parts).map_err(|e| input(anyhow!("cannot merge: {e}")))?;

    // The config, as the shards ran it.
    let extra = first
        .overrides
        .iter()
        .map(|t| Override::parse(t).map_err(|e| input(anyhow!("shard override {t}: {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    if !crate::override_texts().is_empty() {
        return Err(input(anyhow!(
            "merge takes no --set: the shards' overrides ({}) are applied",
            if first.overrides.is_empty() {
                "none".to_string()
            } else {
                first.overrides.join(" ")
            }
        )));
    }
    let shards = Shards {
        args: a,
        manifests,
        extra,
        t0,
    };
    match first.mode.as_str() {
        crate::cmd_map::MODE => crate::cmd_map::merge(&shards),
        crate::cmd_basins::MODE => crate::cmd_basins::merge(&shards),
        _ => merge_sweep(&shards),
    }
}

/// Shards checked to belong together and to cover the grid once (what [`run`] found).
pub struct Shards<'a> {
    /// The command line.
    pub args: &'a MergeArgs,
    /// Their manifests, in the order given.
    pub manifests: Vec<Manifest>,
    /// The overrides the shards ran with.
    pub extra: Vec<Override>,
    /// When the merge began.
    pub t0: Instant,
}

impl Shards<'_> {
    /// The first shard's `[shard]`.
    pub fn first(&self) -> &ShardInfo {
        &self.manifests[0].shard
    }

    /// The config path as the shards were given it, and its absolute path.
    pub fn config(&self) -> (PathBuf, PathBuf) {
        let f = self.first();
        (PathBuf::from(&f.config), PathBuf::from(&f.config_abs))
    }

    /// Refuses a config whose text (or ship file) changed since the shards ran.
    pub fn check_hash(&self, hash: &str) -> Result<(), Failure> {
        let first = self.first();
        if hash != first.config_hash {
            return Err(input(anyhow!(
                "the config {} (or its ship file) has changed since the shards ran (hash \
                 {hash}, the shards' {}): restore it, or rerun the shards",
                first.config_abs,
                first.config_hash
            )));
        }
        Ok(())
    }

    /// Every shard's journal entries (`per_index` per grid index), checked against its
    /// manifest, in shard order.
    pub fn entries<E: Entry>(&self, per_index: usize) -> Result<Vec<E>, Failure> {
        let mut all = Vec::with_capacity(self.first().grid_points * per_index);
        for (k, m) in self.manifests.iter().enumerate() {
            let path = self.args.shards[k].join(JOURNAL_FILE);
            let c = journal::read::<E>(&path).map_err(input)?;
            let want = m.shard.identity();
            if let Some(why) = c.identity.mismatch(&want) {
                return Err(input(anyhow!(
                    "{}: the journal does not match the shard's manifest ({why})",
                    path.display()
                )));
            }
            let n = (m.shard.end - m.shard.first) * per_index;
            let inside = c
                .points
                .iter()
                .all(|p| (m.shard.first..m.shard.end).contains(&p.index()));
            if c.torn || c.points.len() != n || !inside {
                return Err(input(anyhow!(
                    "{}: {} {} where the shard has {n} (indices {}..{}); the shard is \
                     incomplete or damaged: rerun it with --resume",
                    path.display(),
                    c.points.len(),
                    E::UNIT,
                    m.shard.first,
                    m.shard.end
                )));
            }
            all.extend(c.points);
        }
        Ok(all)
    }

    /// Writes the merged set into `--out`: its lock taken, `write(stage)` into a staging
    /// folder, then swapped in as a set. Returns the folder and what `write` returned.
    pub fn write<T>(
        &self,
        config_text: &str,
        command: Command,
        write: impl FnOnce(&std::path::Path) -> Result<T, Failure>,
    ) -> Result<(PathBuf, T), Failure> {
        let (config_given, _) = self.config();
        let dir = out_dir(
            Some(&self.args.out),
            None,
            &config_given,
            config_text,
            command,
        )?;
        let lock = lock_dir(&dir, self.args.quiet)?;
        rundir::discard_work(&dir)?;
        rundir::create_work(&dir)?;
        let stage = rundir::new_stage(&dir)?;
        let t = write(&stage)?;
        rundir::commit(&dir)?;
        lock.release();
        Ok((dir, t))
    }

    /// The kernel of the shards, for run.toml (a name the program knows; one string per
    /// merge).
    pub fn kernel(&self) -> &'static str {
        Box::leak(self.first().kernel.clone().into_boxed_str())
    }

    /// The summary line of a merge.
    pub fn summary(&self, what: &str, dir: &std::path::Path) {
        if !self.args.quiet {
            eprintln!(
                "merge: {} shards, {what}; kernel {}; -> {}",
                self.manifests.len(),
                self.first().kernel,
                dir.display()
            );
        }
    }
}

/// Merges the shards of a sweep.
fn merge_sweep(s: &Shards<'_>) -> Result<(), Failure> {
    let (config_given, config_abs) = s.config();
    let (spec, overrides) = load(&config_abs, &s.extra)?;
    let cfg = Loaded::new(&config_given, &spec, &overrides)?;
    s.check_hash(&cfg.text.hash())?;
    let passes = cfg.sweep.mode.directions().len();
    let mut points: Vec<SweepPoint> = s.entries(passes)?;
    points.sort_by_key(|p| (p.direction, p.index));
    let result = SweepResult {
        mode: cfg.sweep.mode,
        points,
    };

    let kernel = s.kernel();
    let (dir, totals) = s.write(&spec.common.source.text, Command::Sweep, |stage| {
        let wall = s.t0.elapsed().as_secs_f64();
        write_set(stage, &cfg, &result, kernel, wall, s.args.quiet, None, None)
    })?;
    s.summary(
        &format!(
            "{} points ({} periodic, {} not periodic, {} diverged, {} failed)",
            totals.points, totals.periodic, totals.not_periodic, totals.diverged, totals.failed,
        ),
        &dir,
    );
    Ok(())
}
