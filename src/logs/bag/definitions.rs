//! Message definitions for bags that carry none: rosbag2 `.db3` files before
//! ROS 2 Iron name each topic's type (`sensor_msgs/msg/JointState`) but store
//! no definition of it. The standard packages' definitions of every
//! distribution are embedded (`standard/standard.msgs`, generated from
//! rosbags' typestores by `standard/generate.py`); the user's own `.msg`
//! files come first.
//!
//! Which distribution's definitions: the one the bag names (the `.db3`'s
//! `schema.ros_distro`, from Humble on) or the user's; for a bag that names
//! none, every distribution before Iron that defines the type (with all its
//! dependencies) must define it alike, else the type is ambiguous and named
//! in the error: a guess could misread every message.

use std::collections::{HashMap, HashSet};

use super::ros2msg::{self, normalise, Type};

const STANDARD: &str = include_str!("standard/standard.msgs");


/// What an error about a type without a definition asks for: a front end
/// that finds it in a message adds how it takes `.msg` files (`--msg-path`,
/// `msg_path=`).
pub const GIVE_DEFINITIONS: &str = "give its .msg files";

/// What an error about a type defined differently by distributions asks for,
/// beside [`GIVE_DEFINITIONS`] (`--ros-distro`, `ros_distro=`).
pub const NAME_DISTRIBUTION: &str = "name the distribution that recorded it";

/// The distributions whose `.db3` bags carry no definitions, oldest first.
const BEFORE_IRON: [&str; 5] = ["dashing", "eloquent", "foxy", "galactic", "humble"];

/// Every distribution the embedded definitions cover.
pub const DISTRIBUTIONS: [&str; 8] = ["dashing", "eloquent", "foxy", "galactic", "humble", "iron", "jazzy", "kilted"];

/// Where the definitions of types a bag does not define come from.
#[derive(Debug, Clone, Default)]
pub struct Definitions {
    /// The user's own: normalised type name (`pkg/Type`) → its fields.
    user: HashMap<String, String>,
    /// The distribution to take standard definitions from, whatever the bag says.
    distro: Option<String>,
}

/// One type's own fields as one distribution group defines them.
struct Block<'a> {
    distros: Vec<&'a str>,
    text: &'a str,
}

impl Definitions {
    /// Definitions from `.msg` files (`(pkg/msg/Type, text)`) and, if given,
    /// the distribution whose standard packages to use.
    pub fn new(files: Vec<(String, String)>, distro: Option<String>) -> Result<Definitions, String> {
        if let Some(d) = &distro {
            if !DISTRIBUTIONS.contains(&d.as_str()) {
                return Err(format!("`{d}` is not a ROS 2 distribution stlc has the standard messages of ({})", DISTRIBUTIONS.join(", ")));
            }
        }
        Ok(Definitions { user: files.into_iter().map(|(name, text)| (normalise(&name), text)).collect(), distro })
    }

    /// The schema of `ty` (`ros2msg` text: its fields, then each dependency
    /// after a `MSG:` line) for a bag of distribution `bag_distro` (empty:
    /// not named). `Err` names the type and says what to do.
    pub fn schema(&self, ty: &str, bag_distro: &str) -> Result<String, String> {
        let standard = standard();
        let distro = self.distro.as_deref().or(Some(bag_distro).filter(|d| !d.is_empty()));
        if let Some(d) = distro {
            return self.compose(ty, Some(d), standard).map_err(|missing| format!("no message definition of {}: the bag carries none, and the standard packages of {d} do not define it; {GIVE_DEFINITIONS}", named(&missing, ty)));
        }
        let mut found: Vec<(String, Vec<&str>)> = Vec::new();
        let mut missing = String::new();
        for d in BEFORE_IRON {
            match self.compose(ty, Some(d), standard) {
                Ok(text) => match found.iter_mut().find(|(t, _)| *t == text) {
                    Some((_, ds)) => ds.push(d),
                    None => found.push((text, vec![d])),
                },
                Err(m) => missing = m,
            }
        }
        match found.len() {
            1 => Ok(found.remove(0).0),
            0 => Err(format!("no message definition of {}: the bag carries none and it is not in ROS 2's standard packages; {GIVE_DEFINITIONS}", named(&missing, ty))),
            _ => {
                let mut groups: Vec<String> = found.iter().map(|(_, ds)| ds.join("/")).collect();
                let last = groups.pop().unwrap_or_default();
                Err(format!(
                    "`{ty}` is defined differently in {} and {last}, and the bag does not say which distribution recorded it; {NAME_DISTRIBUTION}, e.g. {}, or {GIVE_DEFINITIONS}",
                    groups.join(", "),
                    found.last().map_or("humble", |(_, ds)| ds[0])
                ))
            }
        }
    }

    /// `ty` and its dependencies as one schema; `Err`: the type not defined.
    fn compose(&self, ty: &str, distro: Option<&str>, standard: &HashMap<String, Vec<Block<'_>>>) -> Result<String, String> {
        let own = |name: &str| -> Option<&str> {
            if let Some(text) = self.user.get(name) {
                return Some(text.as_str());
            }
            let blocks = standard.get(name)?;
            blocks.iter().find(|b| distro.is_none_or(|d| b.distros.contains(&d))).map(|b| b.text)
        };
        let root = normalise(ty);
        let mut out = own(&root).ok_or_else(|| ty.to_string())?.to_string();
        let mut seen: HashSet<String> = HashSet::from([root.clone()]);
        let mut queue = dependencies(&root, &out);
        while let Some(dep) = queue.pop() {
            if !seen.insert(dep.clone()) || ros2msg::builtin(&dep).is_some() && own(&dep).is_none() {
                continue;
            }
            let text = own(&dep).ok_or_else(|| dep.clone())?;
            out.push_str(&format!("{}\nMSG: {dep}\n{text}", "=".repeat(80)));
            if !out.ends_with('\n') {
                out.push('\n');
            }
            queue.extend(dependencies(&dep, text));
        }
        Ok(out)
    }
}

/// `` `dep` (for `ty`) `` or, when they are one, `` `ty` ``.
fn named(missing: &str, ty: &str) -> String {
    if normalise(missing) == normalise(ty) {
        format!("`{ty}`")
    } else {
        format!("`{missing}` (used by `{ty}`)")
    }
}

/// The message types the fields of `text` (the definition of `ty`) use.
fn dependencies(ty: &str, text: &str) -> Vec<String> {
    let package = ty.split('/').next().unwrap_or("");
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        let (Some(ty), Some(name)) = (words.next(), words.next()) else { continue };
        if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
            continue;
        }
        let base = ty.split('[').next().unwrap_or(ty);
        if let Type::Message(m) = ros2msg::base_type(base, package) {
            out.push(m);
        }
    }
    out.reverse();
    out
}

/// The embedded definitions by normalised type name, parsed once.
fn standard() -> &'static HashMap<String, Vec<Block<'static>>> {
    static PARSED: std::sync::OnceLock<HashMap<String, Vec<Block<'static>>>> = std::sync::OnceLock::new();
    PARSED.get_or_init(|| {
        let mut map: HashMap<String, Vec<Block<'static>>> = HashMap::new();
        for block in STANDARD.split("================================================================================\nMSG: ").skip(1) {
            let (head, text) = block.split_once('\n').unwrap_or((block, ""));
            let mut words = head.split_whitespace();
            let Some(name) = words.next() else { continue };
            map.entry(normalise(name)).or_default().push(Block { distros: words.collect(), text });
        }
        map
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_type_alike_in_every_distribution_needs_no_name_and_one_that_differs_does() {
        let defs = Definitions::default();
        let twist = defs.schema("geometry_msgs/msg/Twist", "").unwrap();
        let schema = ros2msg::parse("geometry_msgs/msg/Twist", &twist).unwrap();
        assert_eq!(schema.numeric_paths(), ["linear.x", "linear.y", "linear.z", "angular.x", "angular.y", "angular.z"]);
        // Marker gained textures and mesh files in Humble (and changed in Foxy).
        let err = defs.schema("visualization_msgs/msg/Marker", "").unwrap_err();
        assert!(err.contains("dashing/eloquent, foxy/galactic and humble") && err.contains(NAME_DISTRIBUTION), "{err}");
        let foxy = defs.schema("visualization_msgs/msg/Marker", "foxy").unwrap();
        let humble = defs.schema("visualization_msgs/msg/Marker", "humble").unwrap();
        assert!(!foxy.contains("texture_resource") && humble.contains("texture_resource"));
        let schema = ros2msg::parse("visualization_msgs/msg/Marker", &humble).unwrap();
        assert!(schema.numeric_paths().contains(&"uv_coordinates[i].u".to_string()));
    }

    #[test]
    fn the_users_definitions_come_first_and_unknown_types_are_named() {
        let defs = Definitions::new(vec![("my_msgs/msg/Pose2".into(), "float64 x\ngeometry_msgs/Vector3 v\n".into())], None).unwrap();
        let text = defs.schema("my_msgs/msg/Pose2", "").unwrap();
        assert_eq!(ros2msg::parse("my_msgs/msg/Pose2", &text).unwrap().numeric_paths(), ["x", "v.x", "v.y", "v.z"]);
        let err = Definitions::default().schema("my_msgs/msg/Pose2", "").unwrap_err();
        assert!(err.contains("`my_msgs/msg/Pose2`") && err.contains(GIVE_DEFINITIONS), "{err}");
        assert!(Definitions::new(Vec::new(), Some("rolling-ish".into())).is_err());
    }
}
