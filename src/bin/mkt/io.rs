//! File reading and writing for the CLI, and its error type.
//!
//! - Inputs are read whole, after a size check against [`mkt_gmm::import::MAX_INPUT_BYTES`],
//!   so an oversized file is refused before anything is read.
//! - Outputs are written to a temporary file in the target's folder and renamed into place, so
//!   a failure never leaves a partial output file. The temporary file is made readable by all
//!   (0644, [`OUTPUT_MODE`]) before the rename: `tempfile` creates it 0600, which would leave
//!   every export private to its writer.
//! - Exit codes: 0 success, 2 bad input (one line on stderr naming the file, the place and a
//!   fix), 1 internal failure.

use std::fmt::Display;
use std::io::Write;
use std::path::{Path, PathBuf};

use mkt_gmm::demos::DemoSet;
use mkt_gmm::import::{import_bytes_with, RtdeOptions, MAX_INPUT_BYTES};
use mkt_gmm::model::Model;

/// Unix permissions of every output file: read-write for the owner, readable by all.
pub const OUTPUT_MODE: u32 = 0o644;

/// A failed command: what to print and which exit code to use.
#[derive(Debug)]
pub enum CliError {
    /// The user's input is wrong (exit code 2).
    BadInput(String),
    /// Something failed that is not the user's input (exit code 1).
    Internal(String),
}

impl CliError {
    /// A bad-input error from anything displayable.
    pub fn bad(e: impl Display) -> Self {
        Self::BadInput(e.to_string())
    }

    /// The process exit code.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::BadInput(_) => 2,
            Self::Internal(_) => 1,
        }
    }
}

impl Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::BadInput(m) => write!(f, "error: {m}"),
            Self::Internal(m) => write!(f, "internal error: {m}"),
        }
    }
}

/// Result of a CLI step.
pub type CliResult<T> = Result<T, CliError>;

/// Reads a whole input file, refusing one over the importers' size limit before reading it.
pub fn read_input(path: &Path) -> CliResult<Vec<u8>> {
    let shown = path.display();
    let meta = std::fs::metadata(path).map_err(|e| CliError::BadInput(format!("{shown}: cannot read it ({e}); check the path")))?;
    if meta.is_dir() {
        return Err(CliError::BadInput(format!("{shown}: is a folder; give a file")));
    }
    if meta.len() > MAX_INPUT_BYTES as u64 {
        return Err(CliError::BadInput(format!(
            "{shown}: {} bytes is over the {MAX_INPUT_BYTES}-byte input limit; split or resample the data",
            meta.len()
        )));
    }
    std::fs::read(path).map_err(|e| CliError::BadInput(format!("{shown}: cannot read it ({e})")))
}

/// Reads a UTF-8 text input file.
pub fn read_text(path: &Path) -> CliResult<String> {
    String::from_utf8(read_input(path)?).map_err(|e| CliError::BadInput(format!("{}: not UTF-8 text ({e})", path.display())))
}

/// Reads one or more demonstration files into one set (several CSV files make one set).
pub fn read_demos(paths: &[PathBuf]) -> CliResult<DemoSet> {
    read_demos_with(paths, &RtdeOptions::default())
}

/// [`read_demos`], with the robot and TCP of joint-only RTDE recordings (several recordings
/// are several demonstrations).
pub fn read_demos_with(paths: &[PathBuf], rtde: &RtdeOptions) -> CliResult<DemoSet> {
    let mut sets = Vec::with_capacity(paths.len());
    for p in paths {
        let bytes = read_input(p)?;
        sets.push(import_bytes_with(&p.display().to_string(), &bytes, rtde).map_err(CliError::bad)?);
    }
    let name = sets.first().map(|s| s.name.clone()).unwrap_or_default();
    if sets.len() == 1 {
        return Ok(sets.pop().expect("one set"));
    }
    DemoSet::concat(name, sets)
        .map_err(|e| CliError::BadInput(format!("{}: {e}", paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "))))
}

/// Reads a model JSON file.
pub fn read_model(path: &Path) -> CliResult<Model> {
    Model::from_json(&read_text(path)?).map_err(|e| CliError::BadInput(format!("{}: {e}", path.display())))
}

/// Writes `contents` to `path` atomically (temporary file, then rename), or to stdout for `None`.
pub fn write_output(path: Option<&Path>, contents: &str) -> CliResult<()> {
    match path {
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(contents.as_bytes()).and_then(|()| out.flush()).map_err(|e| CliError::Internal(format!("stdout: {e}")))
        }
        Some(path) => write_atomic(path, contents.as_bytes()),
    }
}

/// Writes bytes to `path` through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> CliResult<()> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes)?;
    file.commit()
}

/// An output file written in pieces to a temporary file in the target's folder and renamed
/// into place by [`AtomicFile::commit`]; dropped without a commit, it leaves nothing behind.
pub struct AtomicFile {
    path: PathBuf,
    tmp: std::io::BufWriter<tempfile::NamedTempFile>,
}

impl AtomicFile {
    /// Starts writing `path`.
    pub fn create(path: &Path) -> CliResult<Self> {
        let shown = path.display();
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| {
            CliError::BadInput(format!("{shown}: cannot write in {} ({e}); check the folder exists and is writable", dir.display()))
        })?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            tmp.as_file()
                .set_permissions(std::fs::Permissions::from_mode(OUTPUT_MODE))
                .map_err(|e| CliError::Internal(format!("{shown}: cannot set its permissions ({e})")))?;
        }
        Ok(Self { path: path.to_path_buf(), tmp: std::io::BufWriter::with_capacity(1 << 20, tmp) })
    }

    /// Appends bytes.
    pub fn write_all(&mut self, bytes: &[u8]) -> CliResult<()> {
        self.tmp.write_all(bytes).map_err(|e| CliError::Internal(format!("{}: write failed ({e})", self.path.display())))
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(self) -> CliResult<()> {
        let shown = self.path.display().to_string();
        let tmp = self.tmp.into_inner().map_err(|e| CliError::Internal(format!("{shown}: write failed ({})", e.error())))?;
        tmp.as_file().sync_all().map_err(|e| CliError::Internal(format!("{shown}: write failed ({e})")))?;
        tmp.persist(&self.path).map_err(|e| CliError::BadInput(format!("{shown}: cannot replace it ({})", e.error)))?;
        Ok(())
    }
}

/// Serialises a value as pretty JSON, followed by a newline (small, human-read documents).
#[allow(dead_code)] // not used by `fit`/`reproduce`; kept for the other subcommands
pub fn to_json_line<T: serde::Serialize>(value: &T) -> CliResult<String> {
    serde_json::to_string_pretty(value).map(|s| s + "\n").map_err(|e| CliError::Internal(format!("JSON output: {e}")))
}

/// Serialises a value as compact JSON, followed by a newline (large, machine-read documents
/// such as trajectories).
pub fn to_compact_json_line<T: serde::Serialize>(value: &T) -> CliResult<String> {
    serde_json::to_string(value).map(|s| s + "\n").map_err(|e| CliError::Internal(format!("JSON output: {e}")))
}

/// Refuses output files that would destroy an input or each other, or that are not regular
/// files, before anything is computed or written: each of `outputs` (`(flag, path)`) must not
/// be one of `inputs` nor another output (the same file by device and inode when both exist,
/// by the resolved folder and name otherwise), and must not exist as anything but a regular
/// file (a symbolic link, a FIFO, a device, a socket or a folder would be replaced by the
/// atomic rename: as root, `--out /dev/full` replaced the device).
///
/// # Errors
/// [`CliError::BadInput`] naming the flags and the fix.
pub fn check_output_files(outputs: &[(&str, PathBuf)], inputs: &[(&str, &Path)]) -> CliResult<()> {
    for (i, (flag, out)) in outputs.iter().enumerate() {
        let shown = out.display();
        if let Ok(meta) = std::fs::symlink_metadata(out) {
            if let Some(kind) = special_kind(&meta) {
                return Err(CliError::BadInput(format!(
                    "{flag} {shown}: is {kind}, not a regular file, and writing would replace it by one; give the path of a regular file (or leave out --out and redirect stdout)"
                )));
            }
        }
        for (in_flag, input) in inputs {
            if same_file(out, input) {
                return Err(CliError::BadInput(format!(
                    "{flag} {shown}: is the input given by {in_flag}, and writing would replace it; give another output file"
                )));
            }
        }
        for (other_flag, other) in &outputs[..i] {
            if same_file(out, other) {
                return Err(CliError::BadInput(format!(
                    "{flag} and {other_flag} name the same file {shown}; give the sidecar (--meta) another name"
                )));
            }
        }
    }
    Ok(())
}

/// What a file that is not a regular file is, for a message (`None` for a regular file).
fn special_kind(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_symlink() {
        return Some("a symbolic link");
    }
    if t.is_dir() {
        return Some("a folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if t.is_char_device() || t.is_block_device() {
            return Some("a device");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("a special file")
}

/// True when `a` and `b` name the same file: the same device and inode when both exist (so a
/// hard link or another spelling is found), else the same resolved folder and name.
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return ma.dev() == mb.dev() && ma.ino() == mb.ino();
        }
    }
    let resolved = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = p.canonicalize() {
            return Some(c);
        }
        let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Some(dir.canonicalize().ok()?.join(p.file_name()?))
    };
    match (resolved(a), resolved(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}
