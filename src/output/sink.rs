//! A table streamed while a run works: whole rows appended to `NAME.partial` and flushed, so an
//! interrupted run leaves every finished row on disk; [`RowSink::finish`] then writes the
//! complete, ordered file atomically and removes the partial one.

use super::{OutputError, write_atomic};
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Suffix of the files written while a run works.
pub const PARTIAL_SUFFIX: &str = ".partial";

/// One streamed table (see the module docs). Not shared between threads by itself: callers
/// that record from worker threads hold it behind a lock.
pub struct RowSink {
    path: PathBuf,
    partial: PathBuf,
    file: BufWriter<File>,
    error: Option<OutputError>,
}

impl RowSink {
    /// Creates (truncates) `path.partial` with the header line `header` (without line break).
    pub fn create(path: &Path, header: &str) -> Result<Self, OutputError> {
        let partial = partial_path(path);
        let err = |e| OutputError::io(&partial, e);
        let mut file = BufWriter::new(File::create(&partial).map_err(err)?);
        writeln!(file, "{header}")
            .and_then(|_| file.flush())
            .map_err(err)?;
        Ok(Self {
            path: path.to_path_buf(),
            partial,
            file,
            error: None,
        })
    }

    /// Appends `rows` (whole lines, each with its line break) and flushes. The first error is
    /// kept, reported by [`RowSink::finish`], and later rows are dropped.
    pub fn append(&mut self, rows: &str) {
        if self.error.is_some() || rows.is_empty() {
            return;
        }
        if let Err(e) = self
            .file
            .write_all(rows.as_bytes())
            .and_then(|_| self.file.flush())
        {
            self.error = Some(OutputError::io(&self.partial, e));
        }
    }

    /// Whether an append failed.
    pub fn failed(&self) -> bool {
        self.error.is_some()
    }

    /// Makes the partial file the final one: flushed, synced and renamed over `path` (the
    /// directory synced), for a table whose rows arrived in their final order. Fails with the
    /// first append error, if any (the partial file is then kept).
    pub fn finish_in_place(self) -> Result<(), OutputError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        let err = |e| OutputError::io(&self.path, e);
        let file = self.file.into_inner().map_err(|e| err(e.into_error()))?;
        file.sync_all().map_err(err)?;
        drop(file);
        fs::rename(&self.partial, &self.path).map_err(err)?;
        super::sync_dir(super::parent_dir(&self.path)).map_err(err)
    }

    /// Writes the final file with `contents` atomically and removes the partial file; fails
    /// with the first append error, if any (the partial file is then kept).
    pub fn finish(self, contents: &[u8]) -> Result<(), OutputError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        drop(self.file);
        write_atomic(&self.path, contents)?;
        let _ = fs::remove_file(&self.partial);
        Ok(())
    }
}

/// `path.partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(PARTIAL_SUFFIX);
    PathBuf::from(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_on_disk_as_they_arrive_and_the_final_file_replaces_them() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        let mut s = RowSink::create(&p, "a,b").unwrap();
        s.append("1.0,2.0\n");
        assert_eq!(
            fs::read_to_string(dir.path().join("t.csv.partial")).unwrap(),
            "a,b\n1.0,2.0\n"
        );
        assert!(!s.failed());
        s.finish(b"a,b\n0.5,1.0\n1.0,2.0\n").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "a,b\n0.5,1.0\n1.0,2.0\n");
        assert!(!dir.path().join("t.csv.partial").exists());
        assert!(RowSink::create(&dir.path().join("no").join("t.csv"), "a").is_err());
    }
}
