//! Reading inputs and naming them in reports.

use std::io::Read;
use std::path::{Path, PathBuf};

use stlc::syntax::MAX_SOURCE_BYTES;

/// Read a source file (or standard input for `-`), reading no more than one byte
/// past the source limit, so the checker can refuse an oversized file (E0008).
/// Traces are streamed instead (see `monitor`).
pub fn read_input(path: &str) -> Result<Vec<u8>, String> {
    let limit = MAX_SOURCE_BYTES as u64 + 1;
    let mut buf = Vec::new();
    let result = if path == "-" {
        std::io::stdin().take(limit).read_to_end(&mut buf)
    } else {
        match std::fs::File::open(path) {
            Ok(f) => f.take(limit).read_to_end(&mut buf),
            Err(e) => return Err(format!("cannot read `{path}`: {e}")),
        }
    };
    match result {
        Ok(_) => Ok(buf),
        Err(e) => Err(format!("cannot read `{path}`: {e}")),
    }
}

/// The name of a file in reports: relative to the repository root (the nearest
/// directory above the working directory with a `.git`), else as given.
pub fn report_path(path: &str) -> String {
    if path == "-" {
        return "<stdin>".to_string();
    }
    let Ok(cwd) = std::env::current_dir() else { return path.to_string() };
    let abs: PathBuf = if Path::new(path).is_absolute() { PathBuf::from(path) } else { cwd.join(path) };
    let abs = abs.canonicalize().unwrap_or(abs);
    let root = cwd.ancestors().find(|d| d.join(".git").exists()).map(Path::to_path_buf).unwrap_or(cwd);
    let root = root.canonicalize().unwrap_or(root);
    match abs.strip_prefix(&root) {
        Ok(rel) => rel.to_string_lossy().replace('\\', "/"),
        Err(_) => path.to_string(),
    }
}

/// Write `text` to `path`, or to standard output; the exit code for the outcome.
pub fn write_output(path: Option<&str>, text: &str) -> u8 {
    use std::io::Write;
    let result = match path {
        None | Some("-") => std::io::stdout().write_all(text.as_bytes()),
        Some(p) => std::fs::write(p, text),
    };
    match result {
        Ok(()) => super::EXIT_OK,
        // A reader that stops early (`| head`) is not an error.
        Err(e) if path.is_none() && e.kind() == std::io::ErrorKind::BrokenPipe => super::EXIT_OK,
        Err(e) => {
            eprintln!("error: cannot write {}: {e}", path.unwrap_or("standard output"));
            super::EXIT_ERROR
        }
    }
}

/// A `.stl` file read, parsed and checked without errors.
pub struct Loaded {
    /// The name used in reports.
    pub name: String,
    pub analysis: stlc::driver::Analysis,
}

impl Loaded {
    pub fn program(&self) -> &stlc::check::Program {
        self.analysis.program().expect("loaded files have no errors")
    }

    pub fn file(&self) -> &stlc::syntax::ast::File {
        self.analysis.file.as_ref().expect("loaded files parsed")
    }

    /// The spec `--spec` names, or the only one; prints why not (exit 2).
    pub fn spec(&self, wanted: Option<&str>) -> Result<&stlc::check::Spec, u8> {
        super::split::choose_spec(self.program(), wanted).map_err(|e| {
            eprintln!("error: {e}");
            super::EXIT_ERROR
        })
    }

    /// Print diagnostics about this file.
    pub fn report(&self, diags: &[stlc::diagnostics::Diagnostic], color: bool) {
        eprint!("{}", stlc::diagnostics::render(diags, &self.name, &self.analysis.source, color));
    }
}

/// Read and check `path`; on failure, print why and give the exit code.
pub fn load(ctx: &super::Context, path: &str) -> Result<Loaded, u8> {
    let bytes = read_input(path).map_err(|e| {
        eprintln!("error: {e}");
        super::EXIT_ERROR
    })?;
    let name = report_path(path);
    let analysis = stlc::driver::analyse(&bytes, &ctx.limits, false);
    if analysis.program().is_none() {
        eprint!("{}", stlc::diagnostics::render(&analysis.diagnostics, &name, &analysis.source, ctx.color));
        let too_large = analysis.diagnostics.iter().any(|d| d.code == stlc::diagnostics::codes::FILE_TOO_LARGE);
        return Err(if too_large { super::EXIT_ERROR } else { super::EXIT_FINDINGS });
    }
    Ok(Loaded { name, analysis })
}
