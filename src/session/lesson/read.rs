//! Reading a lesson's JSON parts by hand. Derived deserializers (internally tagged enums most of
//! all) cost the browser build tens of kilobytes; these few accessors on a parsed
//! [`serde_json::Value`] cost little, and they refuse unknown keys as the scenario format does.

use crate::error::{Error, Result};
use serde_json::{Map, Value};

/// A JSON object being read, with its path for messages.
pub(super) struct Obj<'a> {
    path: &'a str,
    map: &'a Map<String, Value>,
}

impl<'a> Obj<'a> {
    /// `v` as an object whose keys are all in `known`.
    pub(super) fn of(path: &'a str, v: &'a Value, known: &[&str]) -> Result<Obj<'a>> {
        let map = v
            .as_object()
            .ok_or_else(|| Error::InvalidArgument(format!("{path}: expected an object")))?;
        if let Some(k) = map.keys().find(|k| !known.contains(&k.as_str())) {
            return Err(Error::InvalidArgument(format!(
                "{path}: unknown key '{k}' (known: {})",
                known.join(", ")
            )));
        }
        Ok(Obj { path, map })
    }

    fn bad(&self, key: &str, what: &str) -> Error {
        Error::InvalidArgument(format!("{}.{key}: expected {what}", self.path))
    }

    /// The value at `key`, if there is one (null counts as none).
    pub(super) fn get(&self, key: &str) -> Option<&'a Value> {
        self.map.get(key).filter(|v| !v.is_null())
    }

    /// A required value.
    pub(super) fn need(&self, key: &str) -> Result<&'a Value> {
        self.get(key).ok_or_else(|| self.bad(key, "a value"))
    }

    /// An optional number.
    pub(super) fn opt_f64(&self, key: &str) -> Result<Option<f64>> {
        self.get(key)
            .map(|v| v.as_f64().ok_or_else(|| self.bad(key, "a number")))
            .transpose()
    }

    /// A required number.
    pub(super) fn f64(&self, key: &str) -> Result<f64> {
        self.opt_f64(key)?.ok_or_else(|| self.bad(key, "a number"))
    }

    /// A required count or index.
    pub(super) fn usize(&self, key: &str) -> Result<usize> {
        self.need(key)?
            .as_u64()
            .map(|n| n as usize)
            .ok_or_else(|| self.bad(key, "a whole number"))
    }

    /// An optional string.
    pub(super) fn opt_str(&self, key: &str) -> Result<Option<&'a str>> {
        self.get(key)
            .map(|v| v.as_str().ok_or_else(|| self.bad(key, "a string")))
            .transpose()
    }

    /// A required string.
    pub(super) fn str(&self, key: &str) -> Result<&'a str> {
        self.opt_str(key)?.ok_or_else(|| self.bad(key, "a string"))
    }

    /// An optional true or false.
    pub(super) fn opt_bool(&self, key: &str) -> Result<Option<bool>> {
        self.get(key)
            .map(|v| v.as_bool().ok_or_else(|| self.bad(key, "true or false")))
            .transpose()
    }

    /// An optional point `[x, y]`.
    pub(super) fn opt_point(&self, key: &str) -> Result<Option<[f64; 2]>> {
        self.get(key)
            .map(|v| point(v).ok_or_else(|| self.bad(key, "[x, y]")))
            .transpose()
    }

    /// A required point `[x, y]`.
    pub(super) fn point(&self, key: &str) -> Result<[f64; 2]> {
        self.opt_point(key)?.ok_or_else(|| self.bad(key, "[x, y]"))
    }

    /// An optional object, its entries in key order.
    pub(super) fn entries(&self, key: &str) -> Result<Vec<(&'a String, &'a Value)>> {
        match self.get(key) {
            None => Ok(Vec::new()),
            Some(v) => v
                .as_object()
                .map(|m| m.iter().collect())
                .ok_or_else(|| self.bad(key, "an object")),
        }
    }

    /// An optional list.
    pub(super) fn opt_list(&self, key: &str) -> Result<Option<&'a Vec<Value>>> {
        self.get(key)
            .map(|v| v.as_array().ok_or_else(|| self.bad(key, "a list")))
            .transpose()
    }
}

/// `[x, y]` as numbers.
pub(super) fn point(v: &Value) -> Option<[f64; 2]> {
    match v.as_array()?.as_slice() {
        [x, y] => Some([x.as_f64()?, y.as_f64()?]),
        _ => None,
    }
}

/// Parse JSON text.
pub(super) fn parse(what: &str, text: &str) -> Result<Value> {
    serde_json::from_str(text).map_err(|e| Error::InvalidArgument(format!("{what}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reader_names_what_is_wrong() {
        let v = parse("t", r#"{"a": 1, "b": "x", "p": [1, 2], "q": [1]}"#).unwrap();
        let o = Obj::of("step", &v, &["a", "b", "p", "q"]).unwrap();
        assert_eq!(o.f64("a").unwrap(), 1.0);
        assert_eq!(o.usize("a").unwrap(), 1);
        assert_eq!(o.str("b").unwrap(), "x");
        assert_eq!(o.point("p").unwrap(), [1.0, 2.0]);
        assert_eq!(o.opt_f64("none").unwrap(), None);
        assert!(
            o.f64("b")
                .unwrap_err()
                .to_string()
                .contains("step.b: expected a number")
        );
        assert!(o.point("q").is_err());
        let e = Obj::of("step", &v, &["a"]).err().unwrap().to_string();
        assert!(e.contains("unknown key 'b'"), "{e}");
        assert!(parse("t", "{").is_err());
    }
}
