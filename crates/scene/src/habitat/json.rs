//! Typed access to JSON values that names the file and JSON path of every bad field.

use glam::Vec3;
use modnav_core::InputError;
use serde_json::{Map, Value};
use std::path::Path;

/// A JSON object together with the file and path it came from, for error messages.
#[derive(Clone, Copy)]
pub struct Obj<'a> {
    /// The object.
    pub map: &'a Map<String, Value>,
    /// The file it was read from.
    pub file: &'a Path,
    /// Its JSON path inside the file (empty at the root).
    pub path: &'a str,
}

/// Parses a JSON file's bytes, naming the file and line on failure.
pub fn parse(bytes: &[u8], file: &Path) -> Result<Value, InputError> {
    serde_json::from_slice(bytes)
        .map_err(|e| InputError::new(file, format!("line {} column {}", e.line(), e.column()), "valid JSON").found(e))
}

/// The root object of a parsed file, or an error if the root is not an object.
pub fn root<'a>(v: &'a Value, file: &'a Path) -> Result<Obj<'a>, InputError> {
    match v.as_object() {
        Some(map) => Ok(Obj { map, file, path: "" }),
        None => Err(InputError::new(file, "(root)", "a JSON object").found(kind(v))),
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

impl<'a> Obj<'a> {
    /// The JSON path of `key` inside this object.
    pub fn field(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    fn err(&self, key: &str, expected: &str, found: &Value) -> InputError {
        InputError::new(self.file, self.field(key), expected).found(format!("{} ({})", kind(found), truncate(found)))
    }

    /// An optional string field.
    pub fn str(&self, key: &str) -> Result<Option<&'a str>, InputError> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.err(key, "a string", v)),
        }
    }

    /// A required string field.
    pub fn req_str(&self, key: &str) -> Result<&'a str, InputError> {
        self.str(key)?
            .ok_or_else(|| InputError::new(self.file, self.field(key), "a string (required field is missing)"))
    }

    /// An optional finite number.
    pub fn f32(&self, key: &str) -> Result<Option<f32>, InputError> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v @ Value::Number(n)) => {
                let x = n.as_f64().unwrap_or(f64::NAN) as f32;
                if x.is_finite() {
                    Ok(Some(x))
                } else {
                    Err(self.err(key, "a finite number", v))
                }
            }
            Some(v) => Err(self.err(key, "a finite number", v)),
        }
    }

    /// An optional non-negative integer.
    pub fn u32(&self, key: &str) -> Result<Option<u32>, InputError> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v
                .as_u64()
                .filter(|&x| x <= u32::MAX as u64)
                .map(|x| Some(x as u32))
                .ok_or_else(|| self.err(key, "a non-negative integer", v)),
        }
    }

    /// An optional array of exactly `N` finite numbers.
    pub fn array<const N: usize>(&self, key: &str) -> Result<Option<[f32; N]>, InputError> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v @ Value::Array(a)) => {
                let expected = format!("an array of {N} finite numbers");
                if a.len() != N {
                    return Err(self.err(key, &expected, v));
                }
                let mut out = [0f32; N];
                for (o, x) in out.iter_mut().zip(a) {
                    let f = x.as_f64().map(|f| f as f32).filter(|f| f.is_finite());
                    *o = f.ok_or_else(|| self.err(key, &expected, v))?;
                }
                Ok(Some(out))
            }
            Some(v) => Err(self.err(key, &format!("an array of {N} finite numbers"), v)),
        }
    }

    /// An optional 3-vector.
    pub fn vec3(&self, key: &str) -> Result<Option<Vec3>, InputError> {
        Ok(self.array::<3>(key)?.map(Vec3::from_array))
    }

    /// An optional nested object.
    pub fn obj(&self, key: &str, path: &'a str) -> Result<Option<Obj<'a>>, InputError> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(Value::Object(map)) => Ok(Some(Obj { map, file: self.file, path })),
            Some(v) => Err(self.err(key, "an object", v)),
        }
    }

    /// An optional array of values.
    pub fn list(&self, key: &str) -> Result<&'a [Value], InputError> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(&[]),
            Some(Value::Array(a)) => Ok(a),
            Some(v) => Err(self.err(key, "an array", v)),
        }
    }
}

fn truncate(v: &Value) -> String {
    let s = v.to_string();
    if s.len() > 60 {
        format!("{}…", &s[..s.char_indices().nth(57).map(|c| c.0).unwrap_or(s.len())])
    } else {
        s
    }
}
