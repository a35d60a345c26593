//! The keys a derived `Deserialize` struct accepts, read from the derive
//! itself, so that a `[controller]` table's keys are checked against the
//! struct of its kind without a second list of names to keep in step.

use serde::de::{self, Deserialize, Deserializer, Visitor};

/// The field names `T`'s derived `Deserialize` passes to
/// `deserialize_struct` (empty for a type that is not a plain struct).
///
/// ```ignore
/// #[derive(serde::Deserialize)]
/// struct S { a: f64, b: Option<u32> }
/// assert_eq!(struct_keys::<S>(), ["a", "b"]);
/// ```
pub(crate) fn struct_keys<'de, T: Deserialize<'de>>() -> &'static [&'static str] {
    let mut keys: &'static [&'static str] = &[];
    // The probe always fails: only the names it saw are wanted.
    let _ = T::deserialize(Probe(&mut keys));
    keys
}

/// A deserializer that records the field names of the struct asked of it.
struct Probe<'a>(&'a mut &'static [&'static str]);

impl<'de> Deserializer<'de> for Probe<'_> {
    type Error = de::value::Error;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
        Err(de::Error::custom("not a struct"))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Self::Error> {
        *self.0 = fields;
        Err(de::Error::custom("probed"))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option unit
        unit_struct newtype_struct seq tuple tuple_struct map enum identifier ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::struct_keys;

    #[derive(serde::Deserialize)]
    #[allow(dead_code)]
    struct S {
        a: f64,
        #[serde(default)]
        b: Option<u32>,
    }

    #[test]
    fn reads_the_fields_of_a_derived_struct() {
        assert_eq!(struct_keys::<S>(), ["a", "b"]);
        assert!(struct_keys::<f64>().is_empty());
    }
}
