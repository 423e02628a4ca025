//! Field paths into columnar and JSON logs: names separated by `.` into
//! struct columns and nested objects (`pose.x`), a name in double quotes
//! taken whole (`"pose.x"` is one column whose name has a dot, as pandas'
//! `json_normalize` and ROS exporters write them; `"a""b"` is `a"b`).

/// The names of `path`, and whether any was quoted.
pub fn parts(path: &str) -> Result<(Vec<String>, bool), String> {
    let mut names = Vec::new();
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
            if chars.peek().is_some_and(|c| *c != '.') {
                return Err(format!("`{path}`: expected `.` after a quoted name"));
            }
        } else {
            while let Some(c) = chars.next_if(|c| *c != '.') {
                name.push(c);
            }
        }
        if name.is_empty() {
            return Err(format!("`{path}`: an empty name"));
        }
        names.push(name);
        if chars.next().is_none() {
            return Ok((names, quoted));
        }
    }
}

/// The ways `path` may name a column, in the order tried: its parts as a
/// struct path, then (unquoted paths with a dot only) the whole text as one
/// flattened column name.
pub fn readings(path: &str) -> Result<Vec<Vec<String>>, String> {
    let (names, quoted) = parts(path)?;
    let mut out = vec![names];
    if !quoted && out[0].len() > 1 {
        out.push(vec![path.to_string()]);
    }
    Ok(out)
}

/// `names` as one path: a name with a `.` or a `"` in quotes.
pub fn join<S: AsRef<str>>(names: &[S]) -> String {
    let quote = |n: &str| if n.contains(['.', '"']) || n.is_empty() { format!("\"{}\"", n.replace('"', "\"\"")) } else { n.to_string() };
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
        for bad in ["", "a..b", "a.", "\"open", "\"a\"b"] {
            assert!(parts(bad).is_err(), "{bad}");
        }
        assert_eq!(readings("pose.x").unwrap(), [vec!["pose".to_string(), "x".to_string()], vec!["pose.x".to_string()]]);
        assert_eq!(readings("x").unwrap().len(), 1);
        assert_eq!(readings("\"pose.x\"").unwrap().len(), 1);
        for names in [vec!["pose", "x"], vec!["pose.x"], vec!["a", "b.c", "say \"hi\""]] {
            assert_eq!(parts(&join(&names)).unwrap().0, names);
        }
    }
}
