//! rosbag2's SQLite storage (`.db3`): tables `topics` (id, name, type,
//! serialization_format, …), `messages` (id, topic_id, timestamp, data),
//! from schema version 3 (Humble) `schema` (schema_version, ros_distro) and
//! from schema version 4 (Iron) `message_definitions` (topic_type, encoding,
//! encoded_message_definition). Read as the same records an MCAP file gives:
//! a schema per message type, a channel per topic, and the messages in the
//! order rosbag2's own reader returns them, `ORDER BY timestamp, id`.

use std::collections::HashMap;
use std::io::{Read, Seek};
use std::ops::ControlFlow;

use super::sqlite::{Database, Index, Table, Value};
use super::{At, OnRecord, Record};

/// Hand every schema, topic and message of a `.db3` to `on_record`, its
/// write-ahead log (`wal`, the `-wal` file beside it) applied first.
pub fn read<R: Read + Seek>(input: R, wal: Option<R>, on_record: &mut OnRecord<'_>) -> Result<(), String> {
    let mut db = Database::open(input)?;
    if let Some(wal) = wal {
        db.apply_wal(wal)?;
    }
    let tables = db.tables()?;
    let find = |name: &str| tables.iter().find(|t| t.name == name);
    let (Some(topics), Some(messages)) = (find("topics"), find("messages")) else {
        return Err("not a rosbag2 database: no `topics` and `messages` tables".into());
    };
    let (version, distro) = match find("schema") {
        Some(t) => {
            let (mut v, mut d) = (None, String::new());
            let col = column(t, "schema_version")?;
            let distro = t.column("ros_distro");
            let _ = db.scan(t.root, &mut |rowid, row| {
                v = cell(t, col, rowid, row).int();
                d = distro.and_then(|c| cell(t, c, rowid, row).text()).unwrap_or("").to_string();
                Ok(ControlFlow::Break(()))
            })?;
            (v, d)
        }
        None => (None, String::new()),
    };
    // Message definitions by type: (encoding, text).
    let mut definitions: HashMap<String, (String, Vec<u8>)> = HashMap::new();
    match find("message_definitions") {
        Some(t) => {
            let (ty, enc, text) = (column(t, "topic_type")?, column(t, "encoding")?, column(t, "encoded_message_definition")?);
            let _ = db.scan(t.root, &mut |rowid, row| {
                let name = cell(t, ty, rowid, row).text().unwrap_or("").to_string();
                let encoding = cell(t, enc, rowid, row).text().unwrap_or("").to_string();
                definitions.insert(name, (encoding, cell(t, text, rowid, row).bytes().unwrap_or(&[]).to_vec()));
                Ok(ControlFlow::Continue(()))
            })?;
        }
        None => {
            let version = version.map_or("before 3".to_string(), |v| v.to_string());
            let why = format!("this .db3 (schema version {version}) carries no message definitions: rosbag2 stores them from schema version 4 (ROS 2 Iron) on");
            if on_record(Record::NoSchemas { why: &why, distro: &distro }, At { file: 0, chunk: None })?.is_break() {
                return Ok(());
            }
        }
    }
    let (id, name, ty, format) = (column(topics, "id")?, column(topics, "name")?, column(topics, "type")?, column(topics, "serialization_format")?);
    let mut schema_ids: HashMap<String, u64> = HashMap::new();
    let mut channels: Vec<(u64, String, String, String)> = Vec::new();
    let _ = db.scan(topics.root, &mut |rowid, row| {
        let topic_id = cell(topics, id, rowid, row).int().unwrap_or(rowid);
        channels.push((
            topic_id as u64,
            cell(topics, name, rowid, row).text().unwrap_or("").to_string(),
            cell(topics, ty, rowid, row).text().unwrap_or("").to_string(),
            cell(topics, format, rowid, row).text().unwrap_or("").to_string(),
        ));
        Ok(ControlFlow::Continue(()))
    })?;
    for (topic_id, topic, ty, format) in &channels {
        // A service's events are defined by the service (`pkg/srv/Name` for `…/Name_Event`).
        let definition = definitions.get(ty).or_else(|| ty.strip_suffix("_Event").and_then(|service| definitions.get(service)));
        let schema_id = match (schema_ids.get(ty), definition) {
            (Some(id), _) => *id,
            (None, Some((encoding, data))) => {
                let id = schema_ids.len() as u64 + 1;
                schema_ids.insert(ty.clone(), id);
                if on_record(Record::Schema { id, name: ty, encoding, data }, At { file: 0, chunk: None })?.is_break() {
                    return Ok(());
                }
                id
            }
            (None, None) => 0,
        };
        if on_record(Record::Channel { id: *topic_id, schema_id, topic, encoding: format, message_type: ty }, At { file: 0, chunk: None })?.is_break() {
            return Ok(());
        }
    }
    let (topic, time, data) = (column(messages, "topic_id")?, column(messages, "timestamp")?, column(messages, "data")?);
    let mut message = |rowid: i64, row: &[Value<'_>]| {
        let (Some(channel_id), Some(log_time), Some(data)) = (cell(messages, topic, rowid, row).int(), cell(messages, time, rowid, row).int(), cell(messages, data, rowid, row).bytes()) else {
            return Err(format!("message row {rowid}: topic_id, timestamp and data are not an integer, an integer and a blob"));
        };
        let log_time = u64::try_from(log_time).map_err(|_| format!("message row {rowid}: timestamp {log_time} is before 1970"))?;
        on_record(Record::Message { channel_id: channel_id as u64, log_time, data }, At { file: 0, chunk: None })
    };
    // rosbag2 returns messages by timestamp, then id. Rows are usually stored
    // in that order already (one writer, a steady clock).
    let Some(order) = out_of_order(&mut db, messages, time)? else {
        // Stopped or read to the end: either way this file is done.
        let _ = db.scan(messages.root, &mut message)?;
        return Ok(());
    };
    for r in order {
        let mut flow = ControlFlow::Continue(());
        if !db.lookup(messages.root, r, &mut |rowid, row| {
            flow = message(rowid, row)?;
            Ok(flow)
        })? {
            return Err(format!("the timestamp index names message row {r}, which the table does not have: the file is corrupt"));
        }
        if flow.is_break() {
            break;
        }
    }
    Ok(())
}

/// The message rowids in rosbag2's order (timestamp, then id), or `None`
/// when that is the rowid order. Through rosbag2's `timestamp_idx` where the
/// file has it (an index on the timestamp: its entries by timestamp, then
/// rowid; a walk of it is a fraction of the table), else by a pass over the
/// rows' timestamps alone (their blobs left on their overflow pages).
fn out_of_order<R: Read + Seek>(db: &mut Database<R>, messages: &Table, time: usize) -> Result<Option<Vec<i64>>, String> {
    let index = db.indexes()?.into_iter().find(|i| i.table.eq_ignore_ascii_case("messages") && i.columns.len() == 1 && i.columns[0].eq_ignore_ascii_case("timestamp"));
    // The rows are in order when both keys and rowids ascend in the walk (an
    // index walk's keys always do, a table scan's rowids always do).
    let (mut last, mut in_order) = ((i64::MIN, i64::MIN), true);
    each_key(db, index.as_ref(), messages, time, &mut |key| {
        in_order = key > last && key.1 > last.1;
        last = key;
        if in_order {
            ControlFlow::Continue(())
        } else {
            ControlFlow::Break(())
        }
    })?;
    if in_order {
        return Ok(None);
    }
    let mut keys: Vec<(i64, i64)> = Vec::new();
    each_key(db, index.as_ref(), messages, time, &mut |key| {
        keys.push(key);
        ControlFlow::Continue(())
    })?;
    keys.sort_unstable();
    Ok(Some(keys.into_iter().map(|(_, rowid)| rowid).collect()))
}

/// Every message's (timestamp, rowid), in the index's order or else the table's.
fn each_key<R: Read + Seek>(db: &mut Database<R>, index: Option<&Index>, messages: &Table, time: usize, each: &mut dyn FnMut((i64, i64)) -> ControlFlow<()>) -> Result<(), String> {
    let _ = match index {
        Some(index) => db.scan_index(index.root, &mut |entry| {
            let key = entry.first().and_then(|v| v.int()).zip(entry.get(1).and_then(|v| v.int()));
            Ok(each(key.ok_or_else(|| format!("index `{}`: an entry that is not a timestamp and a rowid", index.name))?))
        })?,
        None => db.scan_leading(messages.root, &mut |rowid, row| {
            let t = cell(messages, time, rowid, row).int().ok_or_else(|| format!("message row {rowid}: its timestamp is not an integer"))?;
            Ok(each((t, rowid)))
        })?,
    };
    Ok(())
}

fn column(t: &Table, name: &str) -> Result<usize, String> {
    t.column(name).ok_or_else(|| format!("not a rosbag2 database: table `{}` has no column `{name}` (its columns: {})", t.name, t.columns.join(", ")))
}

/// Column `col` of a row (the rowid for an `INTEGER PRIMARY KEY`; NULL past
/// the record's end, as for a column added later).
fn cell<'a>(t: &Table, col: usize, rowid: i64, row: &[Value<'a>]) -> Value<'a> {
    if t.rowid_column == Some(col) {
        return Value::Int(rowid);
    }
    row.get(col).copied().unwrap_or(Value::Null)
}
