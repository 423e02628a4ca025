//! JSON messages (MCAP's `json` encoding, as Foxglove writes them): each
//! message one JSON object, a state a path into it. A `jsonschema` schema, if
//! the channel has one, checks the paths before the first message and lists
//! the fields when one is not there.

use super::{path_parts, Part};

/// The paths to read from each message.
#[derive(Debug, Clone)]
pub struct Plan {
    paths: Vec<Vec<Part>>,
}

impl Plan {
    /// A plan for `paths` (slot i: `paths[i]`), checked against the schema if there is one.
    pub fn new(schema: Option<&serde_json::Value>, paths: &[&str]) -> Result<Plan, String> {
        let mut out = Vec::new();
        for path in paths {
            let parts = path_parts(path)?;
            if let Some(schema) = schema {
                check(schema, &parts, path)?;
            }
            out.push(parts);
        }
        Ok(Plan { paths: out })
    }

    /// The values of one message: a number, a bool as 0/1, a
    /// `{sec, nanosec}` (or `nsec`) time as seconds; NaN where the message
    /// has no such field or element.
    pub fn decode(&self, data: &[u8], out: &mut [f64]) -> Result<(), String> {
        let message: serde_json::Value = serde_json::from_slice(data).map_err(|e| format!("not JSON: {e}"))?;
        for (slot, parts) in self.paths.iter().enumerate() {
            let mut v = &message;
            let mut found = true;
            for p in parts {
                let next = v.get(&p.name).and_then(|f| match p.index {
                    None => Some(f),
                    Some(k) => {
                        let a = f.as_array()?;
                        let k = if k < 0 { a.len() as i64 + k } else { k };
                        usize::try_from(k).ok().and_then(|k| a.get(k))
                    }
                });
                match next {
                    Some(n) => v = n,
                    None => {
                        found = false;
                        break;
                    }
                }
            }
            out[slot] = if !found {
                f64::NAN
            } else {
                match v {
                    serde_json::Value::Number(n) => n.as_f64().unwrap_or(f64::NAN),
                    serde_json::Value::Bool(b) => f64::from(u8::from(*b)),
                    serde_json::Value::Object(o) if o.contains_key("sec") => {
                        let sec = o.get("sec").and_then(|s| s.as_f64()).unwrap_or(f64::NAN);
                        let ns = o.get("nanosec").or_else(|| o.get("nsec")).and_then(|s| s.as_f64()).unwrap_or(0.0);
                        sec + ns * 1e-9
                    }
                    other => return Err(format!("`{}` is {}, not a number", render(parts), kind(other))),
                }
            };
        }
        Ok(())
    }
}

fn render(parts: &[Part]) -> String {
    parts.iter().map(|p| p.index.map_or(p.name.clone(), |k| format!("{}[{k}]", p.name))).collect::<Vec<_>>().join(".")
}

fn kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
        _ => "a value",
    }
}

/// A path checked against a JSON schema's `properties` (and `items`).
fn check(schema: &serde_json::Value, parts: &[Part], path: &str) -> Result<(), String> {
    let mut s = schema;
    for p in parts {
        let props = s.get("properties").and_then(|p| p.as_object());
        let Some(field) = props.and_then(|props| props.get(&p.name)) else {
            let names: Vec<&str> = props.map(|p| p.keys().map(String::as_str).collect()).unwrap_or_default();
            return Err(format!("`{path}`: the schema has no field `{}` (its fields: {})", p.name, names.join(", ")));
        };
        s = field;
        if p.index.is_some() {
            s = s.get("items").ok_or_else(|| format!("`{path}`: `{}` is not an array in the schema", p.name))?;
        }
    }
    match s.get("type").and_then(|t| t.as_str()) {
        Some("string") => Err(format!("`{path}` is a string, not a number")),
        Some("array") => Err(format!("`{path}` is an array: name one element (`[0]`, `[-1]`)")),
        _ => Ok(()),
    }
}

/// Every numeric (number, integer, boolean) path of a JSON schema.
pub fn numeric_paths(schema: &serde_json::Value) -> Vec<String> {
    fn walk(s: &serde_json::Value, prefix: &str, depth: usize, out: &mut Vec<String>) {
        if depth > 32 {
            return;
        }
        match s.get("type").and_then(|t| t.as_str()) {
            Some("number" | "integer" | "boolean") => out.push(prefix.to_string()),
            Some("array") => {
                if let Some(items) = s.get("items") {
                    walk(items, &format!("{prefix}[i]"), depth + 1, out);
                }
            }
            _ => {
                for (name, field) in s.get("properties").and_then(|p| p.as_object()).into_iter().flatten() {
                    let path = if prefix.is_empty() { name.clone() } else { format!("{prefix}.{name}") };
                    walk(field, &path, depth + 1, out);
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(schema, "", 0, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_into_json_messages() {
        let plan = Plan::new(None, &["pose.position.x", "ranges[-1]", "ok", "stamp", "missing"]).unwrap();
        let mut out = [0.0; 5];
        plan.decode(br#"{"pose":{"position":{"x":1.5}},"ranges":[1,2,3],"ok":true,"stamp":{"sec":2,"nsec":500000000}}"#, &mut out).unwrap();
        assert_eq!(&out[..4], &[1.5, 3.0, 1.0, 2.5]);
        assert!(out[4].is_nan());
        assert!(plan.decode(br#"{"pose":{"position":{"x":"a"}}}"#, &mut out).unwrap_err().contains("is a string"));
        let schema = serde_json::json!({"type":"object","properties":{"x":{"type":"number"},"name":{"type":"string"},"v":{"type":"array","items":{"type":"number"}}}});
        assert!(Plan::new(Some(&schema), &["y"]).unwrap_err().contains("its fields: "));
        assert!(Plan::new(Some(&schema), &["name"]).unwrap_err().contains("string"));
        assert_eq!(numeric_paths(&schema).len(), 2);
    }
}
