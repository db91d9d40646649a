//! The contract every config struct meets: a `validate` that names the first bad key.

/// A config value out of range or inconsistent with another: the dotted key and why. A
/// struct's validator names its own keys; the parent adds the table prefix with
/// [`InvalidValue::within`], and the loader adds the file ([`super::ConfigError::Invalid`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("key `{key}`: {reason}")]
pub struct InvalidValue {
    /// Dotted key from the top of the file, e.g. `ppo.num_mini_batches`.
    pub key: String,
    /// What is wrong, with the value, e.g. `0 must be at least 1`.
    pub reason: String,
}

impl InvalidValue {
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        InvalidValue {
            key: key.into(),
            reason: reason.into(),
        }
    }

    /// The same error with advice appended to the reason: `reason (hint)`.
    pub fn hint(self, hint: impl std::fmt::Display) -> Self {
        InvalidValue {
            reason: format!("{} ({hint})", self.reason),
            key: self.key,
        }
    }

    /// The same error seen from the table above: key `prefix.key`.
    pub fn within(self, prefix: &str) -> Self {
        InvalidValue {
            key: format!("{prefix}.{}", self.key),
            reason: self.reason,
        }
    }
}

/// A config whose values can be checked on their own, before anything is built from them.
pub trait Validate {
    /// `Err` names the first key whose value is out of range (relative to this struct).
    fn validate(&self) -> Result<(), InvalidValue>;

    /// [`Validate::validate`] with the keys under `prefix` (the field name in the parent).
    fn validate_within(&self, prefix: &str) -> Result<(), InvalidValue> {
        self.validate().map_err(|e| e.within(prefix))
    }
}

/// The error of the default config after `edit` (for validator tests).
#[cfg(test)]
pub(crate) fn invalid_after<T: Default + Validate>(edit: impl FnOnce(&mut T)) -> InvalidValue {
    let mut config = T::default();
    edit(&mut config);
    config
        .validate()
        .expect_err("the edited config should be refused")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes_compose_outward() {
        let e = InvalidValue::new("beta1", "2 is outside [0, 1)")
            .within("adam")
            .within("ppo");
        assert_eq!(e.key, "ppo.adam.beta1");
        assert_eq!(e.to_string(), "key `ppo.adam.beta1`: 2 is outside [0, 1)");
        let e =
            InvalidValue::new("threads", "2000 is over the limit of 1024").hint("0 uses all cores");
        assert_eq!(
            e.reason,
            "2000 is over the limit of 1024 (0 uses all cores)"
        );
    }
}
