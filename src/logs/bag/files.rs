//! Where a bag's files are: a rosbag2 directory's (in its `metadata.yaml`'s
//! order), or one file told by its extension or its magic bytes; a `.db3`'s
//! write-ahead log beside it; the `.msg` files of a definitions directory.
//! Through [`FileAccess`], the caller's file system: the library does no I/O
//! of its own, so the CLI and the Python package find the same files.

use std::path::Path;

use super::{rosbag2_files, BagFile, Storage};
use crate::logs::contract::FileAccess;
use crate::diagnostics::{codes, Diagnostic};

fn join(dir: &str, name: &str) -> String {
    Path::new(dir).join(name).to_string_lossy().into_owned()
}

fn unreadable(path: &str, e: &std::io::Error) -> Diagnostic {
    Diagnostic::unlocated(codes::IO, format!("cannot read `{path}`: {e}"))
}

/// Whether `path` is a rosbag2 directory (it has a `metadata.yaml`): one bag,
/// not a fleet.
pub fn is_rosbag2_dir(path: &str, fs: &dyn FileAccess) -> bool {
    fs.is_dir(path) && fs.file_len(&join(path, "metadata.yaml")).is_some()
}

/// The files of the bag at `path`: a rosbag2 directory's, in its metadata's
/// order, or the one file (MCAP or `.db3`, by extension or by its magic); a
/// `.db3`'s write-ahead log (a recorder killed before it closed the bag
/// leaves one) is read with it.
pub fn bag_files(path: &str, fs: &dyn FileAccess) -> Result<Vec<BagFile>, Diagnostic> {
    let mut files = if fs.is_dir(path) {
        let meta = join(path, "metadata.yaml");
        let text = fs.read_to_string(&meta).map_err(|e| unreadable(&meta, &e))?;
        rosbag2_files(path, &text).map_err(|e| Diagnostic::unlocated(codes::BAD_TRACE, format!("`{path}`: {e}")))?
    } else {
        let storage = match Storage::of_path(path) {
            Some(s) => s,
            None => {
                let mut head = [0u8; 16];
                let n = fs.open(path).and_then(|mut f| super::read_full(&mut f, &mut head)).map_err(|e| unreadable(path, &e))?;
                Storage::sniff(&head[..n]).ok_or_else(|| Diagnostic::unlocated(codes::BAD_TRACE, format!("`{path}` is neither an MCAP file nor a rosbag2 .db3")))?
            }
        };
        vec![BagFile::new(path, storage)]
    };
    for f in &mut files {
        let wal = format!("{}-wal", f.path);
        if f.storage == Storage::Sqlite && fs.file_len(&wal).is_some_and(|n| n > 0) {
            f.wal = Some(wal);
        }
    }
    Ok(files)
}

/// The message definitions of the `.msg` files under `dirs` (searched
/// recursively): `pkg/msg/Type.msg` (or `pkg/Type.msg`) defines
/// `pkg/msg/Type`, as ROS installs them.
pub fn msg_definitions(dirs: &[String], fs: &dyn FileAccess) -> Result<Vec<(String, String)>, Diagnostic> {
    let mut out = Vec::new();
    for dir in dirs {
        if !fs.is_dir(dir) {
            return Err(Diagnostic::unlocated(codes::USAGE, format!("`{dir}` is not a directory of message definitions")).help("give the directory that holds <package>/msg/<Type>.msg files"));
        }
        let mut stack = vec![dir.clone()];
        while let Some(d) = stack.pop() {
            for p in fs.read_dir(&d).map_err(|e| unreadable(&d, &e))? {
                if fs.is_dir(&p) {
                    stack.push(p);
                    continue;
                }
                let path = Path::new(&p);
                if path.extension().is_none_or(|e| e != "msg") {
                    continue;
                }
                let (Some(stem), Some(parent)) = (path.file_stem(), path.parent()) else { continue };
                let package = if parent.file_name().is_some_and(|n| n == "msg") { parent.parent().and_then(Path::file_name) } else { parent.file_name() };
                let Some(package) = package else { continue };
                let text = fs.read_to_string(&p).map_err(|e| unreadable(&p, &e))?;
                out.push((format!("{}/msg/{}", package.to_string_lossy(), stem.to_string_lossy()), text));
            }
        }
    }
    // By type name, whatever order the directories list their entries in.
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logs::contract::Input;
    use std::collections::BTreeMap;

    /// Files in memory: path → bytes (directories are the paths' prefixes).
    struct Memory(BTreeMap<String, Vec<u8>>);

    impl FileAccess for Memory {
        fn open(&self, path: &str) -> std::io::Result<Box<dyn Input>> {
            let bytes = self.0.get(path).ok_or_else(|| std::io::Error::from(std::io::ErrorKind::NotFound))?;
            Ok(Box::new(std::io::Cursor::new(bytes.clone())))
        }
        fn read_to_string(&self, path: &str) -> std::io::Result<String> {
            self.0.get(path).map(|b| String::from_utf8_lossy(b).into_owned()).ok_or_else(|| std::io::ErrorKind::NotFound.into())
        }
        fn is_dir(&self, path: &str) -> bool {
            self.0.keys().any(|k| k.starts_with(&format!("{path}/")))
        }
        fn file_len(&self, path: &str) -> Option<u64> {
            self.0.get(path).map(|b| b.len() as u64)
        }
        fn read_dir(&self, path: &str) -> std::io::Result<Vec<String>> {
            let prefix = format!("{path}/");
            let mut out: Vec<String> = self.0.keys().filter_map(|k| k.strip_prefix(&prefix)).map(|rest| format!("{prefix}{}", rest.split('/').next().unwrap_or(rest))).collect();
            out.dedup();
            Ok(out)
        }
    }

    #[test]
    fn a_bag_s_files_are_found_through_the_callers_file_system() {
        let meta = "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  ros_distro: humble\n  relative_file_paths: [run_0.db3, run_1.db3]\n";
        let fs = Memory(BTreeMap::from([
            ("bag/metadata.yaml".to_string(), meta.as_bytes().to_vec()),
            ("bag/run_0.db3".to_string(), b"SQLite format 3\0".to_vec()),
            ("bag/run_0.db3-wal".to_string(), b"frames".to_vec()),
            ("bag/run_1.db3".to_string(), b"SQLite format 3\0".to_vec()),
            ("bag/run_1.db3-wal".to_string(), Vec::new()),
            ("recording".to_string(), b"\x89MCAP0\r\n".to_vec()),
            ("notes.txt".to_string(), b"hello".to_vec()),
            ("defs/my_msgs/msg/Pose2.msg".to_string(), b"float64 x\n".to_vec()),
            ("defs/other/Flat.msg".to_string(), b"int32 k\n".to_vec()),
            ("defs/README".to_string(), b"not a definition".to_vec()),
        ]));
        assert!(is_rosbag2_dir("bag", &fs) && !is_rosbag2_dir("defs", &fs));
        let files = bag_files("bag", &fs).unwrap();
        assert_eq!(files.iter().map(|f| (f.path.as_str(), f.wal.as_deref(), f.distro.as_deref())).collect::<Vec<_>>(), [("bag/run_0.db3", Some("bag/run_0.db3-wal"), Some("humble")), ("bag/run_1.db3", None, Some("humble"))]);
        assert_eq!(bag_files("recording", &fs).unwrap()[0].storage, Storage::Mcap, "by its magic, without an extension");
        assert_eq!(bag_files("notes.txt", &fs).unwrap_err().code, codes::BAD_TRACE);
        assert_eq!(bag_files("missing.mcap", &fs).unwrap()[0].storage, Storage::Mcap, "by extension; opening it is the reader's error");
        let defs = msg_definitions(&["defs".to_string()], &fs).unwrap();
        assert_eq!(defs, [("my_msgs/msg/Pose2".to_string(), "float64 x\n".to_string()), ("other/msg/Flat".to_string(), "int32 k\n".to_string())]);
        assert_eq!(msg_definitions(&["nope".to_string()], &fs).unwrap_err().code, codes::USAGE);
    }
}
