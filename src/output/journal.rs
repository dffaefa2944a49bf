//! The journal of a run in progress (`sweep`, `map`, `basins`): every finished unit of work as
//! one self-checking line, exact to the bit, so that an interrupted run can be resumed and
//! shards merged into output byte-identical to one uninterrupted run.
//!
//! The file (`points.journal`) is text, one record per line:
//! - line 1, the header: `yawdyn-journal 1` and the run's [`Identity`] (version, config hash,
//!   kernel, grid size, index range, mode: a sweep's mode, or `map` / `basins`);
//! - then one line per finished [`Entry`], in the order the sink saw them. A sweep's entry is a
//!   point ([`SweepPoint`]: pass, grid index, the start state, the work counters, and the
//!   outcome: the response with its Poincaré points, or the error with its numbers); a map's is
//!   a cell with all its initial states ([`super::map::MapEntry`]), a basins run's an initial
//!   state ([`super::basins::BasinEntry`]). Every float is written as the 16 hex digits of its
//!   IEEE-754 bits ([`Line`], [`Tokens`]), every string hex-encoded, so an entry read back is
//!   equal to the entry written.
//!
//! Every line ends with ` #` and the FNV-1a 64 checksum of what precedes it. Lines are written
//! whole and flushed under one lock ([`Journal::append`]); the file is synced to disk at most
//! once a second ([`SYNC_INTERVAL`]) and at the end. A process killed while writing leaves at
//! most one torn last line (no line break, or a wrong checksum): [`read`] drops it and reports
//! it; a bad line before the last is corruption and an error.
//!
//! For tests, debug builds honour `YAWDYN_FAULT_WRITE_AFTER=N`: after `N` point lines the next
//! one is written half and the write fails, as on a full disk.

use super::OutputError;
use crate::analysis::period::Periodicity;
use crate::integrate::{IntegrationError, State, Stats};
use crate::lyapunov::{Exponents, LyapunovError};
use crate::sweep::ModelError;
use crate::sweep::point::{PointError, PointResult, Response};
use crate::sweep::{Direction, SweepPoint};
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// File name of a journal (in a run's work directory, and kept in a shard's directory).
pub const JOURNAL_FILE: &str = "points.journal";

/// The journal is synced to disk at most this often while points arrive (and always at the
/// end): a power loss loses at most the points of the last interval.
pub const SYNC_INTERVAL: Duration = Duration::from_secs(1);

/// The first word of a journal.
const MAGIC: &str = "yawdyn-journal 1";

/// What a journal's points belong to: a run may continue a journal, and shards may be merged,
/// only when these agree.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    /// The full version string of the program (with its git commit when built from one).
    pub version: String,
    /// [`config_hash`] of the config text, its overrides and the ship file.
    pub config_hash: String,
    /// The kernel that computes the points.
    pub kernel: String,
    /// Points in the whole grid.
    pub grid: usize,
    /// The grid indices this run computes (`lo..hi`; the whole grid unless a shard).
    pub range: (usize, usize),
    /// The sweep mode.
    pub mode: String,
}

impl Identity {
    /// Why `self` (of a directory) cannot be continued by a run of `other`, if it cannot: the
    /// first field that differs, both values named.
    pub fn mismatch(&self, other: &Identity) -> Option<String> {
        let range = |r: (usize, usize)| format!("{}..{}", r.0, r.1);
        let fields = [
            ("version", self.version.clone(), other.version.clone()),
            (
                "config (hash of the config text, --set overrides and ship file)",
                self.config_hash.clone(),
                other.config_hash.clone(),
            ),
            ("kernel", self.kernel.clone(), other.kernel.clone()),
            ("grid size", self.grid.to_string(), other.grid.to_string()),
            ("index range", range(self.range), range(other.range)),
            ("mode", self.mode.clone(), other.mode.clone()),
        ];
        fields
            .into_iter()
            .find(|(_, a, b)| a != b)
            .map(|(what, a, b)| format!("its {what} is {a}, this run's is {b}"))
    }

    fn header(&self) -> String {
        let mut s = format!(
            "{MAGIC} version={} config={} kernel={} grid={} lo={} hi={} mode={}",
            hex_str(&self.version),
            hex_str(&self.config_hash),
            hex_str(&self.kernel),
            self.grid,
            self.range.0,
            self.range.1,
            hex_str(&self.mode),
        );
        seal(&mut s);
        s
    }

    fn parse_header(line: &str) -> Option<Identity> {
        let body = unseal(line)?;
        let rest = body.strip_prefix(MAGIC)?.strip_prefix(' ')?;
        let mut kv = std::collections::BTreeMap::new();
        for tok in rest.split(' ') {
            let (k, v) = tok.split_once('=')?;
            kv.insert(k, v);
        }
        let s = |k: &str| kv.get(k).and_then(|v| unhex_str(v));
        let n = |k: &str| kv.get(k).and_then(|v| v.parse::<usize>().ok());
        Some(Identity {
            version: s("version")?,
            config_hash: s("config")?,
            kernel: s("kernel")?,
            grid: n("grid")?,
            range: (n("lo")?, n("hi")?),
            mode: s("mode")?,
        })
    }
}

/// One record of a journal: a unit of work with its grid index, written as one sealed line.
pub trait Entry: Sized {
    /// What the entries are, plural, for messages ("points", "cells", ...).
    const UNIT: &'static str;
    /// The grid index of the unit (a sweep's point, a map's cell, a basins run's state).
    fn index(&self) -> usize;
    /// The sealed line (without its line break).
    fn encode(&self) -> String;
    /// The entry of a line, if the line is whole and its checksum right.
    fn decode(line: &str) -> Option<Self>;
}

impl Entry for SweepPoint {
    const UNIT: &'static str = "points";
    fn index(&self) -> usize {
        self.index
    }
    fn encode(&self) -> String {
        encode(self)
    }
    fn decode(line: &str) -> Option<Self> {
        decode(line)
    }
}

/// A journal line being built: a tag, then fields; floats as the hex digits of their bits,
/// strings hex-encoded.
pub struct Line(String);

impl Line {
    /// A line starting with `tag`.
    pub fn new(tag: &str) -> Self {
        Line(tag.to_string())
    }
    /// Appends a float, exact to the bit.
    pub fn f(&mut self, x: f64) -> &mut Self {
        push_f(&mut self.0, x);
        self
    }
    /// Appends an unsigned integer.
    pub fn u(&mut self, n: u64) -> &mut Self {
        use std::fmt::Write as _;
        let _ = write!(self.0, " {n}");
        self
    }
    /// Appends an optional unsigned integer (`-` for none).
    pub fn opt(&mut self, n: Option<usize>) -> &mut Self {
        match n {
            Some(n) => self.u(n as u64),
            None => self.word("-"),
        }
    }
    /// Appends a string (hex-encoded).
    pub fn s(&mut self, text: &str) -> &mut Self {
        self.word(&hex_str(text))
    }
    /// Appends a word (no spaces in it).
    pub fn word(&mut self, w: &str) -> &mut Self {
        self.0.push(' ');
        self.0.push_str(w);
        self
    }
    /// Appends the work counters.
    pub fn stats(&mut self, st: &Stats) -> &mut Self {
        self.u(st.rhs_evals).u(st.accepted).u(st.rejected)
    }
    /// The sealed line.
    pub fn seal(&mut self) -> String {
        let mut s = std::mem::take(&mut self.0);
        seal(&mut s);
        s
    }
}

/// The fields of a sealed journal line, read in the order [`Line`] wrote them.
pub struct Tokens<'a>(std::str::Split<'a, char>);

impl<'a> Tokens<'a> {
    /// The fields of `line` after its tag `tag`, if its checksum is right.
    pub fn open(line: &'a str, tag: &str) -> Option<Self> {
        let mut t = unseal(line)?.split(' ');
        (t.next()? == tag).then_some(Tokens(t))
    }
    /// The next word.
    pub fn word(&mut self) -> Option<&'a str> {
        self.0.next()
    }
    /// The next float.
    pub fn f(&mut self) -> Option<f64> {
        f(self.0.next())
    }
    /// The next unsigned integer.
    pub fn u(&mut self) -> Option<u64> {
        u(self.0.next())
    }
    /// The next index or count.
    pub fn n(&mut self) -> Option<usize> {
        usize::try_from(self.u()?).ok()
    }
    /// The next optional integer (`-` for none).
    pub fn opt(&mut self) -> Option<Option<usize>> {
        match self.0.next()? {
            "-" => Some(None),
            w => w.parse().ok().map(Some),
        }
    }
    /// The next string.
    pub fn s(&mut self) -> Option<String> {
        unhex_str(self.0.next()?)
    }
    /// The next work counters.
    pub fn stats(&mut self) -> Option<Stats> {
        Some(Stats {
            rhs_evals: self.u()?,
            accepted: self.u()?,
            rejected: self.u()?,
        })
    }
    /// `Some(())` when every field was read.
    pub fn end(&mut self) -> Option<()> {
        self.0.next().is_none().then_some(())
    }
}

/// The FNV-1a 64-bit hash of `parts` (each followed by a 0 byte), as 16 hex digits: the
/// identity of a config (not a cryptographic hash; it tells runs of different configs apart).
pub fn config_hash<'a>(parts: impl IntoIterator<Item = &'a str>) -> String {
    let mut h = Fnv::new();
    h.write(b"yawdyn-config-1\0");
    for p in parts {
        h.write(p.as_bytes());
        h.write(&[0]);
    }
    format!("{:016x}", h.0)
}

struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// Appends ` #` and the checksum of `line`.
fn seal(line: &mut String) {
    let mut h = Fnv::new();
    h.write(line.as_bytes());
    let sum = h.0;
    line.push_str(&format!(" #{sum:016x}"));
}

/// The body of a sealed line whose checksum is right.
fn unseal(line: &str) -> Option<&str> {
    let (body, sum) = line.rsplit_once(" #")?;
    let mut h = Fnv::new();
    h.write(body.as_bytes());
    (sum.len() == 16 && u64::from_str_radix(sum, 16).ok()? == h.0).then_some(body)
}

fn hex_str(s: &str) -> String {
    if s.is_empty() {
        return "-".into();
    }
    s.bytes().map(|b| format!("{b:02x}")).collect()
}

fn unhex_str(s: &str) -> Option<String> {
    if s == "-" {
        return Some(String::new());
    }
    if !s.len().is_multiple_of(2) {
        return None;
    }
    let bytes = (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(s.get(i..i + 2)?, 16).ok())
        .collect::<Option<Vec<u8>>>()?;
    String::from_utf8(bytes).ok()
}

fn push_f(out: &mut String, x: f64) {
    use std::fmt::Write as _;
    // Into the line itself: no temporary string per float (a point has hundreds).
    let _ = write!(out, " {:016x}", x.to_bits());
}

/// The journal line of `p` (without its line break).
pub fn encode(p: &SweepPoint) -> String {
    let mut s = format!("P {} {}", p.direction.name(), p.index);
    push_f(&mut s, p.param);
    push_f(&mut s, p.x0[0]);
    push_f(&mut s, p.x0[1]);
    let st = &p.result.stats;
    s.push_str(&format!(
        " {} {} {}",
        st.rhs_evals, st.accepted, st.rejected
    ));
    match &p.result.outcome {
        Ok(r) => {
            let Response {
                poincare,
                amplitude,
                mean,
                max_abs_ydot,
                periodicity,
                final_state,
                lyapunov,
            } = r;
            s.push_str(&format!(" ok {}", periodicity.period().unwrap_or(0)));
            for x in [
                *amplitude,
                *mean,
                *max_abs_ydot,
                final_state[0],
                final_state[1],
            ] {
                push_f(&mut s, x);
            }
            s.reserve(17 * 2 * poincare.len() + 128);
            s.push_str(&format!(" {}", poincare.len()));
            for q in poincare {
                push_f(&mut s, q[0]);
                push_f(&mut s, q[1]);
            }
            match lyapunov {
                None => s.push_str(" -"),
                Some(e) => {
                    s.push_str(" L");
                    for x in [
                        e.lambda[0],
                        e.lambda[1],
                        e.stderr[0],
                        e.stderr[1],
                        e.sum_error,
                    ] {
                        push_f(&mut s, x);
                    }
                }
            }
        }
        Err(e) => match e {
            PointError::Model(m) => s.push_str(&format!(" model {}", hex_str(&m.to_string()))),
            PointError::NotRun => s.push_str(" notrun"),
            PointError::Integration(ie) => encode_integration(&mut s, ie),
            PointError::Lyapunov(le) => match le {
                LyapunovError::InvalidOption(m) => {
                    s.push_str(&format!(" lyapunov-invalid {}", hex_str(m)))
                }
                LyapunovError::TangentOverflow { t } => {
                    s.push_str(" lyapunov-overflow");
                    push_f(&mut s, *t);
                }
                LyapunovError::TangentCollapse { t, j, r } => {
                    s.push_str(&format!(" lyapunov-collapse {j}"));
                    push_f(&mut s, *t);
                    push_f(&mut s, *r);
                }
                LyapunovError::Integration(ie) => {
                    s.push_str(" lyapunov");
                    encode_integration(&mut s, ie);
                }
            },
        },
    }
    seal(&mut s);
    s
}

fn encode_integration(s: &mut String, ie: &IntegrationError) {
    match ie {
        IntegrationError::StepSizeUnderflow { t, h } => {
            s.push_str(" underflow");
            push_f(s, *t);
            push_f(s, *h);
        }
        IntegrationError::MaxStepsExceeded { t, h, max_steps } => {
            s.push_str(" maxsteps");
            push_f(s, *t);
            push_f(s, *h);
            s.push_str(&format!(" {max_steps}"));
        }
        IntegrationError::Diverged { t, norm, bound } => {
            s.push_str(" diverged");
            push_f(s, *t);
            push_f(s, *norm);
            push_f(s, *bound);
        }
        IntegrationError::InvalidOption(m) => s.push_str(&format!(" invalid {}", hex_str(m))),
    }
}

fn f(tok: Option<&str>) -> Option<f64> {
    let tok = tok?;
    (tok.len() == 16)
        .then(|| u64::from_str_radix(tok, 16).ok().map(f64::from_bits))
        .flatten()
}

fn u(tok: Option<&str>) -> Option<u64> {
    tok?.parse().ok()
}

/// The integration error of tag `tag` and the tokens after it.
fn decode_integration<'a>(
    tag: &str,
    next: &mut impl FnMut() -> Option<&'a str>,
) -> Option<IntegrationError> {
    Some(match tag {
        "underflow" => IntegrationError::StepSizeUnderflow {
            t: f(next())?,
            h: f(next())?,
        },
        "maxsteps" => IntegrationError::MaxStepsExceeded {
            t: f(next())?,
            h: f(next())?,
            max_steps: u(next())?,
        },
        "diverged" => IntegrationError::Diverged {
            t: f(next())?,
            norm: f(next())?,
            bound: f(next())?,
        },
        "invalid" => IntegrationError::InvalidOption(unhex_str(next()?)?),
        _ => return None,
    })
}

/// The point of a journal line, if the line is whole and its checksum right.
pub fn decode(line: &str) -> Option<SweepPoint> {
    let body = unseal(line)?;
    let mut t = body.split(' ');
    let mut next = || t.next();
    if next()? != "P" {
        return None;
    }
    let direction = match next()? {
        "independent" => Direction::Independent,
        "forward" => Direction::Forward,
        "backward" => Direction::Backward,
        _ => return None,
    };
    let index = u(next())? as usize;
    let param = f(next())?;
    let x0 = State::<2>::new(f(next())?, f(next())?);
    let stats = Stats {
        rhs_evals: u(next())?,
        accepted: u(next())?,
        rejected: u(next())?,
    };
    let outcome = match next()? {
        "ok" => {
            let period = u(next())? as usize;
            let (amplitude, mean, max_abs_ydot) = (f(next())?, f(next())?, f(next())?);
            let final_state = State::<2>::new(f(next())?, f(next())?);
            let n = u(next())? as usize;
            let mut poincare = Vec::with_capacity(n.min(1 << 20));
            for _ in 0..n {
                poincare.push([f(next())?, f(next())?]);
            }
            let lyapunov = match next()? {
                "-" => None,
                "L" => Some(Exponents {
                    lambda: [f(next())?, f(next())?],
                    stderr: [f(next())?, f(next())?],
                    sum_error: f(next())?,
                }),
                _ => return None,
            };
            Ok(Response {
                poincare,
                amplitude,
                mean,
                max_abs_ydot,
                periodicity: if period == 0 {
                    Periodicity::NotPeriodic
                } else {
                    Periodicity::Periodic(period)
                },
                final_state,
                lyapunov,
            })
        }
        "model" => Err(ModelError::Message(unhex_str(next()?)?).into()),
        "notrun" => Err(PointError::NotRun),
        "lyapunov-invalid" => Err(PointError::Lyapunov(LyapunovError::InvalidOption(
            unhex_str(next()?)?,
        ))),
        "lyapunov-overflow" => Err(PointError::Lyapunov(LyapunovError::TangentOverflow {
            t: f(next())?,
        })),
        "lyapunov-collapse" => {
            let j = u(next())? as usize;
            Err(PointError::Lyapunov(LyapunovError::TangentCollapse {
                j,
                t: f(next())?,
                r: f(next())?,
            }))
        }
        "lyapunov" => {
            let tag = next()?;
            Err(PointError::Lyapunov(LyapunovError::Integration(
                decode_integration(tag, &mut next)?,
            )))
        }
        tag => Err(PointError::Integration(decode_integration(tag, &mut next)?)),
    };
    if next().is_some() {
        return None;
    }
    Some(SweepPoint {
        index,
        param,
        direction,
        x0,
        result: PointResult { stats, outcome },
    })
}

/// A journal read back.
#[derive(Debug, Clone)]
pub struct Contents<E = SweepPoint> {
    /// The header.
    pub identity: Identity,
    /// The entries, in the order they were written.
    pub points: Vec<E>,
    /// The length in bytes of the whole lines (the header and the points).
    pub valid_len: u64,
    /// Whether a torn last line was found (and is not in `points`).
    pub torn: bool,
}

/// Reads the journal at `path`: the header, the points of its whole lines, and whether a torn
/// last line (from a process killed while writing it) was dropped. A bad header or a bad line
/// before the last is an error.
pub fn read<E: Entry>(path: &Path) -> Result<Contents<E>, OutputError> {
    let bytes = std::fs::read(path).map_err(|e| OutputError::io(path, e))?;
    let fmt = |message: String| OutputError::Format {
        path: path.to_path_buf(),
        message,
    };
    let mut lines = Vec::new();
    let mut start = 0;
    while let Some(k) = bytes[start..].iter().position(|&b| b == b'\n') {
        lines.push((start, start + k));
        start += k + 1;
    }
    let mut torn = start < bytes.len();
    let Some(&(h0, h1)) = lines.first() else {
        return Err(fmt(
            "no journal header (the run stopped before it started)".into()
        ));
    };
    let identity = std::str::from_utf8(&bytes[h0..h1])
        .ok()
        .and_then(Identity::parse_header)
        .ok_or_else(|| fmt("not a yawdyn journal (bad header line)".into()))?;
    let mut points = Vec::new();
    let mut valid_len = (h1 + 1) as u64;
    let last = lines.len() - 1;
    for (k, &(a, b)) in lines.iter().enumerate().skip(1) {
        match std::str::from_utf8(&bytes[a..b]).ok().and_then(E::decode) {
            Some(p) => {
                points.push(p);
                valid_len = (b + 1) as u64;
            }
            None if k == last => torn = true,
            None => return Err(fmt(format!("line {} is corrupt", k + 1))),
        }
    }
    Ok(Contents {
        identity,
        points,
        valid_len,
        torn,
    })
}

/// A journal being written (see the module docs). Callers that record from worker threads
/// hold it behind a lock.
pub struct Journal {
    path: PathBuf,
    file: BufWriter<File>,
    error: Option<OutputError>,
    last_sync: Instant,
    lines: u64,
    fault_after: Option<u64>,
}

impl Journal {
    /// Creates (truncates) the journal at `path` with the header of `identity`, synced.
    pub fn create(path: &Path, identity: &Identity) -> Result<Self, OutputError> {
        let err = |e| OutputError::io(path, e);
        let file = File::create(path).map_err(err)?;
        let mut j = Self::with_file(path, file);
        writeln!(j.file, "{}", identity.header())
            .and_then(|()| j.file.flush())
            .and_then(|()| j.file.get_ref().sync_data())
            .map_err(err)?;
        Ok(j)
    }

    /// Opens the journal at `path` to append after its first `valid_len` bytes (a torn last line
    /// beyond them is cut off).
    pub fn resume(path: &Path, valid_len: u64) -> Result<Self, OutputError> {
        let err = |e| OutputError::io(path, e);
        let file = OpenOptions::new().write(true).open(path).map_err(err)?;
        file.set_len(valid_len).map_err(err)?;
        file.sync_data().map_err(err)?;
        let mut file = file;
        io::Seek::seek(&mut file, io::SeekFrom::End(0)).map_err(err)?;
        Ok(Self::with_file(path, file))
    }

    fn with_file(path: &Path, file: File) -> Self {
        let fault_after = if cfg!(debug_assertions) {
            std::env::var("YAWDYN_FAULT_WRITE_AFTER")
                .ok()
                .and_then(|v| v.parse().ok())
        } else {
            None
        };
        Self {
            path: path.to_path_buf(),
            file: BufWriter::new(file),
            error: None,
            last_sync: Instant::now(),
            lines: 0,
            fault_after,
        }
    }

    /// Appends the line of `p` and flushes it (synced to disk when the last sync is older than
    /// [`SYNC_INTERVAL`]). The first error is kept ([`Journal::error`]) and later points are
    /// dropped.
    pub fn append<E: Entry>(&mut self, p: &E) {
        if self.error.is_some() {
            return;
        }
        let mut line = p.encode();
        line.push('\n');
        let res = if self.fault_after.is_some_and(|n| self.lines >= n) {
            // The injected fault: half a line reaches the file, then the disk is "full".
            let half = &line.as_bytes()[..line.len() / 2];
            self.file
                .write_all(half)
                .and_then(|()| self.file.flush())
                .and(Err(io::Error::other(
                    "injected write fault (YAWDYN_FAULT_WRITE_AFTER)",
                )))
        } else {
            self.file
                .write_all(line.as_bytes())
                .and_then(|()| self.file.flush())
        };
        let res = res.and_then(|()| {
            if self.last_sync.elapsed() >= SYNC_INTERVAL {
                self.last_sync = Instant::now();
                self.file.get_ref().sync_data()
            } else {
                Ok(())
            }
        });
        self.lines += 1;
        if let Err(e) = res {
            self.error = Some(OutputError::io(&self.path, e));
        }
    }

    /// The first write error, if any.
    pub fn error(&self) -> Option<&OutputError> {
        self.error.as_ref()
    }

    /// Flushes and syncs the journal (also after an error: what was written whole is kept).
    pub fn sync(&mut self) -> Result<(), OutputError> {
        self.file
            .flush()
            .and_then(|()| self.file.get_ref().sync_data())
            .map_err(|e| OutputError::io(&self.path, e))
    }

    /// Syncs and closes the journal; fails with the first write error, if any.
    pub fn finish(mut self) -> Result<(), OutputError> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.sync()
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id() -> Identity {
        Identity {
            version: "0.1.0 (git abc)".into(),
            config_hash: config_hash(["[sweep]\n", "sweep.points=3"]),
            kernel: "avx2x4".into(),
            grid: 10,
            range: (0, 10),
            mode: "independent".into(),
        }
    }

    fn points() -> Vec<SweepPoint> {
        let ok = SweepPoint {
            index: 3,
            param: 0.1 + 0.2,
            direction: Direction::Forward,
            x0: State::<2>::new(-0.0, 1e-300),
            result: PointResult {
                stats: Stats {
                    rhs_evals: 123,
                    accepted: 30,
                    rejected: 2,
                },
                outcome: Ok(Response {
                    poincare: vec![[1.5, -2.25], [f64::MIN_POSITIVE, 7.0]],
                    amplitude: 0.7,
                    mean: -1e-17,
                    max_abs_ydot: 3.0,
                    periodicity: Periodicity::Periodic(2),
                    final_state: State::<2>::new(0.3, -0.4),
                    lyapunov: None,
                }),
            },
        };
        let mut with_exponents = ok.clone();
        with_exponents.index = 4;
        with_exponents.result.outcome.as_mut().unwrap().lyapunov = Some(Exponents {
            lambda: [0.012, -0.062],
            stderr: [1e-3, f64::NAN],
            sum_error: -2.5e-12,
        });
        let mut v = vec![ok.clone(), with_exponents];
        let errs = [
            ModelError::Message("kp = -1, must be > 0, \"quoted\"".into()).into(),
            PointError::NotRun,
            PointError::Integration(IntegrationError::StepSizeUnderflow { t: 2.0, h: 1e-20 }),
            PointError::Integration(IntegrationError::MaxStepsExceeded {
                t: 5.0,
                h: 0.1,
                max_steps: 99,
            }),
            PointError::Integration(IntegrationError::Diverged {
                t: 1.0,
                norm: f64::NAN,
                bound: 1e6,
            }),
            PointError::Integration(IntegrationError::InvalidOption(String::new())),
            PointError::Lyapunov(LyapunovError::TangentOverflow { t: 3.5 }),
            PointError::Lyapunov(LyapunovError::TangentCollapse {
                t: 9.0,
                j: 2,
                r: 1e-9,
            }),
            PointError::Lyapunov(LyapunovError::InvalidOption("qr \"x\"".into())),
            PointError::Lyapunov(LyapunovError::Integration(IntegrationError::Diverged {
                t: 4.0,
                norm: f64::INFINITY,
                bound: 1e6,
            })),
        ];
        for (k, e) in errs.into_iter().enumerate() {
            let mut p = ok.clone();
            p.index = k;
            p.direction = Direction::Independent;
            p.result.outcome = Err(e);
            v.push(p);
        }
        let mut np = ok;
        np.result.outcome.as_mut().unwrap().periodicity = Periodicity::NotPeriodic;
        np.result.outcome.as_mut().unwrap().poincare.clear();
        np.direction = Direction::Backward;
        v.push(np);
        v
    }

    /// Equality to the bit (NaN included).
    fn same(a: &SweepPoint, b: &SweepPoint) -> bool {
        encode(a) == encode(b) && format!("{a:?}") == format!("{b:?}")
    }

    #[test]
    fn every_point_reads_back_to_the_bit() {
        for p in points() {
            let line = encode(&p);
            let q = decode(&line).unwrap_or_else(|| panic!("{line}"));
            assert!(same(&p, &q), "{p:?}\n{q:?}");
        }
    }

    #[test]
    fn a_changed_or_cut_line_is_refused() {
        let line = encode(&points()[0]);
        for cut in [1, line.len() / 2, line.len() - 1] {
            assert!(decode(&line[..cut]).is_none(), "{}", &line[..cut]);
        }
        let flipped = line.replacen("P forward 3", "P forward 4", 1);
        assert!(decode(&flipped).is_none());
    }

    #[test]
    fn journal_round_trip_drops_a_torn_last_line_and_resumes_after_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(JOURNAL_FILE);
        let pts = points();
        let mut j = Journal::create(&path, &id()).unwrap();
        for p in &pts[..3] {
            j.append(p);
        }
        j.finish().unwrap();
        let whole = std::fs::read(&path).unwrap();
        // A torn last line: half of the next point's line.
        let mut torn = whole.clone();
        let next = encode(&pts[3]);
        torn.extend_from_slice(&next.as_bytes()[..next.len() / 2]);
        std::fs::write(&path, &torn).unwrap();
        let c = read::<SweepPoint>(&path).unwrap();
        assert_eq!(c.identity, id());
        assert!(c.torn);
        assert_eq!(c.points.len(), 3);
        assert_eq!(c.valid_len, whole.len() as u64);
        let mut j = Journal::resume(&path, c.valid_len).unwrap();
        for p in &pts[3..] {
            j.append(p);
        }
        j.finish().unwrap();
        let c = read::<SweepPoint>(&path).unwrap();
        assert!(!c.torn);
        assert_eq!(c.points.len(), pts.len());
        for (a, b) in pts.iter().zip(&c.points) {
            assert!(same(a, b));
        }
        // A whole line with a bad checksum at the end is torn too; before the end it is an
        // error naming the line.
        let mut text = std::fs::read_to_string(&path).unwrap();
        text.push_str("P forward 1 junk #0000000000000000\n");
        std::fs::write(&path, &text).unwrap();
        assert!(read::<SweepPoint>(&path).unwrap().torn);
        text.push_str(&encode(&pts[0]));
        text.push('\n');
        std::fs::write(&path, &text).unwrap();
        let e = read::<SweepPoint>(&path).unwrap_err().to_string();
        assert!(e.contains("corrupt"), "{e}");
        std::fs::write(&path, "").unwrap();
        assert!(read::<SweepPoint>(&path).is_err());
    }

    #[test]
    fn identities_name_what_differs() {
        let a = id();
        assert_eq!(a.mismatch(&a), None);
        let mut b = a.clone();
        b.kernel = "sse2x2".into();
        let m = a.mismatch(&b).unwrap();
        assert!(
            m.contains("kernel") && m.contains("avx2x4") && m.contains("sse2x2"),
            "{m}"
        );
        let mut c = a.clone();
        c.config_hash = config_hash(["[sweep]\n"]);
        assert!(a.mismatch(&c).unwrap().contains("config"));
        assert_ne!(config_hash(["ab", "c"]), config_hash(["a", "bc"]));
    }
}
