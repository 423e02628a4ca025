//! ROS 2 messages in CDR (XCDR1, as rosbag2 stores them): a 4-byte
//! encapsulation header (0x00 0x01 little-endian, 0x00 0x00 big-endian), then
//! the fields in order, each primitive aligned to its size (counted from after
//! the header), strings and sequences with a u32 length first. Only the fields
//! a plan names are decoded; the rest are skipped by their sizes.

use super::ros2msg::{Count, Field, Primitive, Schema, Type};

/// One step of a field path: a field of a message, or an element of an array
/// (negative from the end: `[-1]` is the last).
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    Field(usize),
    Element(i64),
}

/// The fields to decode from one message type: each path, resolved against the
/// schema, and the slot its value goes to.
#[derive(Debug, Clone)]
pub struct Plan {
    paths: Vec<(Vec<Step>, usize)>,
}

/// A field path as written after the topic: `pose.pose.position.x`,
/// `ranges[0]`, `points[-1].x`. A path that ends at a `builtin_interfaces/Time`
/// or `Duration` reads it as seconds.
pub fn resolve(schema: &Schema, path: &str) -> Result<Vec<Step>, String> {
    let mut ty = schema.root.clone();
    let mut steps = Vec::new();
    let mut element_pending = false;
    for part in path.split('.') {
        let (name, index) = match part.find('[') {
            Some(i) => {
                let inner = part[i + 1..].strip_suffix(']').ok_or_else(|| format!("`{part}`: expected `]`"))?;
                let k: i64 = inner.trim().parse().map_err(|_| format!("`{part}`: `{inner}` is not an index"))?;
                (&part[..i], Some(k))
            }
            None => (part, None),
        };
        if element_pending {
            return Err(format!("`{path}`: an array needs an index (`[0]`, `[-1]`) before `.{part}`"));
        }
        let fields = schema.fields(&ty).ok_or_else(|| format!("no type `{ty}` in the schema"))?;
        let Some(i) = fields.iter().position(|f| f.name == name) else {
            let names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
            return Err(format!("`{ty}` has no field `{name}` (its fields: {})", names.join(", ")));
        };
        let field = &fields[i];
        steps.push(Step::Field(i));
        match (field.count, index) {
            (Count::One, Some(_)) => return Err(format!("`{name}` is not an array")),
            (Count::One, None) => {}
            (_, Some(k)) => steps.push(Step::Element(k)),
            (_, None) => element_pending = true,
        }
        match &field.ty {
            Type::Message(m) => ty = m.clone(),
            Type::String { .. } => return Err(format!("`{name}` is a string, not a number")),
            Type::Primitive(_) => ty = String::new(),
        }
    }
    if element_pending {
        return Err(format!("`{path}` is an array: name one element (`[0]`, `[-1]`)"));
    }
    if !ty.is_empty() && !matches!(ty.as_str(), "builtin_interfaces/Time" | "builtin_interfaces/Duration") {
        return Err(format!("`{path}` is a `{ty}` message, not a number: name one of its fields"));
    }
    Ok(steps)
}

impl Plan {
    /// Paths and the slots their values go to.
    pub fn new(paths: Vec<(Vec<Step>, usize)>) -> Plan {
        Plan { paths }
    }

    /// Decode a message of the schema's main type into `out` (one slot per path).
    pub fn decode(&self, schema: &Schema, data: &[u8], out: &mut [f64]) -> Result<(), String> {
        if data.len() < 4 {
            return Err(format!("{} bytes: shorter than the CDR header", data.len()));
        }
        let little = match (data[0], data[1]) {
            (0, 1) => true,
            (0, 0) => false,
            (a, b) => return Err(format!("encapsulation {a:#04x} {b:#04x} is not plain CDR (little- or big-endian XCDR1)")),
        };
        let mut r = Reader { data: &data[4..], at: 0, little };
        let wanted: Vec<(&[Step], usize)> = self.paths.iter().map(|(p, s)| (p.as_slice(), *s)).collect();
        r.message(schema, &schema.root, &wanted, out, 0)
    }
}

struct Reader<'a> {
    data: &'a [u8],
    at: usize,
    little: bool,
}

/// Nesting depth of messages (a recursive schema must not recurse forever).
const MAX_DEPTH: usize = 64;

impl Reader<'_> {
    fn align(&mut self, n: usize) {
        let rem = self.at % n;
        if rem != 0 {
            self.at += n - rem;
        }
    }

    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self.at.checked_add(n).filter(|e| *e <= self.data.len()).ok_or_else(|| format!("the message ends at byte {} where its schema needs {} more", self.data.len() + 4, (self.at + n).saturating_sub(self.data.len())))?;
        let s = &self.data[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u32(&mut self) -> Result<u32, String> {
        self.align(4);
        let little = self.little;
        let b: [u8; 4] = self.take(4)?.try_into().map_err(|_| "short read")?;
        Ok(if little { u32::from_le_bytes(b) } else { u32::from_be_bytes(b) })
    }

    fn primitive(&mut self, p: Primitive) -> Result<f64, String> {
        let n = p.size();
        self.align(n);
        let little = self.little;
        let b = self.take(n)?;
        let mut buf = [0u8; 8];
        if little {
            buf[..n].copy_from_slice(b);
        } else {
            for (i, v) in b.iter().rev().enumerate() {
                buf[i] = *v;
            }
        }
        let le = u64::from_le_bytes(buf);
        Ok(match p {
            Primitive::Bool => f64::from(u8::from(le != 0)),
            Primitive::U8 => le as u8 as f64,
            Primitive::I8 => le as u8 as i8 as f64,
            Primitive::U16 => le as u16 as f64,
            Primitive::I16 => le as u16 as i16 as f64,
            Primitive::U32 => le as u32 as f64,
            Primitive::I32 => le as u32 as i32 as f64,
            Primitive::U64 => le as f64,
            Primitive::I64 => le as i64 as f64,
            Primitive::F32 => f32::from_bits(le as u32) as f64,
            Primitive::F64 => f64::from_bits(le),
        })
    }

    fn skip_string(&mut self, wide: bool) -> Result<(), String> {
        let n = self.u32()? as usize;
        let bytes = if wide { n.checked_mul(4).ok_or("string length overflows")? } else { n };
        self.take(bytes).map(|_| ())
    }

    /// Decode the fields of message type `ty` that `wanted` names (paths
    /// relative to it) into their slots, skipping the rest.
    fn message(&mut self, schema: &Schema, ty: &str, wanted: &[(&[Step], usize)], out: &mut [f64], depth: usize) -> Result<(), String> {
        if depth > MAX_DEPTH {
            return Err(format!("messages nested more than {MAX_DEPTH} deep"));
        }
        let fields = schema.fields(ty).ok_or_else(|| format!("no type `{ty}` in the schema"))?;
        for (i, field) in fields.iter().enumerate() {
            let here: Vec<(&[Step], usize)> = wanted.iter().filter(|(p, _)| p.first() == Some(&Step::Field(i))).map(|(p, s)| (&p[1..], *s)).collect();
            match field.count {
                Count::One => self.one(schema, field, &here, out, depth)?,
                Count::Fixed(n) => self.array(schema, field, n, &here, out, depth)?,
                Count::Sequence => {
                    let n = self.u32()? as usize;
                    // Each element takes at least one byte: a count beyond the
                    // message is corrupt, not a loop to run.
                    if n > self.data.len() {
                        return Err(format!("sequence `{}` claims {n} elements in a {}-byte message", field.name, self.data.len() + 4));
                    }
                    self.array(schema, field, n, &here, out, depth)?
                }
            }
        }
        Ok(())
    }

    fn one(&mut self, schema: &Schema, field: &Field, wanted: &[(&[Step], usize)], out: &mut [f64], depth: usize) -> Result<(), String> {
        match &field.ty {
            Type::Primitive(p) => {
                let v = self.primitive(*p)?;
                for (_, slot) in wanted {
                    out[*slot] = v;
                }
            }
            Type::String { wide } => self.skip_string(*wide)?,
            Type::Message(m) => {
                // A path that ends here reads a Time or Duration as seconds.
                let (ends, deeper): (Vec<_>, Vec<_>) = wanted.iter().partition(|(p, _)| p.is_empty());
                if ends.is_empty() {
                    self.message(schema, m, &deeper, out, depth + 1)?;
                } else {
                    let sec = self.primitive(Primitive::I32)?;
                    let nanosec = self.primitive(Primitive::U32)?;
                    for (_, slot) in ends {
                        out[slot] = sec + nanosec * 1e-9;
                    }
                }
            }
        }
        Ok(())
    }

    fn array(&mut self, schema: &Schema, field: &Field, n: usize, wanted: &[(&[Step], usize)], out: &mut [f64], depth: usize) -> Result<(), String> {
        // Skipped primitive arrays in one step.
        if let (Type::Primitive(p), true) = (&field.ty, wanted.is_empty()) {
            let size = p.size();
            self.align(size);
            return self.take(n.checked_mul(size).ok_or("array size overflows")?).map(|_| ());
        }
        for e in 0..n {
            let at_e: Vec<(&[Step], usize)> = wanted
                .iter()
                .filter(|(p, _)| match p.first() {
                    Some(Step::Element(k)) => (if *k < 0 { n as i64 + k } else { *k }) == e as i64,
                    _ => false,
                })
                .map(|(p, s)| (&p[1..], *s))
                .collect();
            self.one(schema, field, &at_e, out, depth)?;
        }
        // An index past the end: the value is missing in this message.
        for (p, slot) in wanted {
            if let Some(Step::Element(k)) = p.first() {
                let k = if *k < 0 { n as i64 + k } else { *k };
                if k < 0 || k >= n as i64 {
                    out[*slot] = f64::NAN;
                }
            }
        }
        Ok(())
    }
}
