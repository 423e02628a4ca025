//! rosbag2's SQLite storage (`.db3`): tables `topics` (id, name, type,
//! serialization_format, …), `messages` (id, topic_id, timestamp, data) and,
//! from schema version 4 (ROS 2 Iron) on, `message_definitions` (topic_type,
//! encoding, encoded_message_definition). Read as the same records an MCAP
//! file gives: a schema per message type, a channel per topic, the messages
//! in the order they were written.

use std::collections::HashMap;
use std::io::{Read, Seek};
use std::ops::ControlFlow;

use super::sqlite::{Database, Table, Value};
use super::{At, OnRecord, Record};

/// Hand every schema, topic and message of a `.db3` to `on_record`.
pub fn read(input: impl Read + Seek, on_record: &mut OnRecord<'_>) -> Result<(), String> {
    let mut db = Database::open(input)?;
    let tables = db.tables()?;
    let find = |name: &str| tables.iter().find(|t| t.name == name);
    let (Some(topics), Some(messages)) = (find("topics"), find("messages")) else {
        return Err("not a rosbag2 database: no `topics` and `messages` tables".into());
    };
    let version = match find("schema") {
        Some(t) => {
            let mut v = None;
            let col = column(t, "schema_version")?;
            let _ = db.scan(t.root, &mut |rowid, row| {
                v = cell(t, col, rowid, row).int();
                Ok(ControlFlow::Break(()))
            })?;
            v
        }
        None => None,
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
            let why = format!(
                "this .db3 (schema version {version}) carries no message definitions: rosbag2 stores them from schema version 4 (ROS 2 Iron) on; re-record, or convert the bag with `ros2 bag convert` on Iron or later"
            );
            if on_record(Record::NoSchemas { why: &why }, At { file: 0, chunk: None })?.is_break() {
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
        let schema_id = match (schema_ids.get(ty), definitions.get(ty)) {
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
        if on_record(Record::Channel { id: *topic_id, schema_id, topic, encoding: format }, At { file: 0, chunk: None })?.is_break() {
            return Ok(());
        }
    }
    let (topic, time, data) = (column(messages, "topic_id")?, column(messages, "timestamp")?, column(messages, "data")?);
    // Stopped or read to the end: either way this file is done.
    let _ = db.scan(messages.root, &mut |rowid, row| {
        let (Some(channel_id), Some(log_time), Some(data)) = (cell(messages, topic, rowid, row).int(), cell(messages, time, rowid, row).int(), cell(messages, data, rowid, row).bytes()) else {
            return Err(format!("message row {rowid}: topic_id, timestamp and data are not an integer, an integer and a blob"));
        };
        let log_time = u64::try_from(log_time).map_err(|_| format!("message row {rowid}: timestamp {log_time} is before 1970"))?;
        on_record(Record::Message { channel_id: channel_id as u64, log_time, data }, At { file: 0, chunk: None })
    })?;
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
