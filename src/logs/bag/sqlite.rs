//! A read-only reader of SQLite database files, enough for rosbag2's `.db3`
//! bags: the schema table, each table's rows in rowid order by a walk of its
//! b-tree (interior and leaf table pages, overflow chains, the record format),
//! a row by its rowid, and a write-ahead log's committed pages applied over
//! the file as SQLite would (read, never written or checkpointed). Pages are
//! read one at a time through `Read + Seek`, so memory is a page per b-tree
//! level, the largest row and a page-number map of the log, not the file;
//! every page number, offset and length is checked, so a corrupt file is an
//! error.
//!
//! What SQLite itself would add and a bag does not need is not here: indexes,
//! WITHOUT ROWID tables, writing.

use std::collections::HashMap;
use std::io::{Read, Seek, SeekFrom};
use std::ops::ControlFlow;

use super::read_full;

/// A value of a row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value<'a> {
    Null,
    Int(i64),
    Real(f64),
    Text(&'a [u8]),
    Blob(&'a [u8]),
}

impl<'a> Value<'a> {
    /// An integer, if it is one.
    pub fn int(self) -> Option<i64> {
        match self {
            Value::Int(i) => Some(i),
            _ => None,
        }
    }

    /// Text (or a blob) as UTF-8, if it is.
    pub fn text(self) -> Option<&'a str> {
        match self {
            Value::Text(t) | Value::Blob(t) => std::str::from_utf8(t).ok(),
            _ => None,
        }
    }

    /// The bytes of a blob (or text).
    pub fn bytes(self) -> Option<&'a [u8]> {
        match self {
            Value::Text(t) | Value::Blob(t) => Some(t),
            _ => None,
        }
    }
}

/// A table: its name, the root page of its b-tree, its columns in order, and
/// which column (an `INTEGER PRIMARY KEY`) is the rowid.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub name: String,
    pub root: u32,
    pub columns: Vec<String>,
    pub rowid_column: Option<usize>,
}

impl Table {
    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.eq_ignore_ascii_case(name))
    }
}

/// An index: its name, the table it indexes, the root page of its b-tree,
/// and the table's columns it is on, in order (its entries are those
/// columns' values, then the rowid).
#[derive(Debug, Clone, PartialEq)]
pub struct Index {
    pub name: String,
    pub table: String,
    pub root: u32,
    pub columns: Vec<String>,
}

/// Who is handed each entry of an index scan (its values, the rowid last).
pub type OnEntry<'f> = dyn FnMut(&[Value<'_>]) -> Result<ControlFlow<()>, String> + 'f;

/// Who is handed each row of a scan (its rowid and values), and may stop it.
pub type OnRow<'f> = dyn FnMut(i64, &[Value<'_>]) -> Result<ControlFlow<()>, String> + 'f;

/// An open database file.
pub struct Database<R> {
    input: R,
    page_size: usize,
    usable: usize,
    pages: u64,
    /// The write-ahead log's committed pages: page number → the offset of its
    /// newest committed frame's data in `wal`.
    wal: Option<(R, HashMap<u32, u64>)>,
    /// Overflow chains are followed (off for scans that read the first
    /// columns of rows only).
    follow_overflow: bool,
    /// A buffer per b-tree level, reused.
    levels: Vec<Vec<u8>>,
    /// The page each level's buffer holds (0: none), for lookups.
    cached: Vec<u32>,
    overflow: Vec<u8>,
    payload: Vec<u8>,
}

/// The deepest b-tree walked (SQLite's own trees are a handful of levels; a
/// deeper one is a cycle in a corrupt file).
const MAX_DEPTH: usize = 40;

impl<R: Read + Seek> Database<R> {
    /// Open a database: its header checked (magic, page size, UTF-8).
    pub fn open(mut input: R) -> Result<Database<R>, String> {
        let mut header = [0u8; 100];
        input.seek(SeekFrom::Start(0)).map_err(|e| e.to_string())?;
        input.read_exact(&mut header).map_err(|_| "not an SQLite database: shorter than its header".to_string())?;
        if &header[..16] != b"SQLite format 3\0" {
            return Err("not an SQLite database (no `SQLite format 3` magic)".into());
        }
        let page_size = match u16::from_be_bytes([header[16], header[17]]) {
            1 => 65536,
            n if n >= 512 && n.is_power_of_two() => n as usize,
            n => return Err(format!("page size {n} is not one SQLite writes")),
        };
        let reserved = header[20] as usize;
        if reserved >= page_size - 480 {
            return Err(format!("{reserved} reserved bytes per page leave no room for cells"));
        }
        let encoding = u32::from_be_bytes([header[56], header[57], header[58], header[59]]);
        if encoding > 1 {
            return Err("the database's text is UTF-16: rosbag2 writes UTF-8".into());
        }
        let length = input.seek(SeekFrom::End(0)).map_err(|e| e.to_string())?;
        Ok(Database {
            input,
            page_size,
            usable: page_size - reserved,
            pages: length / page_size as u64,
            wal: None,
            follow_overflow: true,
            levels: Vec::new(),
            cached: Vec::new(),
            overflow: Vec::new(),
            payload: Vec::new(),
        })
    }

    /// Read the database as its write-ahead log (`-wal` file) says it is:
    /// every frame up to the last commit whose salts and running checksum
    /// hold, the newest frame of each page over the file's page. Frames after
    /// the last valid commit (a transaction cut off by a crash) are not
    /// applied, as SQLite does not apply them. Returns the frames applied.
    pub fn apply_wal(&mut self, mut wal: R) -> Result<usize, String> {
        let mut header = [0u8; 32];
        wal.seek(SeekFrom::Start(0)).map_err(|e| e.to_string())?;
        if read_full(&mut wal, &mut header).map_err(|e| e.to_string())? < 32 {
            // An empty or cut-short log holds nothing committed.
            return Ok(0);
        }
        let magic = u32::from_be_bytes([header[0], header[1], header[2], header[3]]);
        // A log whose header does not hold has no valid frames: SQLite
        // ignores it (and would reset it on the next write).
        let big = match magic {
            0x377f_0682 => false,
            0x377f_0683 => true,
            _ => return Ok(0),
        };
        let page_size = u32::from_be_bytes([header[8], header[9], header[10], header[11]]) as usize;
        let salts = &header[16..24];
        let mut sum = wal_checksum(big, (0, 0), &header[..24]);
        if sum != (be32(&header, 24).unwrap_or(0), be32(&header, 28).unwrap_or(0)) {
            return Ok(0);
        }
        if page_size != self.page_size {
            return Err(format!("its write-ahead log has pages of {page_size} bytes, the database {}: the log is corrupt", self.page_size));
        }
        let mut committed: HashMap<u32, u64> = HashMap::new();
        let mut pending: Vec<(u32, u64)> = Vec::new();
        let (mut frames, mut pages) = (0usize, self.pages);
        let mut frame = vec![0u8; 24 + page_size];
        let mut offset = 32u64;
        while read_full(&mut wal, &mut frame).map_err(|e| e.to_string())? == frame.len() {
            let page = be32(&frame, 0).unwrap_or(0);
            let size_after_commit = be32(&frame, 4).unwrap_or(0);
            if &frame[8..16] != salts || page == 0 {
                break;
            }
            sum = wal_checksum(big, sum, &frame[..8]);
            sum = wal_checksum(big, sum, &frame[24..]);
            if sum != (be32(&frame, 16).unwrap_or(0), be32(&frame, 20).unwrap_or(0)) {
                break;
            }
            pending.push((page, offset + 24));
            if size_after_commit != 0 {
                frames += pending.len();
                committed.extend(pending.drain(..));
                pages = u64::from(size_after_commit);
            }
            offset += frame.len() as u64;
        }
        self.pages = pages;
        self.wal = Some((wal, committed));
        Ok(frames)
    }

    fn read_page(&mut self, number: u32, level: Buffer) -> Result<(), String> {
        let Database { input, page_size, pages, wal, levels, overflow, .. } = self;
        let buf = match level {
            Buffer::Level(depth) => &mut levels[depth],
            Buffer::Overflow => overflow,
        };
        if number == 0 || u64::from(number) > *pages {
            return Err(format!("page {number} is outside the file's {pages} pages"));
        }
        buf.resize(*page_size, 0);
        if let Some((log, frames)) = wal {
            if let Some(at) = frames.get(&number) {
                log.seek(SeekFrom::Start(*at)).map_err(|e| e.to_string())?;
                return log.read_exact(buf).map_err(|e| format!("page {number} in the write-ahead log: {e}"));
            }
        }
        input.seek(SeekFrom::Start((u64::from(number) - 1) * *page_size as u64)).map_err(|e| e.to_string())?;
        input.read_exact(buf).map_err(|e| format!("page {number}: {e}"))
    }

    /// Every table of the schema, with its columns.
    pub fn tables(&mut self) -> Result<Vec<Table>, String> {
        let mut tables = Vec::new();
        let _ = self.scan(1, &mut |_, row| {
            // sqlite_schema: type, name, tbl_name, rootpage, sql.
            if row.first().and_then(|v| v.text()) == Some("table") {
                let name = row.get(1).and_then(|v| v.text()).unwrap_or("").to_string();
                let root = row.get(3).and_then(|v| v.int()).unwrap_or(0);
                let sql = row.get(4).and_then(|v| v.text()).unwrap_or("");
                let (columns, rowid_column) = columns(sql);
                tables.push(Table { name, root: u32::try_from(root).map_err(|_| format!("root page {root}"))?, columns, rowid_column });
            }
            Ok(ControlFlow::Continue(()))
        })?;
        Ok(tables)
    }

    /// Every index of the schema (`CREATE INDEX … ON table (columns)`).
    pub fn indexes(&mut self) -> Result<Vec<Index>, String> {
        let mut indexes = Vec::new();
        let _ = self.scan(1, &mut |_, row| {
            if row.first().and_then(|v| v.text()) == Some("index") {
                let text = |i: usize| row.get(i).and_then(|v| v.text()).unwrap_or("").to_string();
                let root = row.get(3).and_then(|v| v.int()).unwrap_or(0);
                let sql = text(4);
                // The column list of `… ON table (a ASC, b)`; automatic indexes have no SQL.
                let columns = sql
                    .rfind('(')
                    .map(|open| sql[open + 1..].trim_end_matches([')', ';', ' ']).split(',').filter_map(|c| c.split_whitespace().next()).map(|c| c.trim_matches(|q| matches!(q, '"' | '`' | '[' | ']')).to_string()).collect())
                    .unwrap_or_default();
                indexes.push(Index { name: text(1), table: text(2), root: u32::try_from(root).map_err(|_| format!("root page {root}"))?, columns });
            }
            Ok(ControlFlow::Continue(()))
        })?;
        Ok(indexes)
    }

    /// Level `depth` of a walk of the b-tree at `root`: a buffer for it, and
    /// on the `first` visit of `page` its bytes read into it. A tree visits
    /// each page once: more visits than pages is a cycle in a corrupt file.
    fn enter(&mut self, root: u32, page: u32, depth: usize, first: bool, visits: &mut u64) -> Result<(), String> {
        if depth >= MAX_DEPTH {
            return Err(format!("b-tree deeper than {MAX_DEPTH} levels at page {page}: the file is corrupt"));
        }
        if self.levels.len() <= depth {
            self.levels.push(Vec::new());
            self.cached.push(0);
        }
        if first {
            *visits += 1;
            if *visits > self.pages {
                return Err(format!("the b-tree at page {root} visits page {page} again: the file is corrupt"));
            }
            self.cached[depth] = 0;
            self.read_page(page, Buffer::Level(depth))?;
        }
        Ok(())
    }

    /// Every entry of the index whose b-tree starts at page `root`, in index
    /// order (its columns' values, then the rowid): an in-order walk, the key
    /// of each interior cell between its left child and the next.
    pub fn scan_index(&mut self, root: u32, on_entry: &mut OnEntry<'_>) -> Result<ControlFlow<()>, String> {
        // (page, step): step 2i descends into cell i's left child, 2i + 1 hands
        // on cell i's key, 2n descends into the right-most child.
        let mut stack: Vec<(u32, usize)> = vec![(root, 0)];
        let mut values: Vec<(u8, usize, usize)> = Vec::new();
        let mut visits = 0u64;
        while let Some((page, step)) = stack.last().copied() {
            let depth = stack.len() - 1;
            self.enter(root, page, depth, step == 0, &mut visits)?;
            let buf = std::mem::take(&mut self.levels[depth]);
            let next = self.index_step(page, &buf, step, &mut values, on_entry);
            self.levels[depth] = buf;
            match next? {
                IndexStep::Stop => return Ok(ControlFlow::Break(())),
                IndexStep::Done => {
                    stack.pop();
                }
                IndexStep::Next => {
                    if let Some(top) = stack.last_mut() {
                        top.1 += 1;
                    }
                }
                IndexStep::Descend(child) => {
                    if let Some(top) = stack.last_mut() {
                        top.1 += 1;
                    }
                    stack.push((child, 0));
                }
            }
        }
        Ok(ControlFlow::Continue(()))
    }

    fn index_step(&mut self, page: u32, buf: &[u8], step: usize, values: &mut Vec<(u8, usize, usize)>, on_entry: &mut OnEntry<'_>) -> Result<IndexStep, String> {
        let head = if page == 1 { 100 } else { 0 };
        let bad = |what: &str| format!("page {page}: {what}: the file is corrupt");
        let kind = *buf.get(head).ok_or_else(|| bad("no header"))?;
        let cells = be16(buf, head + 3).ok_or_else(|| bad("no header"))?;
        let (leaf, pointers) = match kind {
            0x0A => (true, head + 8),
            0x02 => (false, head + 12),
            other => return Err(bad(&format!("page type {other:#04x} where an index's b-tree page was expected"))),
        };
        if leaf {
            for i in 0..cells {
                let at = be16(buf, pointers + 2 * i).ok_or_else(|| bad("cell pointer out of the page"))?;
                if self.index_entry(page, buf, at, values, on_entry)?.is_break() {
                    return Ok(IndexStep::Stop);
                }
            }
            return Ok(IndexStep::Done);
        }
        let (i, key) = (step / 2, step % 2 == 1);
        if i > cells || (i == cells && key) {
            return Ok(IndexStep::Done);
        }
        if i == cells {
            return Ok(IndexStep::Descend(be32(buf, head + 8).ok_or_else(|| bad("no right-most pointer"))?));
        }
        let at = be16(buf, pointers + 2 * i).ok_or_else(|| bad("cell pointer out of the page"))?;
        if !key {
            return Ok(IndexStep::Descend(be32(buf, at).ok_or_else(|| bad("cell out of the page"))?));
        }
        Ok(if self.index_entry(page, buf, at + 4, values, on_entry)?.is_break() { IndexStep::Stop } else { IndexStep::Next })
    }

    /// The index entry whose payload size is at `at` of the page.
    fn index_entry(&mut self, page: u32, buf: &[u8], at: usize, values: &mut Vec<(u8, usize, usize)>, on_entry: &mut OnEntry<'_>) -> Result<ControlFlow<()>, String> {
        let bad = |what: &str| format!("page {page}: {what}: the file is corrupt");
        let (size, n) = varint(buf, at).ok_or_else(|| bad("cell out of the page"))?;
        let size = usize::try_from(size).ok().filter(|s| (*s as u64) <= self.pages * self.page_size as u64).ok_or_else(|| bad("an entry larger than the file"))?;
        // An index page keeps less of a payload than a table's leaf does.
        let u = self.usable;
        let (x, m) = ((u - 12) * 64 / 255 - 23, (u - 12) * 32 / 255 - 23);
        let local = if size <= x {
            size
        } else {
            let k = m + (size - m) % (u - 4);
            if k <= x {
                k
            } else {
                m
            }
        };
        let start = at + n;
        let body = buf.get(start..start + local).ok_or_else(|| bad("payload out of the page"))?;
        self.payload.clear();
        self.payload.extend_from_slice(body);
        if local < size {
            let first = be32(buf, start + local).ok_or_else(|| bad("overflow pointer out of the page"))?;
            self.read_overflow(first, size)?;
        }
        record(&self.payload, values, true).map_err(|e| format!("page {page}, an index entry: {e}"))?;
        let entry: Vec<Value<'_>> = values.iter().map(|(t, a, b)| value(*t, &self.payload[*a..*b])).collect();
        on_entry(&entry)
    }

    /// Every row of the table whose b-tree starts at page `root`, in rowid
    /// order: `on_row(rowid, values)` (may stop the scan).
    pub fn scan(&mut self, root: u32, on_row: &mut OnRow<'_>) -> Result<ControlFlow<()>, String> {
        // (page, next cell) per level: an explicit stack, one buffer per level.
        let mut stack: Vec<(u32, usize)> = vec![(root, 0)];
        let mut values: Vec<(u8, usize, usize)> = Vec::new();
        let mut visits = 0u64;
        while let Some((page, cell)) = stack.last().copied() {
            let depth = stack.len() - 1;
            self.enter(root, page, depth, cell == 0, &mut visits)?;
            // Taken out while its cells are read (overflow pages need `self`), then put back.
            let buf = std::mem::take(&mut self.levels[depth]);
            let flow = self.page_cells(page, &buf, cell, &mut stack, &mut values, on_row);
            self.levels[depth] = buf;
            if flow?.is_break() {
                return Ok(ControlFlow::Break(()));
            }
        }
        Ok(ControlFlow::Continue(()))
    }

    /// Every row as `scan` gives it, but only what of each row is on its
    /// leaf page: a value that continues on overflow pages, and every value
    /// after it, is NULL. For the first, small columns of tables whose last
    /// column is large (a bag's timestamps before its messages).
    pub fn scan_leading(&mut self, root: u32, on_row: &mut OnRow<'_>) -> Result<ControlFlow<()>, String> {
        self.follow_overflow = false;
        let result = self.scan(root, on_row);
        self.follow_overflow = true;
        result
    }

    /// The row `rowid` of the table whose b-tree starts at `root`, handed to
    /// `on_row`; `false` when the table has no such row. Pages of the path
    /// already in a level's buffer are not read again, so rows looked up in
    /// nearly ascending order cost a leaf read now and then.
    pub fn lookup(&mut self, root: u32, rowid: i64, on_row: &mut OnRow<'_>) -> Result<bool, String> {
        let mut page = root;
        for depth in 0..MAX_DEPTH {
            if self.levels.len() <= depth {
                self.levels.push(Vec::new());
                self.cached.push(0);
            }
            if self.cached[depth] != page {
                self.cached[depth] = 0;
                self.read_page(page, Buffer::Level(depth))?;
                self.cached[depth] = page;
            }
            let buf = std::mem::take(&mut self.levels[depth]);
            let step = self.lookup_step(page, &buf, rowid, on_row);
            self.levels[depth] = buf;
            match step? {
                Lookup::Child(child) => page = child,
                Lookup::Found => return Ok(true),
                Lookup::Absent => return Ok(false),
            }
        }
        Err(format!("b-tree deeper than {MAX_DEPTH} levels at page {page}: the file is corrupt"))
    }

    fn lookup_step(&mut self, page: u32, buf: &[u8], rowid: i64, on_row: &mut OnRow<'_>) -> Result<Lookup, String> {
        let head = if page == 1 { 100 } else { 0 };
        let bad = |what: &str| format!("page {page}: {what}: the file is corrupt");
        let kind = *buf.get(head).ok_or_else(|| bad("no header"))?;
        let cells = be16(buf, head + 3).ok_or_else(|| bad("no header"))?;
        match kind {
            0x05 => {
                // The first cell whose key is at least the rowid has it on its left.
                let (mut lo, mut hi) = (0, cells);
                while lo < hi {
                    let mid = (lo + hi) / 2;
                    let at = be16(buf, head + 12 + 2 * mid).ok_or_else(|| bad("cell pointer out of the page"))?;
                    let (key, _) = varint(buf, at + 4).ok_or_else(|| bad("cell out of the page"))?;
                    if (key as i64) < rowid {
                        lo = mid + 1;
                    } else {
                        hi = mid;
                    }
                }
                let child = if lo == cells {
                    be32(buf, head + 8).ok_or_else(|| bad("no right-most pointer"))?
                } else {
                    let at = be16(buf, head + 12 + 2 * lo).ok_or_else(|| bad("cell pointer out of the page"))?;
                    be32(buf, at).ok_or_else(|| bad("cell out of the page"))?
                };
                Ok(Lookup::Child(child))
            }
            0x0D => {
                let (mut lo, mut hi) = (0, cells);
                while lo < hi {
                    let mid = (lo + hi) / 2;
                    let at = be16(buf, head + 8 + 2 * mid).ok_or_else(|| bad("cell pointer out of the page"))?;
                    let (_, n) = varint(buf, at).ok_or_else(|| bad("cell out of the page"))?;
                    let (key, _) = varint(buf, at + n).ok_or_else(|| bad("cell out of the page"))?;
                    match (key as i64).cmp(&rowid) {
                        std::cmp::Ordering::Less => lo = mid + 1,
                        std::cmp::Ordering::Greater => hi = mid,
                        std::cmp::Ordering::Equal => {
                            let mut values = Vec::new();
                            // The one row looked up: whether the caller stops here or not, this is the end.
                            let _ = self.leaf_cell(page, buf, mid, &mut values, on_row)?;
                            return Ok(Lookup::Found);
                        }
                    }
                }
                Ok(Lookup::Absent)
            }
            other => Err(bad(&format!("page type {other:#04x} where a table's b-tree page was expected"))),
        }
    }

    /// Go on with the walk at cell `cell` of `page` (its bytes `buf`).
    fn page_cells(
        &mut self,
        page: u32,
        buf: &[u8],
        cell: usize,
        stack: &mut Vec<(u32, usize)>,
        values: &mut Vec<(u8, usize, usize)>,
        on_row: &mut OnRow<'_>,
    ) -> Result<ControlFlow<()>, String> {
        let head = if page == 1 { 100 } else { 0 };
        let bad = |what: &str| format!("page {page}: {what}: the file is corrupt");
        let kind = *buf.get(head).ok_or_else(|| bad("no header"))?;
        let cells = be16(buf, head + 3).ok_or_else(|| bad("no header"))?;
        match kind {
            0x05 => {
                // Interior: each cell's left child, then the right-most child.
                if cell > cells {
                    stack.pop();
                    return Ok(ControlFlow::Continue(()));
                }
                let child = if cell == cells {
                    be32(buf, head + 8).ok_or_else(|| bad("no right-most pointer"))?
                } else {
                    let at = be16(buf, head + 12 + 2 * cell).ok_or_else(|| bad("cell pointer out of the page"))?;
                    be32(buf, at).ok_or_else(|| bad("cell out of the page"))?
                };
                if let Some(top) = stack.last_mut() {
                    top.1 += 1;
                }
                stack.push((child, 0));
            }
            0x0D => {
                for i in 0..cells {
                    if self.leaf_cell(page, buf, i, values, on_row)?.is_break() {
                        return Ok(ControlFlow::Break(()));
                    }
                }
                stack.pop();
            }
            other => return Err(bad(&format!("page type {other:#04x} where a table's b-tree page was expected"))),
        }
        Ok(ControlFlow::Continue(()))
    }

    /// Cell `i` of a leaf table page, its row handed to `on_row`.
    fn leaf_cell(&mut self, page: u32, buf: &[u8], i: usize, values: &mut Vec<(u8, usize, usize)>, on_row: &mut OnRow<'_>) -> Result<ControlFlow<()>, String> {
        let head = if page == 1 { 100 } else { 0 };
        let bad = |what: &str| format!("page {page}: {what}: the file is corrupt");
        let at = be16(buf, head + 8 + 2 * i).ok_or_else(|| bad("cell pointer out of the page"))?;
        let (size, n) = varint(buf, at).ok_or_else(|| bad("cell out of the page"))?;
        let (rowid, m) = varint(buf, at + n).ok_or_else(|| bad("cell out of the page"))?;
        let start = at + n + m;
        // A row is no larger than the file: a corrupt size is not an allocation.
        let size = usize::try_from(size).ok().filter(|s| (*s as u64) <= self.pages * self.page_size as u64).ok_or_else(|| bad("a row larger than the file"))?;
        let local = self.local_size(size);
        let body = buf.get(start..start + local).ok_or_else(|| bad("payload out of the page"))?;
        self.payload.clear();
        self.payload.extend_from_slice(body);
        if local < size && self.follow_overflow {
            let first = be32(buf, start + local).ok_or_else(|| bad("overflow pointer out of the page"))?;
            self.read_overflow(first, size)?;
        }
        record(&self.payload, values, self.follow_overflow).map_err(|e| format!("page {page}, row {rowid}: {e}"))?;
        // Rows of a bag's tables have a few columns: no allocation for them.
        let mut few = [Value::Null; 16];
        let many: Vec<Value<'_>>;
        let row: &[Value<'_>] = if values.len() <= few.len() {
            for (v, (t, a, b)) in few.iter_mut().zip(values.iter()) {
                *v = value(*t, &self.payload[*a..*b]);
            }
            &few[..values.len()]
        } else {
            many = values.iter().map(|(t, a, b)| value(*t, &self.payload[*a..*b])).collect();
            &many
        };
        on_row(rowid as i64, row)
    }

    /// How much of a payload of `size` bytes is on a leaf table page.
    fn local_size(&self, size: usize) -> usize {
        let u = self.usable;
        let x = u - 35;
        if size <= x {
            return size;
        }
        let m = (u - 12) * 32 / 255 - 23;
        let k = m + (size - m) % (u - 4);
        if k <= x {
            k
        } else {
            m
        }
    }

    /// Append the rest of a payload from its overflow chain.
    fn read_overflow(&mut self, mut page: u32, size: usize) -> Result<(), String> {
        while self.payload.len() < size {
            if page == 0 {
                return Err(format!("a row's overflow chain ends {} bytes short", size - self.payload.len()));
            }
            self.read_page(page, Buffer::Overflow)?;
            let next = be32(&self.overflow, 0).unwrap_or(0);
            let take = (size - self.payload.len()).min(self.usable - 4);
            self.payload.extend_from_slice(&self.overflow[4..4 + take]);
            page = next;
        }
        Ok(())
    }
}

fn be16(b: &[u8], at: usize) -> Option<usize> {
    Some(u16::from_be_bytes(b.get(at..at + 2)?.try_into().ok()?) as usize)
}

fn be32(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_be_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

/// A varint (1 to 9 bytes, big-endian, 7 bits a byte, 8 in the ninth) and its length.
fn varint(b: &[u8], at: usize) -> Option<(u64, usize)> {
    let mut v = 0u64;
    for i in 0..9 {
        let byte = *b.get(at + i)?;
        if i == 8 {
            return Some(((v << 8) | u64::from(byte), 9));
        }
        v = (v << 7) | u64::from(byte & 0x7f);
        if byte & 0x80 == 0 {
            return Some((v, i + 1));
        }
    }
    None
}

/// Which buffer a page is read into.
#[derive(Clone, Copy)]
enum Buffer {
    Level(usize),
    Overflow,
}

/// Where an index walk goes from a page.
enum IndexStep {
    Descend(u32),
    Next,
    Done,
    Stop,
}

/// Where a lookup goes from a page.
enum Lookup {
    Child(u32),
    Found,
    Absent,
}

/// SQLite's WAL checksum over `data` (a whole number of 8-byte pairs),
/// continuing from `(s0, s1)`; `big`: the words are big-endian.
fn wal_checksum(big: bool, (mut s0, mut s1): (u32, u32), data: &[u8]) -> (u32, u32) {
    for pair in data.chunks_exact(8) {
        let word = |b: &[u8]| {
            let b = [b[0], b[1], b[2], b[3]];
            if big {
                u32::from_be_bytes(b)
            } else {
                u32::from_le_bytes(b)
            }
        };
        s0 = s0.wrapping_add(word(&pair[..4])).wrapping_add(s1);
        s1 = s1.wrapping_add(word(&pair[4..])).wrapping_add(s0);
    }
    (s0, s1)
}

/// The values of a record: (serial type, start, end) in `payload`. With
/// `whole` false the payload may be cut short (its overflow not read): the
/// value that runs past its end and those after it are NULL.
fn record(payload: &[u8], out: &mut Vec<(u8, usize, usize)>, whole: bool) -> Result<(), String> {
    out.clear();
    let (header, n) = varint(payload, 0).ok_or("a record without a header")?;
    let header = usize::try_from(header).ok().filter(|h| *h <= payload.len()).ok_or("a record header longer than the record")?;
    let (mut at, mut data) = (n, header);
    while at < header {
        let (serial, m) = varint(payload, at).ok_or("a record header cut short")?;
        at += m;
        let (kind, len) = match serial {
            0 | 8 | 9 => (serial as u8, 0),
            1..=4 => (serial as u8, serial as usize),
            5 => (5, 6),
            6 | 7 => (serial as u8, 8),
            10 | 11 => return Err(format!("serial type {serial} is reserved")),
            n if n % 2 == 0 => (12, ((n - 12) / 2) as usize),
            n => (13, ((n - 13) / 2) as usize),
        };
        let Some(end) = data.checked_add(len).filter(|e| *e <= payload.len()) else {
            if whole {
                return Err("a value runs past the record".into());
            }
            out.push((0, 0, 0));
            data = payload.len();
            continue;
        };
        out.push((kind, data, end));
        data = end;
    }
    Ok(())
}

fn value(kind: u8, b: &[u8]) -> Value<'_> {
    let int = |b: &[u8]| {
        // Big-endian two's complement of 1 to 8 bytes.
        let mut v = if b.first().is_some_and(|x| x & 0x80 != 0) { -1i64 } else { 0 };
        for x in b {
            v = (v << 8) | i64::from(*x);
        }
        v
    };
    match kind {
        0 => Value::Null,
        8 => Value::Int(0),
        9 => Value::Int(1),
        7 => Value::Real(f64::from_bits(u64::from_be_bytes(b.try_into().unwrap_or([0; 8])))),
        12 => Value::Blob(b),
        13 => Value::Text(b),
        _ => Value::Int(int(b)),
    }
}

/// The column names of a `CREATE TABLE` statement, and which one is an
/// `INTEGER PRIMARY KEY` (stored as the rowid, NULL in the record).
fn columns(sql: &str) -> (Vec<String>, Option<usize>) {
    let (Some(open), Some(close)) = (sql.find('('), sql.rfind(')')) else {
        return (Vec::new(), None);
    };
    let body = &sql[open + 1..close.max(open + 1)];
    let mut defs = Vec::new();
    let (mut depth, mut from) = (0usize, 0usize);
    for (i, c) in body.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth = depth.saturating_sub(1),
            ',' if depth == 0 => {
                defs.push(&body[from..i]);
                from = i + 1;
            }
            _ => {}
        }
    }
    defs.push(&body[from..]);
    let mut names = Vec::new();
    let mut rowid = None;
    for def in defs {
        let def = def.trim();
        let first = def.split(|c: char| c.is_whitespace() || c == '(').next().unwrap_or("");
        if ["CONSTRAINT", "PRIMARY", "UNIQUE", "CHECK", "FOREIGN"].iter().any(|k| first.eq_ignore_ascii_case(k)) {
            continue;
        }
        let name = first.trim_matches(|c| matches!(c, '"' | '`' | '[' | ']' | '\''));
        let upper = def.to_ascii_uppercase();
        let ty = upper.split_whitespace().nth(1).unwrap_or("");
        if ty == "INTEGER" && upper.contains("PRIMARY KEY") {
            rowid = Some(names.len());
        }
        names.push(name.to_string());
    }
    (names, rowid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_and_columns() {
        assert_eq!(varint(&[0x7f], 0), Some((127, 1)));
        assert_eq!(varint(&[0x81, 0x00], 0), Some((128, 2)));
        assert_eq!(varint(&[0xff; 9], 0), Some((u64::MAX, 9)));
        assert_eq!(varint(&[0x81], 0), None);
        let (cols, rowid) = columns("CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB NOT NULL, UNIQUE(a, b))");
        assert_eq!(cols, ["id", "topic_id", "timestamp", "data"]);
        assert_eq!(rowid, Some(0));
        assert_eq!(value(2, &[0xff, 0xfe]), Value::Int(-2));
        assert_eq!(value(6, &[0, 0, 0, 0, 0, 0, 1, 0]), Value::Int(256));
    }

    /// A database of 512-byte pages: page 1 the schema (one table, root page 2),
    /// then `pages` as given.
    fn database(pages: &[Vec<u8>]) -> Vec<u8> {
        let mut file = vec![0u8; 512];
        file[..16].copy_from_slice(b"SQLite format 3\0");
        file[16..18].copy_from_slice(&512u16.to_be_bytes());
        file[18] = 1;
        file[19] = 1;
        file[21..24].copy_from_slice(&[64, 32, 32]);
        file[56..60].copy_from_slice(&1u32.to_be_bytes());
        // The schema's one row: ("table", "t", "t", 2, "CREATE TABLE t(a)").
        let sql = b"CREATE TABLE t(a)";
        let mut record = vec![6, 13 + 2 * 5, 13 + 2, 13 + 2, 1, 13 + 2 * sql.len() as u8];
        record.extend_from_slice(b"table");
        record.extend_from_slice(b"tt");
        record.push(2);
        record.extend_from_slice(sql);
        let mut cell = vec![record.len() as u8, 1];
        cell.extend_from_slice(&record);
        let at = 512 - cell.len();
        file[at..].copy_from_slice(&cell);
        file[100] = 0x0D;
        file[103..105].copy_from_slice(&1u16.to_be_bytes());
        file[105..107].copy_from_slice(&(at as u16).to_be_bytes());
        file[108..110].copy_from_slice(&(at as u16).to_be_bytes());
        for p in pages {
            let mut page = p.clone();
            page.resize(512, 0);
            file.extend_from_slice(&page);
        }
        file
    }

    #[test]
    fn rows_in_rowid_order_and_a_tree_that_loops_is_an_error() {
        // Page 2: a leaf with rows 7 and 9 (one integer column each).
        let mut leaf = vec![0x0D, 0, 0, 0, 2, 0, 0, 0, 0, 0, 1, 0];
        leaf.resize(256, 0);
        leaf.extend_from_slice(&[3, 7, 2, 1, 42, 3, 9, 2, 1, 43]);
        leaf[8..12].copy_from_slice(&[1, 0, 1, 5]);
        let mut db = Database::open(std::io::Cursor::new(database(&[leaf]))).unwrap();
        let tables = db.tables().unwrap();
        assert_eq!(tables, [Table { name: "t".into(), root: 2, columns: vec!["a".into()], rowid_column: None }]);
        let mut rows = Vec::new();
        let _ = db.scan(2, &mut |rowid, row| {
            rows.push((rowid, row[0].int()));
            Ok(ControlFlow::Continue(()))
        });
        assert_eq!(rows, [(7, Some(42)), (9, Some(43))]);
        // Page 2: an interior page whose right-most child is itself.
        let interior = vec![0x05, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2];
        let mut db = Database::open(std::io::Cursor::new(database(&[interior]))).unwrap();
        let err = db.scan(2, &mut |_, _| Ok(ControlFlow::Continue(()))).unwrap_err();
        assert!(err.contains("corrupt"), "{err}");
    }

    #[test]
    fn an_index_walks_in_key_order_and_rows_are_found_by_rowid() {
        // tests/data/sqlite/index.db: written by SQLite, 512-byte pages.
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sqlite/index.db");
        let mut db = Database::open(std::fs::File::open(path).unwrap()).unwrap();
        let table = db.tables().unwrap().into_iter().find(|t| t.name == "t").unwrap();
        let index = db.indexes().unwrap().into_iter().find(|i| i.name == "k_idx").unwrap();
        assert_eq!((index.table.as_str(), index.columns.as_slice()), ("t", ["k".to_string()].as_slice()));
        let mut entries = Vec::new();
        let _ = db.scan_index(index.root, &mut |e| {
            entries.push((e[0].int().unwrap(), e[1].int().unwrap()));
            Ok(ControlFlow::Continue(()))
        });
        let mut expected: Vec<(i64, i64)> = (1..=3000).map(|i| ((i * 7919) % 1000, i)).collect();
        expected.sort_unstable();
        assert_eq!(entries, expected, "every entry, by key then rowid");
        // Each row by its rowid, in the index's order (and one that is not there).
        for (k, rowid) in entries.iter().step_by(7) {
            let mut got = None;
            assert!(db.lookup(table.root, *rowid, &mut |r, row| {
                got = Some((r, row[1].int(), row[2].bytes().map(<[u8]>::len)));
                Ok(ControlFlow::Continue(()))
            })
            .unwrap());
            assert_eq!(got, Some((*rowid, Some(*k), Some((*rowid % 40) as usize))));
        }
        assert!(!db.lookup(table.root, 3001, &mut |_, _| Ok(ControlFlow::Continue(()))).unwrap());
        assert!(!db.lookup(table.root, 0, &mut |_, _| Ok(ControlFlow::Continue(()))).unwrap());
    }

    #[test]
    fn a_file_that_is_not_a_database_is_an_error() {
        assert!(Database::open(std::io::Cursor::new(b"SQLite format 2\0".repeat(10))).err().unwrap().contains("magic"));
        assert!(Database::open(std::io::Cursor::new(b"short")).is_err());
    }
}
