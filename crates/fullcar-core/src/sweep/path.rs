//! Setting a scenario field by dotted path (`vehicle.sprung_mass_kg`):
//! the spec goes to a `toml::Value`, the path is set (creating missing
//! tables), and the value is deserialised back, so every field of
//! [`ScenarioSpec`] can be swept and an unknown path is an error naming it.

use crate::error::{Error, Result};
use crate::scenario::ScenarioSpec;
use toml::{Table, Value};

/// A copy of `spec` with each `(path, value)` set.
///
/// ```
/// use fullcar_core::scenario::ScenarioSpec;
/// use fullcar_core::sweep::with_fields;
/// let base = ScenarioSpec::builtin("single-bump-up").unwrap();
/// let s = with_fields(&base, &[("road.speed_mps".into(), toml::Value::Float(5.0))]).unwrap();
/// assert_ne!(s, base);
/// assert!(with_fields(&base, &[("vehicle.no_such_field".into(), toml::Value::Float(1.0))]).is_err());
/// ```
pub fn with_fields(spec: &ScenarioSpec, fields: &[(String, Value)]) -> Result<ScenarioSpec> {
    let mut root = Value::try_from(spec).map_err(|e| Error::Toml { source_name: "<base scenario>".into(), message: e.to_string() })?;
    for (path, value) in fields {
        set_path(&mut root, path, value.clone())?;
    }
    let label = fields.iter().map(|(p, v)| format!("{p} = {v}")).collect::<Vec<_>>().join(", ");
    root.try_into().map_err(|e: toml::de::Error| Error::Toml {
        source_name: format!("sweep parameters ({label})"),
        message: e.message().trim_end().replace('\n', " "),
    })
}

fn set_path(root: &mut Value, path: &str, value: Value) -> Result<()> {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(Error::UnknownName { what: "sweep parameter path".into(), name: path.into(), expected: "dotted scenario fields such as vehicle.sprung_mass_kg".into() });
    }
    let mut cur = root;
    for (i, part) in parts.iter().enumerate() {
        let table: &mut Table = cur.as_table_mut().ok_or_else(|| Error::UnknownName {
            what: "sweep parameter path".into(),
            name: path.into(),
            expected: format!("'{}' is a value, not a table", parts[..i].join(".")),
        })?;
        if i + 1 == parts.len() {
            table.insert(part.to_string(), value);
            return Ok(());
        }
        cur = table.entry(part.to_string()).or_insert_with(|| Value::Table(Table::new()));
    }
    Ok(())
}
