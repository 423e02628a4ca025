//! ROS 2 messages in CDR (XCDR1, as rosbag2 stores them): a 4-byte
//! encapsulation header (0x00 0x01 little-endian, 0x00 0x00 big-endian), then
//! the fields in order, each primitive aligned to its size (counted from after
//! the header), strings and sequences with a u32 length first. Only the fields
//! a plan names are decoded; the rest are skipped by their sizes.

use std::collections::HashMap;

use super::ros2msg::{Count, Primitive, Schema, Type};

/// One step of a field path: a field of a message, or an element of an array
/// (negative from the end: `[-1]` is the last).
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    Field(usize),
    Element(i64),
}

/// The fields to decode from one message type, compiled from the schema and
/// the resolved paths: per message type a list of field operations (read into
/// slots, or skip by size), so that decoding a message allocates nothing.
#[derive(Debug, Clone)]
pub struct Plan {
    nodes: Vec<Node>,
    root: usize,
}

/// One message type, as decoded under some wanted paths (or none: skipped).
#[derive(Debug, Clone, Default)]
struct Node {
    fields: Vec<FieldOp>,
}

#[derive(Debug, Clone)]
struct FieldOp {
    count: Count,
    kind: Kind,
    take: Take,
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Prim(Primitive),
    Str {
        wide: bool,
    },
    /// A nested message; the node that skips it.
    Msg {
        skip: usize,
    },
}

/// What of a field is wanted.
#[derive(Debug, Clone)]
enum Take {
    Nothing,
    /// The field itself (not an array).
    Whole(Target),
    /// Elements of an array, by index (negative from the end).
    Elements(Vec<(i64, Target)>),
}

/// Where a wanted value goes: `slots` take a primitive (or a Time/Duration
/// as seconds), `node` decodes the wanted fields of a nested message.
#[derive(Debug, Clone, Default)]
struct Target {
    slots: Vec<usize>,
    node: Option<usize>,
    /// Every slot at or under it (NaN when the element is not in the message).
    all: Vec<usize>,
}

/// A field path as written after the topic: `pose.pose.position.x`,
/// `ranges[0]`, `points[-1].x`. A path that ends at a `builtin_interfaces/Time`
/// or `Duration` reads it as seconds.
pub fn resolve(schema: &Schema, path: &str) -> Result<Vec<Step>, String> {
    let mut ty = schema.root.clone();
    let mut steps = Vec::new();
    let mut element_pending = false;
    for part in super::path_parts(path)? {
        let (name, index) = (part.name.as_str(), part.index);
        if element_pending {
            return Err(format!("`{path}`: an array needs an index (`[0]`, `[-1]`) before `.{name}`"));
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
    /// The plan that decodes `paths` (each resolved against `schema`, with
    /// the slot its value goes to) from messages of the schema's main type.
    pub fn new(schema: &Schema, paths: Vec<(Vec<Step>, usize)>) -> Result<Plan, String> {
        let mut plan = Plan { nodes: Vec::new(), root: 0 };
        let mut skips = HashMap::new();
        let wanted: Vec<(&[Step], usize)> = paths.iter().map(|(p, s)| (p.as_slice(), *s)).collect();
        plan.root = plan.compile(schema, &schema.root, &wanted, &mut skips, 0)?;
        Ok(plan)
    }

    fn compile(&mut self, schema: &Schema, ty: &str, wanted: &[(&[Step], usize)], skips: &mut HashMap<String, usize>, depth: usize) -> Result<usize, String> {
        if depth > MAX_DEPTH {
            return Err(format!("messages nested more than {MAX_DEPTH} deep"));
        }
        if wanted.is_empty() {
            if let Some(id) = skips.get(ty) {
                return Ok(*id);
            }
        }
        let fields = schema.fields(ty).ok_or_else(|| format!("no type `{ty}` in the schema"))?;
        let id = self.nodes.len();
        self.nodes.push(Node::default());
        if wanted.is_empty() {
            // Before its fields: a type that contains itself refers to this node.
            skips.insert(ty.to_string(), id);
        }
        let mut ops = Vec::with_capacity(fields.len());
        for (i, field) in fields.iter().enumerate() {
            let here: Vec<(&[Step], usize)> = wanted.iter().filter(|(p, _)| p.first() == Some(&Step::Field(i))).map(|(p, s)| (&p[1..], *s)).collect();
            let kind = match &field.ty {
                Type::Primitive(p) => Kind::Prim(*p),
                Type::String { wide } => Kind::Str { wide: *wide },
                Type::Message(m) => Kind::Msg { skip: self.compile(schema, m, &[], skips, depth + 1)? },
            };
            let inner = match &field.ty {
                Type::Message(m) => Some(m.as_str()),
                _ => None,
            };
            let take = if here.is_empty() {
                Take::Nothing
            } else if field.count == Count::One {
                Take::Whole(self.target(schema, inner, &here, skips, depth)?)
            } else {
                let mut indices: Vec<i64> = here
                    .iter()
                    .filter_map(|(p, _)| match p.first() {
                        Some(Step::Element(k)) => Some(*k),
                        _ => None,
                    })
                    .collect();
                indices.sort_unstable();
                indices.dedup();
                let mut elements = Vec::new();
                for k in indices {
                    let at_k: Vec<(&[Step], usize)> = here.iter().filter(|(p, _)| p.first() == Some(&Step::Element(k))).map(|(p, s)| (&p[1..], *s)).collect();
                    elements.push((k, self.target(schema, inner, &at_k, skips, depth)?));
                }
                Take::Elements(elements)
            };
            ops.push(FieldOp { count: field.count, kind, take });
        }
        self.nodes[id].fields = ops;
        Ok(id)
    }

    fn target(&mut self, schema: &Schema, inner: Option<&str>, wanted: &[(&[Step], usize)], skips: &mut HashMap<String, usize>, depth: usize) -> Result<Target, String> {
        let (ends, deeper): (Vec<_>, Vec<_>) = wanted.iter().partition(|(p, _)| p.is_empty());
        let node = match (inner, deeper.is_empty()) {
            (Some(m), false) => Some(self.compile(schema, m, &deeper, skips, depth + 1)?),
            _ => None,
        };
        Ok(Target { slots: ends.iter().map(|(_, s)| *s).collect(), node, all: wanted.iter().map(|(_, s)| *s).collect() })
    }

    /// Decode a message of the schema's main type into `out` (one slot per
    /// path; NaN where an array is too short for the element named).
    pub fn decode(&self, data: &[u8], out: &mut [f64]) -> Result<(), String> {
        if data.len() < 4 {
            return Err(format!("{} bytes: shorter than the CDR header", data.len()));
        }
        let little = match (data[0], data[1]) {
            (0, 1) => true,
            (0, 0) => false,
            (a, b) => return Err(format!("encapsulation {a:#04x} {b:#04x} is not plain CDR (little- or big-endian XCDR1)")),
        };
        let mut r = Reader { data: &data[4..], at: 0, little };
        r.message(self, self.root, out, 0)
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
        let end = self
            .at
            .checked_add(n)
            .filter(|e| *e <= self.data.len())
            .ok_or_else(|| format!("the message ends at byte {} where its schema needs {} more", self.data.len() + 4, (self.at + n).saturating_sub(self.data.len())))?;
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

    fn message(&mut self, plan: &Plan, id: usize, out: &mut [f64], depth: usize) -> Result<(), String> {
        if depth > MAX_DEPTH {
            return Err(format!("messages nested more than {MAX_DEPTH} deep"));
        }
        for op in &plan.nodes[id].fields {
            let n = match op.count {
                Count::One => {
                    let target = match &op.take {
                        Take::Whole(t) => Some(t),
                        _ => None,
                    };
                    self.one(plan, op.kind, target, out, depth)?;
                    continue;
                }
                Count::Fixed(n) => n,
                Count::Sequence => {
                    let n = self.u32()? as usize;
                    // Each element takes at least one byte: a count beyond the
                    // message is corrupt, not a loop to run.
                    if n > self.data.len() {
                        return Err(format!("a sequence claims {n} elements in a {}-byte message", self.data.len() + 4));
                    }
                    n
                }
            };
            self.array(plan, op, n, out, depth)?;
        }
        Ok(())
    }

    fn one(&mut self, plan: &Plan, kind: Kind, target: Option<&Target>, out: &mut [f64], depth: usize) -> Result<(), String> {
        match (kind, target) {
            (Kind::Prim(p), None) => {
                self.align(p.size());
                self.take(p.size()).map(|_| ())
            }
            (Kind::Prim(p), Some(t)) => {
                let v = self.primitive(p)?;
                for slot in &t.slots {
                    out[*slot] = v;
                }
                Ok(())
            }
            (Kind::Str { wide }, _) => self.skip_string(wide),
            (Kind::Msg { skip }, None) => self.message(plan, skip, out, depth + 1),
            (Kind::Msg { skip }, Some(t)) => {
                if !t.slots.is_empty() {
                    // A path that ends here reads a Time or Duration as seconds.
                    let mark = self.at;
                    let sec = self.primitive(Primitive::I32)?;
                    let nanosec = self.primitive(Primitive::U32)?;
                    for slot in &t.slots {
                        out[*slot] = sec + nanosec * 1e-9;
                    }
                    self.at = mark;
                }
                self.message(plan, t.node.unwrap_or(skip), out, depth + 1)
            }
        }
    }

    fn array(&mut self, plan: &Plan, op: &FieldOp, n: usize, out: &mut [f64], depth: usize) -> Result<(), String> {
        let elements = match &op.take {
            Take::Elements(e) => e.as_slice(),
            _ => &[],
        };
        let index = |k: i64| if k < 0 { n as i64 + k } else { k };
        for (k, t) in elements {
            if !(0..n as i64).contains(&index(*k)) {
                // An index past the end: the value is missing in this message.
                for slot in &t.all {
                    out[*slot] = f64::NAN;
                }
            }
        }
        if n == 0 {
            // Fast-CDR writes an empty sequence as its count alone: no padding
            // to the element type's alignment (which matters for 8-byte ones).
            return Ok(());
        }
        if let Kind::Prim(p) = op.kind {
            // Primitive arrays: the wanted elements read in place, the rest skipped in one step.
            let size = p.size();
            self.align(size);
            let base = self.at;
            let bytes = n.checked_mul(size).ok_or("array size overflows")?;
            self.take(bytes)?;
            let end = self.at;
            for (k, t) in elements {
                let e = index(*k);
                if (0..n as i64).contains(&e) {
                    self.at = base + e as usize * size;
                    let v = self.primitive(p)?;
                    for slot in &t.slots {
                        out[*slot] = v;
                    }
                }
            }
            self.at = end;
            return Ok(());
        }
        for e in 0..n {
            // `[0]` and `[-1]` may name the same element: each reads it.
            let mut targets = elements.iter().filter(|(k, _)| index(*k) == e as i64).map(|(_, t)| t);
            let start = self.at;
            self.one(plan, op.kind, targets.next(), out, depth)?;
            for t in targets {
                let end = self.at;
                self.at = start;
                self.one(plan, op.kind, Some(t), out, depth)?;
                self.at = end;
            }
        }
        Ok(())
    }
}
