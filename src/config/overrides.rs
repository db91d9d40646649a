use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use super::{InvalidValue, Validate};

/// Errors from reading a config file or applying an override.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax or a key the config does not have; toml's message names the key and line.
    #[error("{}: {message}", path.display())]
    Parse { path: PathBuf, message: String },
    #[error("--set {text:?}: {reason}")]
    Override { text: String, reason: String },
    /// A key parsed but its value is out of range or inconsistent with another key.
    #[error("{}: key `{key}`: {reason}", path.display())]
    Invalid {
        path: PathBuf,
        key: String,
        reason: String,
    },
}

impl ConfigError {
    fn invalid(path: PathBuf, e: InvalidValue) -> Self {
        ConfigError::Invalid {
            path,
            key: e.key,
            reason: e.reason,
        }
    }
}

/// Reads `path` as TOML, applies each `key.path=value` override in order, and deserializes
/// the result. Values parse as TOML (`3`, `0.5`, `true`, `[1, 2]`, `"text"`); anything that
/// does not parse is taken as a string. Unknown keys fail in deserialization, naming the key;
/// then every value is validated ([`Validate`]), so a bad value fails here, naming the file
/// and the dotted key, before anything is built from the config.
pub fn load_toml_with_overrides<T: DeserializeOwned + Validate>(
    path: &Path,
    overrides: &[String],
) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| ConfigError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    for o in overrides {
        apply_override(&mut table, o)?;
    }
    let label = if overrides.is_empty() {
        path.to_path_buf()
    } else {
        PathBuf::from(format!("{} (with --set overrides)", path.display()))
    };
    let config = T::deserialize(toml::Value::Table(table)).map_err(|e| ConfigError::Parse {
        path: label,
        message: e.to_string(),
    })?;
    config.validate().map_err(|e| {
        // Point at the command line when the bad value came from there.
        let set = overrides
            .iter()
            .rfind(|o| o.split_once('=').is_some_and(|(k, _)| k.trim() == e.key));
        let e = match set {
            Some(o) => e.hint(format_args!("from --set {o}")),
            None => e,
        };
        ConfigError::invalid(path.to_path_buf(), e)
    })?;
    Ok(config)
}

/// `base` with `key.path=value` overrides applied (for configs built in code, not read from
/// a file), validated. `what` names the config in errors.
pub fn with_overrides<T: serde::Serialize + DeserializeOwned + Validate>(
    base: &T,
    overrides: &[String],
    what: &str,
) -> Result<T, ConfigError> {
    let mut table = toml::Table::try_from(base).map_err(|e| ConfigError::Parse {
        path: PathBuf::from(what),
        message: e.to_string(),
    })?;
    for o in overrides {
        apply_override(&mut table, o)?;
    }
    let config = T::deserialize(toml::Value::Table(table)).map_err(|e| ConfigError::Parse {
        path: PathBuf::from(what),
        message: e.to_string(),
    })?;
    config
        .validate()
        .map_err(|e| ConfigError::invalid(PathBuf::from(what), e))?;
    Ok(config)
}

/// Sets `a.b.c=value` in `table`, creating intermediate tables.
pub fn apply_override(table: &mut toml::Table, text: &str) -> Result<(), ConfigError> {
    let fail = |reason: &str| ConfigError::Override {
        text: text.to_string(),
        reason: reason.to_string(),
    };
    let (key, raw) = text
        .split_once('=')
        .ok_or_else(|| fail("expected key=value"))?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(fail("empty key"));
    }
    let value = parse_value(raw.trim());
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().expect("split yields at least one part");
    let mut node = table;
    for part in parts {
        let entry = node
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry
            .as_table_mut()
            .ok_or_else(|| fail(&format!("`{part}` is not a table")))?;
    }
    node.insert(last.to_string(), value);
    Ok(())
}

fn parse_value(raw: &str) -> toml::Value {
    // Parse through a one-key document so every TOML value form is accepted.
    toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        name: String,
        inner: Inner,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        rate: f64,
        sizes: Vec<u32>,
        on: bool,
    }

    impl Validate for Outer {
        fn validate(&self) -> Result<(), InvalidValue> {
            crate::config::check::positive("rate", self.inner.rate).map_err(|e| e.within("inner"))
        }
    }

    fn write(text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("gaitforge-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("c{}.toml", text.len()));
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn overrides_merge_over_the_file() {
        let path = write("name = \"a\"\n[inner]\nrate = 0.5\nsizes = [1]\non = false\n");
        let sets = vec![
            "inner.rate=2".to_string(),
            "inner.sizes=[3, 4]".to_string(),
            "inner.on=true".to_string(),
            "name=hexapod".to_string(),
        ];
        let c: Outer = load_toml_with_overrides(&path, &sets).unwrap();
        assert_eq!(c.name, "hexapod");
        assert_eq!(
            c.inner,
            Inner {
                rate: 2.0,
                sizes: vec![3, 4],
                on: true
            }
        );
    }

    #[test]
    fn unknown_keys_are_named() {
        let path = write("name = \"a\"\n[inner]\nrate = 0.5\nsizes = [1]\non = false\nbogus = 1\n");
        let err = load_toml_with_overrides::<Outer>(&path, &[])
            .unwrap_err()
            .to_string();
        assert!(err.contains("bogus"), "{err}");
        let path = write("name = \"a\"\n[inner]\nrate = 0.5\nsizes = [1]\non = false\n");
        let err = load_toml_with_overrides::<Outer>(&path, &["inner.typo=1".into()])
            .unwrap_err()
            .to_string();
        assert!(err.contains("typo"), "{err}");
        let err = load_toml_with_overrides::<Outer>(&path, &["novalue".into()]).unwrap_err();
        assert!(matches!(err, ConfigError::Override { .. }));
    }

    #[test]
    fn values_are_validated_after_the_overrides() {
        let path = write("name = \"a\"\n[inner]\nrate = 1.5\nsizes = []\non = false\n");
        let err = load_toml_with_overrides::<Outer>(&path, &["inner.rate=-2".into()])
            .unwrap_err()
            .to_string();
        assert_eq!(
            err,
            format!(
                "{}: key `inner.rate`: -2 must be positive (from --set inner.rate=-2)",
                path.display()
            )
        );
        let base: Outer = load_toml_with_overrides(&path, &[]).unwrap();
        assert_eq!(base.inner.rate, 1.5);
    }
}
