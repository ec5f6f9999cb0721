//! Reading records back into their types. The JSON form differs from serde's plain one in two
//! ways, which the reader undoes: arrays of samples are stored as columns
//! (`"samples": {"t": [...], ...}`), and non-finite floats are written as `null`. The reader
//! turns columns back into rows and reads a `null` where an `f64` is expected as NaN (an
//! `Option<f64>` still reads `null` as `None`), so that a schema change shows as an error
//! naming the field, not as a NaN on a page.

use serde::de::{
    self, DeserializeOwned, Deserializer, IntoDeserializer, MapAccess, SeqAccess, Visitor,
};
use serde_json::{Map, Value};
use std::path::Path;

/// Read a record written by [`super::json_text`] (or plain JSON of the same type).
pub fn from_json_text<T: DeserializeOwned>(text: &str) -> Result<T, serde_json::Error> {
    let mut v: Value = serde_json::from_str(text)?;
    rows(&mut v);
    T::deserialize(Lenient(&v))
}

/// Read the record at `path`, naming the file in the error; where only its compressed form
/// (`NAME.json.gz`, [`super::gz_path`]) is there, that one.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> anyhow::Result<T> {
    let text = read_text(path)?;
    let shown = super::json_form(path);
    from_json_text(&text).map_err(|e| anyhow::anyhow!("{}: {e}", shown.display()))
}

/// The text of `path`, or, where only its compressed form is there, of that one uncompressed.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    let form = super::json_form(path);
    if form != path {
        return gunzip_text(&form);
    }
    std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("reading {}: {e}", path.display()))
}

/// The uncompressed text of the gzip file at `path`.
pub fn gunzip_text(path: &Path) -> anyhow::Result<String> {
    use std::io::Read;
    let file = std::fs::File::open(path)
        .map_err(|e| anyhow::anyhow!("reading {}: {e}", path.display()))?;
    let mut text = String::new();
    flate2::read::GzDecoder::new(file)
        .read_to_string(&mut text)
        .map_err(|e| anyhow::anyhow!("{}: not gzip-compressed UTF-8 text: {e}", path.display()))?;
    Ok(text)
}

/// Every `samples` object of equal-length columns, back into an array of row objects.
fn rows(v: &mut Value) {
    match v {
        Value::Array(a) => a.iter_mut().for_each(rows),
        Value::Object(o) => {
            for (k, x) in o.iter_mut() {
                if k == "samples" {
                    if let Some(r) = columns_to_rows(x) {
                        *x = r;
                    }
                }
                rows(x);
            }
        }
        _ => {}
    }
}

fn columns_to_rows(v: &Value) -> Option<Value> {
    let cols = v.as_object()?;
    let n = cols.values().next()?.as_array()?.len();
    if cols
        .values()
        .any(|c| c.as_array().is_none_or(|a| a.len() != n))
    {
        return None;
    }
    let rows = (0..n)
        .map(|i| {
            Value::Object(
                cols.iter()
                    .map(|(k, c)| (k.clone(), c[i].clone()))
                    .collect::<Map<_, _>>(),
            )
        })
        .collect();
    Some(Value::Array(rows))
}

/// A JSON value as a deserializer that reads `null` as NaN where a float is asked for.
#[derive(Clone, Copy)]
struct Lenient<'a>(&'a Value);

impl<'de, 'a> Deserializer<'de> for Lenient<'a> {
    type Error = serde_json::Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_unit(),
            Value::Bool(b) => visitor.visit_bool(*b),
            Value::Number(n) => {
                if let Some(u) = n.as_u64() {
                    visitor.visit_u64(u)
                } else if let Some(i) = n.as_i64() {
                    visitor.visit_i64(i)
                } else {
                    visitor.visit_f64(n.as_f64().unwrap_or(f64::NAN))
                }
            }
            Value::String(s) => visitor.visit_str(s),
            Value::Array(a) => visitor.visit_seq(Seq(a.iter())),
            Value::Object(o) => visitor.visit_map(Entries {
                it: o.iter(),
                value: None,
            }),
        }
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_f64(f64::NAN),
            Value::Number(n) => visitor.visit_f64(n.as_f64().unwrap_or(f64::NAN)),
            _ => self.deserialize_any(visitor),
        }
    }

    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        self.deserialize_f64(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_none(),
            _ => visitor.visit_some(self),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::String(s) => visitor.visit_enum(s.as_str().into_deserializer()),
            Value::Object(o) if o.len() == 1 => {
                visitor.visit_enum(de::value::MapAccessDeserializer::new(Entries {
                    it: o.iter(),
                    value: None,
                }))
            }
            other => Err(de::Error::invalid_type(unexpected(other), &"an enum")),
        }
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 char str string bytes byte_buf unit
        unit_struct seq tuple tuple_struct map struct identifier ignored_any
    }
}

fn unexpected(v: &Value) -> de::Unexpected<'_> {
    match v {
        Value::Null => de::Unexpected::Unit,
        Value::Bool(b) => de::Unexpected::Bool(*b),
        Value::Number(_) => de::Unexpected::Other("a number"),
        Value::String(s) => de::Unexpected::Str(s),
        Value::Array(_) => de::Unexpected::Seq,
        Value::Object(_) => de::Unexpected::Map,
    }
}

struct Seq<'a>(std::slice::Iter<'a, Value>);

impl<'de, 'a> SeqAccess<'de> for Seq<'a> {
    type Error = serde_json::Error;

    fn next_element_seed<T: de::DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, Self::Error> {
        self.0
            .next()
            .map(|v| seed.deserialize(Lenient(v)))
            .transpose()
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.0.len())
    }
}

struct Entries<'a> {
    it: serde_json::map::Iter<'a>,
    value: Option<&'a Value>,
}

impl<'de, 'a> MapAccess<'de> for Entries<'a> {
    type Error = serde_json::Error;

    fn next_key_seed<K: de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Self::Error> {
        match self.it.next() {
            Some((k, v)) => {
                self.value = Some(v);
                seed.deserialize(k.as_str().into_deserializer()).map(Some)
            }
            None => Ok(None),
        }
    }

    fn next_value_seed<V: de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, Self::Error> {
        let v = self
            .value
            .take()
            .ok_or_else(|| de::Error::custom("a value without its key"))?;
        seed.deserialize(Lenient(v))
    }
}
