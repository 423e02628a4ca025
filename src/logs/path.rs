//! The one field-path grammar of every log format, the CLI and Python:
//! names separated by `.` (struct columns, nested objects, message fields:
//! `pose.x`), a name in double quotes taken whole (`"pose.x"` is one column
//! whose name has a dot, as pandas' `json_normalize` and ROS exporters write
//! them; `"a""b"` is `a"b`), and after a name an array element `[i]`
//! (`ranges[0]`, `points[-1].x`: negative from the end; bags only). A bag's
//! message path is its topic, then the path into the message:
//! `/odom.pose.pose.position.x`, `"/a.b".x`.

/// One step of a path: a name and, for an array, the element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Part {
    /// The field's or column's name.
    pub name: String,
    /// The element of an array (negative: from the end).
    pub index: Option<i64>,
}

/// The parts of `path`, and whether any name was quoted.
pub fn parse(path: &str) -> Result<(Vec<Part>, bool), String> {
    let mut parts = Vec::new();
    let mut quoted = false;
    let mut chars = path.chars().peekable();
    loop {
        let mut name = String::new();
        if chars.peek() == Some(&'"') {
            quoted = true;
            chars.next();
            loop {
                match chars.next() {
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        name.push('"');
                    }
                    Some('"') => break,
                    Some(c) => name.push(c),
                    None => return Err(format!("`{path}`: a quoted name without its closing `\"`")),
                }
            }
        } else {
            while let Some(c) = chars.next_if(|c| *c != '.' && *c != '[') {
                name.push(c);
            }
        }
        if name.is_empty() {
            return Err(format!("`{path}`: an empty name"));
        }
        let mut index = None;
        if chars.next_if_eq(&'[').is_some() {
            let inner: String = std::iter::from_fn(|| chars.next_if(|c| *c != ']')).collect();
            if chars.next().is_none() {
                return Err(format!("`{path}`: expected `]`"));
            }
            index = Some(inner.trim().parse::<i64>().map_err(|_| format!("`{path}`: `{inner}` is not an element index"))?);
        }
        parts.push(Part { name, index });
        match chars.next() {
            None => return Ok((parts, quoted)),
            Some('.') => {}
            Some(_) => return Err(format!("`{path}`: expected `.` after `{}`", parts.last().map_or("", |p| p.name.as_str()))),
        }
    }
}

/// The names of `path` (a column's or a JSON field's: no elements), and
/// whether any was quoted.
pub fn parts(path: &str) -> Result<(Vec<String>, bool), String> {
    let (parts, quoted) = parse(path)?;
    if parts.iter().any(|p| p.index.is_some()) {
        return Err(format!("`{path}`: an element `[i]` of an array is read from bags only; name a column or field"));
    }
    Ok((parts.into_iter().map(|p| p.name).collect(), quoted))
}

/// The ways `path` may name a column or field, in the order tried: its parts
/// as a struct path, then (unquoted paths with a `.` or `[` only) the whole
/// text as one flattened name.
pub fn readings(path: &str) -> Result<Vec<Vec<String>>, String> {
    let literal = !path.starts_with('"') && path.contains(['.', '[']);
    match parts(path) {
        Ok((names, quoted)) => {
            let mut out = vec![names];
            if !quoted && literal {
                out.push(vec![path.to_string()]);
            }
            Ok(out)
        }
        // `a[0]` may still be a flattened column's name.
        Err(_) if literal && !path.contains('"') => Ok(vec![vec![path.to_string()]]),
        Err(e) => Err(e),
    }
}

/// A bag's message path split into its topic and the path into the message
/// (`/odom.pose.x` → `/odom`, `pose.x`); `Err` says what is missing.
pub fn topic_path(field: &str) -> Result<(String, String), String> {
    let (parts, _) = parse(field)?;
    // The first part's text: up to the first `.` outside quotes.
    let mut in_quotes = false;
    let end = field
        .char_indices()
        .find(|(_, c)| {
            if *c == '"' {
                in_quotes = !in_quotes;
            }
            *c == '.' && !in_quotes
        })
        .map_or(field.len(), |(i, _)| i);
    let topic = &parts[0];
    if topic.index.is_some() {
        return Err(format!("`{field}`: a topic has no elements"));
    }
    let rest = field.get(end + 1..).unwrap_or("");
    if rest.is_empty() {
        return Err(format!("`{field}` names the topic `{}` but no field of its messages", topic.name));
    }
    Ok((topic.name.clone(), rest.to_string()))
}

/// `names` as one path: a name with a `.`, `[` or `"` in quotes.
pub fn join<S: AsRef<str>>(names: &[S]) -> String {
    let quote = |n: &str| if n.contains(['.', '"', '[']) || n.is_empty() { format!("\"{}\"", n.replace('"', "\"\"")) } else { n.to_string() };
    names.iter().map(|n| quote(n.as_ref())).collect::<Vec<_>>().join(".")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dots_separate_and_quotes_keep_a_name_whole() {
        assert_eq!(parts("pose.x").unwrap(), (vec!["pose".to_string(), "x".to_string()], false));
        assert_eq!(parts("\"pose.x\"").unwrap(), (vec!["pose.x".to_string()], true));
        assert_eq!(parts("a.\"b.c\".d").unwrap().0, ["a", "b.c", "d"]);
        assert_eq!(parts("\"say \"\"hi\"\"\"").unwrap().0, ["say \"hi\""]);
        for bad in ["", "a..b", "a.", "\"open", "\"a\"b", "a[x]", "a[0"] {
            assert!(parse(bad).is_err(), "{bad}");
        }
        assert_eq!(readings("pose.x").unwrap(), [vec!["pose".to_string(), "x".to_string()], vec!["pose.x".to_string()]]);
        assert_eq!(readings("x").unwrap().len(), 1);
        assert_eq!(readings("\"pose.x\"").unwrap().len(), 1);
        assert_eq!(readings("ranges[0]").unwrap(), [vec!["ranges[0]".to_string()]], "columns have no elements: a flattened name");
        for names in [vec!["pose", "x"], vec!["pose.x"], vec!["a", "b.c", "say \"hi\""], vec!["r[0]"]] {
            assert_eq!(parts(&join(&names)).unwrap().0, names);
        }
    }

    #[test]
    fn elements_and_topics() {
        let p = |name: &str, index: Option<i64>| Part { name: name.into(), index };
        assert_eq!(parse("points[-1].x").unwrap().0, [p("points", Some(-1)), p("x", None)]);
        assert_eq!(parse("\"a.b\"[2]").unwrap().0, [p("a.b", Some(2))]);
        assert_eq!(topic_path("/odom.pose.pose.position.x").unwrap(), ("/odom".into(), "pose.pose.position.x".into()));
        assert_eq!(topic_path("\"/a.b\".x[-1]").unwrap(), ("/a.b".into(), "x[-1]".into()));
        assert_eq!(topic_path("b_basictypes.uint8_value").unwrap(), ("b_basictypes".into(), "uint8_value".into()));
        assert!(topic_path("/odom").is_err() && topic_path("/odom[0].x").is_err());
    }
}
