//! Protobuf messages (MCAP's `protobuf` encoding): the schema is a
//! `FileDescriptorSet` naming the message type; a state is a path of field
//! names into it. The descriptors are read from the wire format directly (the
//! few fields of `descriptor.proto` a decoder needs), and messages are walked
//! field by field: only the fields on a wanted path are decoded, the rest
//! skipped by their wire type. Absent scalars are their default, 0, as in
//! proto3; a path that ends at a `google.protobuf.Timestamp` or `Duration`
//! reads it as seconds.

use std::collections::HashMap;

use super::{path_parts, Part};

/// A field of a message type.
#[derive(Debug, Clone)]
struct Field {
    name: String,
    number: u32,
    repeated: bool,
    ty: u32,
    /// For messages and enums: the full type name, `.pkg.Type`.
    type_name: String,
}

/// Field types of `descriptor.proto`.
const DOUBLE: u32 = 1;
const FLOAT: u32 = 2;
const INT64: u32 = 3;
const UINT64: u32 = 4;
const INT32: u32 = 5;
const FIXED64: u32 = 6;
const FIXED32: u32 = 7;
const BOOL: u32 = 8;
const STRING: u32 = 9;
const GROUP: u32 = 10;
const MESSAGE: u32 = 11;
const BYTES: u32 = 12;
const UINT32: u32 = 13;
const ENUM: u32 = 14;
const SFIXED32: u32 = 15;
const SFIXED64: u32 = 16;
const SINT32: u32 = 17;
const SINT64: u32 = 18;

/// Every message type of a FileDescriptorSet, by full name (`.pkg.Type`).
#[derive(Debug, Clone, Default)]
pub struct Descriptors {
    types: HashMap<String, Vec<Field>>,
}

/// The wire format, read.
struct Wire<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Wire<'a> {
    fn done(&self) -> bool {
        self.at >= self.b.len()
    }

    fn varint(&mut self) -> Result<u64, String> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let byte = *self.b.get(self.at).ok_or("a varint cut short")?;
            self.at += 1;
            v |= u64::from(byte & 0x7f) << shift;
            if byte & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err("a varint longer than 10 bytes".into())
    }

    fn bytes(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|e| *e <= self.b.len()).ok_or_else(|| format!("{n} bytes claimed, {} left", self.b.len() - self.at))?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }

    /// A field's key: (number, wire type).
    fn key(&mut self) -> Result<(u32, u8), String> {
        let k = self.varint()?;
        Ok(((k >> 3) as u32, (k & 7) as u8))
    }

    /// A field's value as raw: a varint, 8 or 4 bytes, or a length-delimited run.
    fn value(&mut self, wire: u8) -> Result<Raw<'a>, String> {
        Ok(match wire {
            0 => Raw::Varint(self.varint()?),
            1 => Raw::Fixed64(u64::from_le_bytes(self.bytes(8)?.try_into().map_err(|_| "short")?)),
            2 => {
                let n = usize::try_from(self.varint()?).map_err(|_| "a length that overflows")?;
                Raw::Bytes(self.bytes(n)?)
            }
            5 => Raw::Fixed32(u32::from_le_bytes(self.bytes(4)?.try_into().map_err(|_| "short")?)),
            w => return Err(format!("wire type {w} (groups are not read)")),
        })
    }
}

#[derive(Debug, Clone, Copy)]
enum Raw<'a> {
    Varint(u64),
    Fixed64(u64),
    Fixed32(u32),
    Bytes(&'a [u8]),
}

impl Descriptors {
    /// Parse a serialised `FileDescriptorSet`.
    pub fn parse(data: &[u8]) -> Result<Descriptors, String> {
        let mut d = Descriptors::default();
        let mut w = Wire { b: data, at: 0 };
        while !w.done() {
            let (n, wire) = w.key()?;
            if let (1, Raw::Bytes(file)) = (n, w.value(wire)?) {
                d.file(file)?;
            }
        }
        if d.types.is_empty() {
            return Err("no message types".into());
        }
        Ok(d)
    }

    /// A `FileDescriptorProto`: its package, then its message types.
    fn file(&mut self, data: &[u8]) -> Result<(), String> {
        let mut package = String::new();
        let mut messages = Vec::new();
        let mut w = Wire { b: data, at: 0 };
        while !w.done() {
            let (n, wire) = w.key()?;
            match (n, w.value(wire)?) {
                (2, Raw::Bytes(p)) => package = String::from_utf8_lossy(p).into_owned(),
                (4, Raw::Bytes(m)) => messages.push(m),
                _ => {}
            }
        }
        let scope = if package.is_empty() { String::new() } else { format!(".{package}") };
        for m in messages {
            self.message(&scope, m, 0)?;
        }
        Ok(())
    }

    /// A `DescriptorProto` (and its nested types) in `scope`.
    fn message(&mut self, scope: &str, data: &[u8], depth: usize) -> Result<(), String> {
        if depth > 32 {
            return Err("message types nested more than 32 deep".into());
        }
        let mut name = String::new();
        let mut fields = Vec::new();
        let mut nested = Vec::new();
        let mut w = Wire { b: data, at: 0 };
        while !w.done() {
            let (n, wire) = w.key()?;
            match (n, w.value(wire)?) {
                (1, Raw::Bytes(b)) => name = String::from_utf8_lossy(b).into_owned(),
                (2, Raw::Bytes(b)) => fields.push(field(b)?),
                (3, Raw::Bytes(b)) => nested.push(b),
                _ => {}
            }
        }
        let full = format!("{scope}.{name}");
        for m in nested {
            self.message(&full, m, depth + 1)?;
        }
        self.types.insert(full, fields);
        Ok(())
    }

    fn fields(&self, ty: &str) -> Result<&[Field], String> {
        self.types.get(ty).map(Vec::as_slice).ok_or_else(|| format!("the descriptors do not define `{}`", ty.trim_start_matches('.')))
    }

    /// Every numeric field path of message type `name` (`[i]`: any element).
    pub fn numeric_paths(&self, name: &str) -> Result<Vec<String>, String> {
        fn walk(d: &Descriptors, ty: &str, prefix: &str, depth: usize, out: &mut Vec<String>) {
            let Ok(fields) = d.fields(ty) else { return };
            if depth > 32 {
                return;
            }
            for f in fields {
                let mut path = if prefix.is_empty() { f.name.clone() } else { format!("{prefix}.{}", f.name) };
                if f.repeated {
                    path.push_str("[i]");
                }
                match f.ty {
                    MESSAGE if is_time(&f.type_name) => out.push(path),
                    MESSAGE => walk(d, &f.type_name, &path, depth + 1, out),
                    STRING | BYTES | GROUP => {}
                    _ => out.push(path),
                }
            }
        }
        let root = format!(".{}", name.trim_start_matches('.'));
        self.fields(&root)?;
        let mut out = Vec::new();
        walk(self, &root, "", 0, &mut out);
        Ok(out)
    }
}

fn field(data: &[u8]) -> Result<Field, String> {
    let mut f = Field { name: String::new(), number: 0, repeated: false, ty: 0, type_name: String::new() };
    let mut w = Wire { b: data, at: 0 };
    while !w.done() {
        let (n, wire) = w.key()?;
        match (n, w.value(wire)?) {
            (1, Raw::Bytes(b)) => f.name = String::from_utf8_lossy(b).into_owned(),
            (3, Raw::Varint(v)) => f.number = v as u32,
            (4, Raw::Varint(v)) => f.repeated = v == 3,
            (5, Raw::Varint(v)) => f.ty = v as u32,
            (6, Raw::Bytes(b)) => f.type_name = String::from_utf8_lossy(b).into_owned(),
            _ => {}
        }
    }
    Ok(f)
}

fn is_time(type_name: &str) -> bool {
    matches!(type_name, ".google.protobuf.Timestamp" | ".google.protobuf.Duration")
}

/// A path's step: field number, field type and, for a repeated field, the element.
type PathStep = (u32, u32, Option<i64>);

/// One resolved path (one that ends at a message ends at a Timestamp or
/// Duration, read as seconds) and the slot its value goes to.
#[derive(Debug, Clone)]
struct Resolved {
    steps: Vec<PathStep>,
    slot: usize,
}

/// The paths to read from messages of one type.
#[derive(Debug, Clone)]
pub struct Plan {
    paths: Vec<Resolved>,
}

impl Plan {
    /// A plan for `paths` (slot i: `paths[i]`) into messages of type `name`.
    pub fn new(set: &Descriptors, name: &str, paths: &[&str]) -> Result<Plan, String> {
        let root = format!(".{}", name.trim_start_matches('.'));
        let mut out = Vec::new();
        for (slot, path) in paths.iter().enumerate() {
            let mut ty = root.clone();
            let mut steps = Vec::new();
            let mut time = false;
            let parts: Vec<Part> = path_parts(path)?;
            for (i, p) in parts.iter().enumerate() {
                if time {
                    return Err(format!("`{path}`: a time has no field `{}`", p.name));
                }
                let fields = set.fields(&ty)?;
                let Some(f) = fields.iter().find(|f| f.name == p.name) else {
                    let names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
                    return Err(format!("`{}` has no field `{}` (its fields: {}); its numeric fields: {}", ty.trim_start_matches('.'), p.name, names.join(", "), set.numeric_paths(name).unwrap_or_default().join(", ")));
                };
                match (f.repeated, p.index) {
                    (false, Some(_)) => return Err(format!("`{}` is not an array", p.name)),
                    (true, None) => return Err(format!("`{path}`: `{}` is an array: name one element (`[0]`, `[-1]`)", p.name)),
                    _ => {}
                }
                steps.push((f.number, f.ty, p.index));
                let last = i + 1 == parts.len();
                match f.ty {
                    MESSAGE if is_time(&f.type_name) => time = true,
                    MESSAGE if last => return Err(format!("`{path}` is a `{}` message, not a number: name one of its fields", f.type_name.trim_start_matches('.'))),
                    MESSAGE => ty = f.type_name.clone(),
                    STRING | BYTES => return Err(format!("`{}` is a {}, not a number", p.name, if f.ty == STRING { "string" } else { "bytes field" })),
                    GROUP => return Err(format!("`{}` is a group (not read)", p.name)),
                    _ if !last => return Err(format!("`{path}`: `{}` is a number, it has no fields", p.name)),
                    _ => {}
                }
            }
            out.push(Resolved { steps, slot });
        }
        Ok(Plan { paths: out })
    }

    /// Decode one message into `out` (NaN where an element is not there).
    pub fn decode(&self, data: &[u8], out: &mut [f64]) -> Result<(), String> {
        for r in &self.paths {
            out[r.slot] = value_at(data, &r.steps, 0)?;
        }
        Ok(())
    }
}

/// The value at `steps` in the message `data` (proto3: an absent scalar is 0).
fn value_at(data: &[u8], steps: &[PathStep], depth: usize) -> Result<f64, String> {
    if depth > 64 {
        return Err("messages nested more than 64 deep".into());
    }
    let Some(&(number, ty, index)) = steps.first() else {
        // At a Timestamp / Duration: seconds (1) + nanos (2).
        let sec = value_at(data, &[(1, INT64, None)], depth + 1)?;
        let nanos = value_at(data, &[(2, INT32, None)], depth + 1)?;
        return Ok(sec + nanos * 1e-9);
    };
    let rest = &steps[1..];
    // The occurrences of the field, in order (a packed run of scalars counts each element).
    let mut found: Option<f64> = None;
    let mut count = 0i64;
    let pass = |target: Option<i64>, found: &mut Option<f64>, count: &mut i64| -> Result<(), String> {
        let mut w = Wire { b: data, at: 0 };
        while !w.done() {
            let (n, wire) = w.key()?;
            let raw = w.value(wire)?;
            if n != number {
                continue;
            }
            match (ty, raw) {
                (MESSAGE, Raw::Bytes(b)) => {
                    if target.is_none_or(|k| k == *count) {
                        // Later occurrences of a singular message merge: their fields win.
                        let v = value_at(b, rest, depth + 1)?;
                        if target.is_some() || rest.is_empty() || field_present(b, rest)? {
                            *found = Some(v);
                        }
                    }
                    *count += 1;
                }
                (_, Raw::Bytes(b)) if ty != STRING && ty != BYTES => {
                    // A packed repeated scalar.
                    let mut p = Wire { b, at: 0 };
                    while !p.done() {
                        let v = match ty {
                            DOUBLE | FIXED64 | SFIXED64 => scalar(ty, Raw::Fixed64(u64::from_le_bytes(p.bytes(8)?.try_into().map_err(|_| "short")?))),
                            FLOAT | FIXED32 | SFIXED32 => scalar(ty, Raw::Fixed32(u32::from_le_bytes(p.bytes(4)?.try_into().map_err(|_| "short")?))),
                            _ => scalar(ty, Raw::Varint(p.varint()?)),
                        }?;
                        if target.is_none_or(|k| k == *count) {
                            *found = Some(v);
                        }
                        *count += 1;
                    }
                }
                (_, raw) => {
                    let v = scalar(ty, raw)?;
                    if target.is_none_or(|k| k == *count) {
                        *found = Some(v);
                    }
                    *count += 1;
                }
            }
        }
        Ok(())
    };
    match index {
        Some(k) if k < 0 => {
            // From the end: count first.
            let mut n = 0i64;
            let mut ignore = None;
            pass(Some(i64::MIN), &mut ignore, &mut n)?;
            if n + k < 0 {
                return Ok(f64::NAN);
            }
            pass(Some(n + k), &mut found, &mut count)?;
        }
        _ => pass(index, &mut found, &mut count)?,
    }
    Ok(match (found, index) {
        (Some(v), _) => v,
        // A missing element; an absent singular field is its default.
        (None, Some(_)) => f64::NAN,
        (None, None) => 0.0,
    })
}

/// Whether a (sub)message sets the field on the path's first step.
fn field_present(data: &[u8], steps: &[PathStep]) -> Result<bool, String> {
    let Some(&(number, ..)) = steps.first() else {
        return Ok(true);
    };
    let mut w = Wire { b: data, at: 0 };
    while !w.done() {
        let (n, wire) = w.key()?;
        w.value(wire)?;
        if n == number {
            return Ok(true);
        }
    }
    Ok(false)
}

fn scalar(ty: u32, raw: Raw<'_>) -> Result<f64, String> {
    Ok(match (ty, raw) {
        (DOUBLE, Raw::Fixed64(v)) => f64::from_bits(v),
        (FLOAT, Raw::Fixed32(v)) => f64::from(f32::from_bits(v)),
        (FIXED64, Raw::Fixed64(v)) => v as f64,
        (SFIXED64, Raw::Fixed64(v)) => v as i64 as f64,
        (FIXED32, Raw::Fixed32(v)) => f64::from(v),
        (SFIXED32, Raw::Fixed32(v)) => f64::from(v as i32),
        (INT64 | ENUM, Raw::Varint(v)) => v as i64 as f64,
        (INT32, Raw::Varint(v)) => f64::from(v as i32),
        (UINT64, Raw::Varint(v)) => v as f64,
        (UINT32, Raw::Varint(v)) => f64::from(v as u32),
        (BOOL, Raw::Varint(v)) => f64::from(u8::from(v != 0)),
        (SINT32 | SINT64, Raw::Varint(v)) => ((v >> 1) as i64 ^ -((v & 1) as i64)) as f64,
        (ty, raw) => return Err(format!("a field of type {ty} on the wire as {raw:?}: the message does not match its schema")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wire-format writing, for descriptors and messages by hand.
    fn key(n: u32, wire: u8, out: &mut Vec<u8>) {
        varint(u64::from(n) << 3 | u64::from(wire), out);
    }
    fn varint(mut v: u64, out: &mut Vec<u8>) {
        while v >= 0x80 {
            out.push((v as u8) | 0x80);
            v >>= 7;
        }
        out.push(v as u8);
    }
    fn bytes(n: u32, b: &[u8], out: &mut Vec<u8>) {
        key(n, 2, out);
        varint(b.len() as u64, out);
        out.extend_from_slice(b);
    }
    fn field_desc(name: &str, number: u32, ty: u32, repeated: bool, type_name: &str) -> Vec<u8> {
        let mut f = Vec::new();
        bytes(1, name.as_bytes(), &mut f);
        key(3, 0, &mut f);
        varint(u64::from(number), &mut f);
        key(4, 0, &mut f);
        varint(if repeated { 3 } else { 1 }, &mut f);
        key(5, 0, &mut f);
        varint(u64::from(ty), &mut f);
        if !type_name.is_empty() {
            bytes(6, type_name.as_bytes(), &mut f);
        }
        f
    }

    #[test]
    fn fields_of_a_message_by_its_descriptors() {
        // package p; message V { double x = 1; sint32 k = 2; repeated float r = 3; }
        // message M { V v = 1; repeated V vs = 2; google.protobuf.Timestamp t = 3; }
        let mut v = Vec::new();
        bytes(1, b"V", &mut v);
        bytes(2, &field_desc("x", 1, DOUBLE, false, ""), &mut v);
        bytes(2, &field_desc("k", 2, SINT32, false, ""), &mut v);
        bytes(2, &field_desc("r", 3, FLOAT, true, ""), &mut v);
        let mut m = Vec::new();
        bytes(1, b"M", &mut m);
        bytes(2, &field_desc("v", 1, MESSAGE, false, ".p.V"), &mut m);
        bytes(2, &field_desc("vs", 2, MESSAGE, true, ".p.V"), &mut m);
        bytes(2, &field_desc("t", 3, MESSAGE, false, ".google.protobuf.Timestamp"), &mut m);
        let mut file = Vec::new();
        bytes(2, b"p", &mut file);
        bytes(4, &v, &mut file);
        bytes(4, &m, &mut file);
        let mut set = Vec::new();
        bytes(1, &file, &mut set);
        let d = Descriptors::parse(&set).unwrap();
        assert_eq!(d.numeric_paths("p.M").unwrap(), ["v.x", "v.k", "v.r[i]", "vs[i].x", "vs[i].k", "vs[i].r[i]", "t"]);
        // A message: v { x: 1.5, k: -3, r: [packed 1, 2] }, vs [{x: 7}, {x: 8}], t { 2 s, 5e8 ns }.
        let sub = |x: f64| {
            let mut s = Vec::new();
            key(1, 1, &mut s);
            s.extend_from_slice(&x.to_le_bytes());
            s
        };
        let mut vv = sub(1.5);
        key(2, 0, &mut vv);
        varint(5, &mut vv); // zig-zag -3
        let mut packed = Vec::new();
        packed.extend_from_slice(&1f32.to_le_bytes());
        packed.extend_from_slice(&2f32.to_le_bytes());
        bytes(3, &packed, &mut vv);
        let mut msg = Vec::new();
        bytes(1, &vv, &mut msg);
        bytes(2, &sub(7.0), &mut msg);
        bytes(2, &sub(8.0), &mut msg);
        let mut t = Vec::new();
        key(1, 0, &mut t);
        varint(2, &mut t);
        key(2, 0, &mut t);
        varint(500_000_000, &mut t);
        bytes(3, &t, &mut msg);
        let plan = Plan::new(&d, "p.M", &["v.x", "v.k", "v.r[-1]", "vs[0].x", "vs[-1].x", "t", "vs[5].x", "vs[1].k"]).unwrap();
        let mut out = [0.0; 8];
        plan.decode(&msg, &mut out).unwrap();
        assert_eq!(&out[..6], &[1.5, -3.0, 2.0, 7.0, 8.0, 2.5]);
        assert!(out[6].is_nan(), "no element 5");
        assert_eq!(out[7], 0.0, "an absent scalar is 0");
        assert!(Plan::new(&d, "p.M", &["v.y"]).unwrap_err().contains("its fields: x, k, r"));
        assert!(Plan::new(&d, "p.M", &["vs.x"]).unwrap_err().contains("name one element"));
        assert!(Descriptors::parse(&[0x0a, 0x05, 1]).is_err(), "cut short");
    }
}
