//! Reading inputs, writing outputs (atomically) and naming files in reports.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use stlc::diagnostics::{codes, Diagnostic, Source};
use stlc::syntax::MAX_SOURCE_BYTES;

use super::context::{Context, EXIT_ERROR};

fn io_error(what: &str, path: &str, e: &std::io::Error) -> Diagnostic {
    Diagnostic::unlocated(codes::IO, format!("cannot {what} `{path}`: {e}"))
}

/// Read a source file (or standard input for `-`), reading no more than one byte
/// past the source limit, so the checker can refuse an oversized file (E0008).
/// Traces are streamed instead (see `monitor`).
pub fn read_input(path: &str) -> Result<Vec<u8>, Diagnostic> {
    let limit = MAX_SOURCE_BYTES as u64 + 1;
    let mut buf = Vec::new();
    let result = if path == "-" { std::io::stdin().take(limit).read_to_end(&mut buf) } else { std::fs::File::open(path).and_then(|f| f.take(limit).read_to_end(&mut buf)) };
    result.map(|_| buf).map_err(|e| io_error("read", path, &e))
}

/// The name of a file in reports: relative to the repository root (the nearest
/// directory above the working directory with a `.git`), else as given.
pub fn report_path(path: &str) -> String {
    if path == "-" {
        return "<stdin>".to_string();
    }
    let Ok(cwd) = std::env::current_dir() else {
        return path.to_string();
    };
    let abs: PathBuf = if Path::new(path).is_absolute() { PathBuf::from(path) } else { cwd.join(path) };
    let abs = abs.canonicalize().unwrap_or(abs);
    let root = cwd.ancestors().find(|d| d.join(".git").exists()).map(Path::to_path_buf).unwrap_or(cwd);
    let root = root.canonicalize().unwrap_or(root);
    match abs.strip_prefix(&root) {
        Ok(rel) => rel.to_string_lossy().replace('\\', "/"),
        Err(_) => path.to_string(),
    }
}

/// Write `text` to standard output. A reader that stops early (`| head`) is not
/// an error.
pub fn print(text: &str) -> Result<(), Diagnostic> {
    match std::io::stdout().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(io_error("write", "standard output", &e)),
        _ => Ok(()),
    }
}

/// A file being written: its content goes to a temporary file beside it, which
/// replaces the target only when complete.
struct Staged {
    target: PathBuf,
    temp: PathBuf,
}

impl Staged {
    fn new(path: &str, text: &str) -> Result<Staged, Diagnostic> {
        let target = PathBuf::from(path);
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let temp = target.with_file_name(format!(".{name}.stlc-{}.tmp", std::process::id()));
        let written = std::fs::File::create(&temp).and_then(|mut f| {
            f.write_all(text.as_bytes())?;
            keep_owner_and_mode(&f, &target)?;
            f.sync_all()
        });
        match written {
            Ok(()) => Ok(Staged { target, temp }),
            Err(e) => {
                let _ = std::fs::remove_file(&temp);
                Err(io_error("write", path, &e))
            }
        }
    }

    fn discard(self) {
        let _ = std::fs::remove_file(&self.temp);
    }
}

/// A file that replaces `target` by renaming gets `target`'s permissions, and
/// its owner and group where this process may give them (a user may set the
/// group to one of theirs; only root the owner): a rename must not turn a
/// 0664 file into 0644, nor hand a shared file to whoever formatted it.
fn keep_owner_and_mode(file: &std::fs::File, target: &std::path::Path) -> std::io::Result<()> {
    let Ok(old) = std::fs::metadata(target) else {
        // A new file: the umask decides, as for any file created.
        return Ok(());
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let _ = std::os::unix::fs::fchown(file, Some(old.uid()), Some(old.gid())).or_else(|_| std::os::unix::fs::fchown(file, None, Some(old.gid())));
    }
    file.set_permissions(old.permissions())
}

/// Where `path` really is: a symlink to a file is followed (renaming over the
/// link would replace the link, not the file); `None` for something that is not
/// a file and cannot be replaced by renaming (a pipe, `/dev/stdout`, a device),
/// which is written in place.
fn rename_target(path: &str) -> Option<PathBuf> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => Some(std::fs::canonicalize(path).unwrap_or_else(|_| PathBuf::from(path))),
        Ok(m) if !m.is_dir() => None,
        _ => Some(PathBuf::from(path)),
    }
}

/// Write every `(path, text)` or none: all are staged first, then renamed into
/// place; if a rename fails, the files already replaced get their old content
/// back. On failure no temporary file is left and no existing file is changed.
/// Targets that are not files (a pipe, `/dev/stdout`) are written in place.
pub fn write_files(files: &[(&str, &str)]) -> Result<(), Diagnostic> {
    let mut staged = Vec::new();
    for (path, text) in files {
        let Some(target) = rename_target(path) else {
            std::fs::write(path, text).map_err(|e| io_error("write", path, &e))?;
            continue;
        };
        let path = &target.to_string_lossy().into_owned();
        match Staged::new(path, text) {
            Ok(s) => staged.push(s),
            Err(d) => {
                staged.into_iter().for_each(Staged::discard);
                return Err(d);
            }
        }
    }
    // Old contents of the files replaced so far, to restore on a failed rename.
    let mut replaced: Vec<(PathBuf, Option<Vec<u8>>)> = Vec::new();
    let mut pending = staged.into_iter();
    while let Some(s) = pending.next() {
        // Only regular files are staged, so reading the old content cannot block.
        let old = std::fs::read(&s.target).ok();
        if let Err(e) = std::fs::rename(&s.temp, &s.target) {
            let path = s.target.display().to_string();
            s.discard();
            pending.for_each(Staged::discard);
            for (target, old) in replaced {
                match old {
                    Some(bytes) => drop(std::fs::write(&target, bytes)),
                    None => drop(std::fs::remove_file(&target)),
                }
            }
            return Err(io_error("write", &path, &e));
        }
        replaced.push((s.target, old));
    }
    Ok(())
}

/// Write `text` to `path` atomically, or to standard output for `None` or `-`.
pub fn write_output(path: Option<&str>, text: &str) -> Result<(), Diagnostic> {
    match path {
        None | Some("-") => print(text),
        Some(p) => write_files(&[(p, text)]),
    }
}

/// A `.stl` file read, parsed and checked without errors.
pub struct Loaded {
    /// The name used in reports.
    pub name: String,
    /// The file's bytes as read (for the build manifest's hash).
    pub bytes: Vec<u8>,
    pub source: String,
    pub file: stlc::syntax::ast::File,
    pub program: stlc::check::Program,
}

impl Loaded {
    /// The source the spans of this file's diagnostics point into.
    pub fn source(&self) -> Source<'_> {
        Source::file(&self.name, &self.source)
    }

    /// Report diagnostics about this file.
    pub fn fail(&self, ctx: &Context, diags: &[Diagnostic]) -> u8 {
        ctx.fail(diags, Some(&self.source()))
    }

    /// The spec `--spec` names, or the only one.
    pub fn spec(&self, ctx: &Context, wanted: Option<&str>) -> Result<&stlc::check::Spec, u8> {
        self.program.select_spec(wanted).map_err(|d| {
            // A wrong --spec is a usage error, whatever the code's class.
            ctx.report(&[d], None);
            EXIT_ERROR
        })
    }
}

/// Read and check `path`; on failure, report why and give the exit code.
pub fn load(ctx: &Context, path: &str) -> Result<Loaded, u8> {
    let bytes = read_input(path).map_err(|d| ctx.fail(&[d], None))?;
    let name = report_path(path);
    let analysis = stlc::driver::analyse(&bytes, &ctx.limits, false);
    if analysis.program().is_none() {
        return Err(ctx.fail(&analysis.diagnostics, Some(&Source::file(&name, &analysis.source))));
    }
    let stlc::driver::Analysis { source, checked, file, .. } = analysis;
    match (checked, file) {
        (Some(checked), Some(file)) => Ok(Loaded { name, bytes, source, file, program: checked.program }),
        _ => Err(ctx.fail(&[Diagnostic::unlocated(codes::INTERNAL, "a file without errors has no checked program")], None)),
    }
}

/// The file system the library's readers find and open logs through.
pub struct Disk;

impl stlc::logs::FileAccess for Disk {
    fn open(&self, path: &str) -> std::io::Result<Box<dyn stlc::logs::Input>> {
        Ok(Box::new(std::fs::File::open(path)?))
    }

    fn open_stream(&self, path: &str) -> std::io::Result<Box<dyn std::io::Read + Send>> {
        Ok(if path == "-" { Box::new(std::io::stdin()) } else { Box::new(std::fs::File::open(path)?) })
    }

    fn read_to_string(&self, path: &str) -> std::io::Result<String> {
        std::fs::read_to_string(path)
    }

    fn is_dir(&self, path: &str) -> bool {
        Path::new(path).is_dir()
    }

    fn file_len(&self, path: &str) -> Option<u64> {
        std::fs::metadata(path).ok().filter(std::fs::Metadata::is_file).map(|m| m.len())
    }

    fn read_dir(&self, path: &str) -> std::io::Result<Vec<String>> {
        std::fs::read_dir(path)?.map(|e| e.map(|e| e.path().to_string_lossy().into_owned())).collect()
    }
    fn is_link(&self, path: &str) -> bool {
        std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink())
    }
}

/// The message definitions of the `.msg` files under the `--msg-path` directories.
pub fn msg_definitions(dirs: &[String]) -> Result<Vec<(String, String)>, Diagnostic> {
    stlc::logs::bag::msg_definitions(dirs, &Disk).map_err(|d| {
        if d.code == codes::USAGE {
            let message = format!("--msg-path: {}", d.message);
            d.recode(codes::USAGE, message)
        } else {
            d
        }
    })
}
