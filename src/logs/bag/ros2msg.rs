//! ROS 2 message definitions (`ros2msg`, as rosbag2 and MCAP store them): the
//! main type's fields, then each dependency after a line of `=` and
//! `MSG: pkg/Type`. Constants are skipped; defaults are ignored.

use std::collections::HashMap;

/// A field's type.
#[derive(Debug, Clone, PartialEq)]
pub enum Type {
    /// A primitive number (`bool` and `byte`/`char` included).
    Primitive(Primitive),
    /// `string`, `wstring`, bounded or not.
    String { wide: bool },
    /// A message type, by its full name (`geometry_msgs/Point`).
    Message(String),
}

/// The primitive types of CDR.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Primitive {
    Bool,
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Primitive {
    /// Its size in bytes (also its CDR alignment).
    pub fn size(self) -> usize {
        match self {
            Primitive::Bool | Primitive::I8 | Primitive::U8 => 1,
            Primitive::I16 | Primitive::U16 => 2,
            Primitive::I32 | Primitive::U32 | Primitive::F32 => 4,
            Primitive::I64 | Primitive::U64 | Primitive::F64 => 8,
        }
    }
}

/// How many of a field there are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Count {
    One,
    /// `T[N]`.
    Fixed(usize),
    /// `T[]` or `T[<=N]`: a u32 length first.
    Sequence,
}

/// One field of a message.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub name: String,
    pub ty: Type,
    pub count: Count,
}

/// Every message type of one schema, by full name; `root` is the main one.
#[derive(Debug, Clone)]
pub struct Schema {
    pub root: String,
    pub types: HashMap<String, Vec<Field>>,
}

/// The longest fixed array accepted (a corrupt schema must not make the
/// decoder loop over billions of elements).
pub const MAX_FIXED: usize = 1 << 20;

/// The member rosidl adds to a message type without fields (IDL structs
/// cannot be empty): not a field of the definition, so not listed.
const EMPTY_STRUCT_MEMBER: &str = "structure_needs_at_least_one_member";

/// `pkg/msg/Type` and `pkg/Type` name the same type.
pub fn normalise(name: &str) -> String {
    let parts: Vec<&str> = name.split('/').collect();
    match parts.as_slice() {
        [pkg, "msg", ty] => format!("{pkg}/{ty}"),
        _ => name.to_string(),
    }
}

/// Parse a schema whose main type is `root` (its full name, as the channel's
/// schema names it).
pub fn parse(root: &str, text: &str) -> Result<Schema, String> {
    if let Some(text) = service_event(root, text) {
        return parse_types(root, &text);
    }
    parse_types(root, text)
}

/// The message a service's events are recorded as (`pkg/srv/Name_Event`,
/// whose schema is the service's `.srv`: request, `---`, response), as
/// rosidl generates it: the event's info, then at most one request and one
/// response.
fn service_event(root: &str, text: &str) -> Option<String> {
    let base = root.strip_suffix("_Event").filter(|b| b.contains("/srv/"))?;
    let separator = "=".repeat(80);
    let (srv, dependencies) = match text.find(&format!("\n{separator}")) {
        Some(i) => (&text[..i + 1], &text[i + 1..]),
        None => (text, ""),
    };
    let mut lines = srv.lines();
    let request: Vec<&str> = lines.by_ref().take_while(|l| l.trim() != "---").collect();
    let response: Vec<&str> = lines.collect();
    if request.len() == srv.lines().count() {
        return None;
    }
    let block = |name: &str, lines: &[&str]| format!("{separator}\nMSG: {name}\n{}\n", lines.join("\n"));
    Some(format!(
        "service_msgs/ServiceEventInfo info\n{base}_Request[<=1] request\n{base}_Response[<=1] response\n{}{}{}{dependencies}",
        block("service_msgs/ServiceEventInfo", &["uint8 event_type", "builtin_interfaces/Time stamp", "char[16] client_gid", "int64 sequence_number"]),
        block(&format!("{base}_Request"), &request),
        block(&format!("{base}_Response"), &response),
    ))
}

fn parse_types(root: &str, text: &str) -> Result<Schema, String> {
    let root = normalise(root);
    let package = root.split('/').next().unwrap_or("").to_string();
    let mut types = HashMap::new();
    let mut current = root.clone();
    let mut fields = Vec::new();
    let mut current_package = package;
    for (number, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if line.chars().all(|c| c == '=') && line.len() >= 3 {
            types.insert(std::mem::take(&mut current), std::mem::take(&mut fields));
            continue;
        }
        if let Some(name) = line.strip_prefix("MSG:") {
            current = normalise(name.trim());
            current_package = current.split('/').next().unwrap_or("").to_string();
            continue;
        }
        let mut words = line.split_whitespace();
        let (Some(ty), Some(name)) = (words.next(), words.next()) else {
            return Err(format!("line {}: `{line}` is not a field (expected `TYPE NAME`)", number + 1));
        };
        // A constant (`int32 X=1`, `string S="a"`): no field in the message.
        if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
            continue;
        }
        let (base, count) = match ty.find('[') {
            Some(i) => {
                let inside = ty[i + 1..].strip_suffix(']').ok_or_else(|| format!("line {}: `{ty}` has no closing `]`", number + 1))?;
                let count = if inside.is_empty() || inside.starts_with("<=") {
                    Count::Sequence
                } else {
                    let n: usize = inside.parse().map_err(|_| format!("line {}: `{ty}`: `{inside}` is not an array size", number + 1))?;
                    if n > MAX_FIXED {
                        return Err(format!("line {}: `{ty}`: arrays of more than {MAX_FIXED} elements are not read", number + 1));
                    }
                    Count::Fixed(n)
                };
                (&ty[..i], count)
            }
            None => (ty, Count::One),
        };
        fields.push(Field { name: name.to_string(), ty: base_type(base, &current_package), count });
    }
    types.insert(current, fields);
    types.remove("");
    // rosidl gives a message type without fields one byte on the wire.
    for fields in types.values_mut() {
        if fields.is_empty() {
            fields.push(Field { name: EMPTY_STRUCT_MEMBER.into(), ty: Type::Primitive(Primitive::U8), count: Count::One });
        }
    }
    let schema = Schema { root, types };
    // Every referenced type is defined (or is one of the builtins).
    for fields in schema.types.values() {
        for f in fields {
            if let Type::Message(name) = &f.ty {
                if !schema.types.contains_key(name) && builtin(name).is_none() {
                    return Err(format!("the schema uses `{name}` (field `{}`) without its definition", f.name));
                }
            }
        }
    }
    if !schema.types.contains_key(&schema.root) {
        return Err(format!("the schema does not define `{}`", schema.root));
    }
    Ok(schema)
}

/// The type a field's type word names (its array suffix taken off), in
/// the package of the type that has the field.
pub(super) fn base_type(base: &str, package: &str) -> Type {
    let base = base.split("<=").next().unwrap_or(base);
    let p = match base {
        "bool" => Primitive::Bool,
        "byte" | "uint8" => Primitive::U8,
        // ROS 2's `char`: "unsigned char" in its own type support (rosidl
        // introspection); rosbags reads it signed.
        "char" => Primitive::U8,
        "int8" => Primitive::I8,
        "int16" => Primitive::I16,
        "uint16" => Primitive::U16,
        "int32" => Primitive::I32,
        "uint32" => Primitive::U32,
        "int64" => Primitive::I64,
        "uint64" => Primitive::U64,
        "float32" => Primitive::F32,
        "float64" => Primitive::F64,
        "string" => return Type::String { wide: false },
        "wstring" => return Type::String { wide: true },
        "time" => return Type::Message("builtin_interfaces/Time".into()),
        "duration" => return Type::Message("builtin_interfaces/Duration".into()),
        "Header" => return Type::Message("std_msgs/Header".into()),
        other if other.contains('/') => return Type::Message(normalise(other)),
        other => return Type::Message(format!("{package}/{other}")),
    };
    Type::Primitive(p)
}

/// The fields of a builtin type a schema may use without defining it.
pub fn builtin(name: &str) -> Option<Vec<Field>> {
    let prim = |name: &str, p| Field { name: name.into(), ty: Type::Primitive(p), count: Count::One };
    match name {
        "builtin_interfaces/Time" | "builtin_interfaces/Duration" => Some(vec![prim("sec", Primitive::I32), prim("nanosec", Primitive::U32)]),
        _ => None,
    }
}

impl Schema {
    /// The fields of type `name`.
    pub fn fields(&self, name: &str) -> Option<std::borrow::Cow<'_, [Field]>> {
        match self.types.get(name) {
            Some(f) => Some(std::borrow::Cow::Borrowed(f.as_slice())),
            None => builtin(name).map(std::borrow::Cow::Owned),
        }
    }

    /// Every numeric field path of the main type (`pose.pose.position.x`,
    /// `ranges[i]`), for `stlc inspect` and for errors that list them.
    pub fn numeric_paths(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.collect(&self.root, String::new(), 0, &mut out);
        out
    }

    fn collect(&self, ty: &str, prefix: String, depth: usize, out: &mut Vec<String>) {
        let Some(fields) = self.fields(ty) else { return };
        if depth > 32 {
            return;
        }
        for f in fields.iter() {
            let mut path = if prefix.is_empty() { f.name.clone() } else { format!("{prefix}.{}", f.name) };
            if f.count != Count::One {
                path.push_str("[i]");
            }
            match &f.ty {
                Type::Primitive(_) if f.name == EMPTY_STRUCT_MEMBER => {}
                Type::Primitive(_) => out.push(path),
                Type::String { .. } => {}
                Type::Message(name) => self.collect(name, path, depth + 1, out),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dependencies_constants_arrays_and_builtins() {
        let text = "std_msgs/Header header\nint32 MODE=3\nfloat64[36] covariance\nuint8[] data\nstring<=8 name\nPoint p # same package\n\
                    ================================================================================\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
                    ================================================================================\nMSG: my_msgs/Point\nfloat64 x 0.5\nfloat64 y\n";
        let s = parse("my_msgs/msg/Thing", text).unwrap();
        let root = &s.types["my_msgs/Thing"];
        assert_eq!(root.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(), ["header", "covariance", "data", "name", "p"]);
        assert_eq!(root[1].count, Count::Fixed(36));
        assert_eq!(root[2].count, Count::Sequence);
        assert_eq!(root[4].ty, Type::Message("my_msgs/Point".into()));
        assert_eq!(s.numeric_paths(), ["header.stamp.sec", "header.stamp.nanosec", "covariance[i]", "data[i]", "p.x", "p.y"]);
        assert!(parse("a/B", "c/D d\n").unwrap_err().contains("without its definition"));
    }
}
