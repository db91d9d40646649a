//! One CSV record out of a flat `Serialize` struct: every field is a column named after it, a
//! `#[serde(flatten)]` map adds its entries as further columns, and numbers are written with
//! Rust's `Display` (`1`, `0.00005`, `NaN`), the format `metrics.csv` has always used. (The
//! `csv` crate's serializer writes floats in exponent form and refuses flattened maps.)

use std::fmt::Display;

use serde::ser::{self, Impossible, Serialize};

/// Column names and cells, in field order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    pub names: Vec<String>,
    pub cells: Vec<String>,
}

/// A value that is not a flat record.
#[derive(Debug, thiserror::Error)]
#[error("not a flat CSV record: {0}")]
pub struct RecordError(String);

impl ser::Error for RecordError {
    fn custom<T: Display>(msg: T) -> Self {
        RecordError(msg.to_string())
    }
}

/// The columns of `value`, a struct or map of scalars.
pub fn to_record<T: Serialize + ?Sized>(value: &T) -> Result<Record, RecordError> {
    let mut record = Record::default();
    value.serialize(RecordSerializer {
        record: &mut record,
    })?;
    Ok(record)
}

fn plain(text: String) -> Result<String, RecordError> {
    if text.contains([',', '"', '\n', '\r']) {
        return Err(RecordError(format!("{text:?} would need CSV quoting")));
    }
    Ok(text)
}

fn not_a_record() -> RecordError {
    RecordError("a record is a struct or a map".into())
}

/// The `serialize_*` methods of sequences, tuples and enum variants with data, all refused
/// with `$error`.
macro_rules! refuse_sequences_and_variants {
    ($error:expr) => {
        fn serialize_newtype_variant<T: Serialize + ?Sized>(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: &T,
        ) -> Result<Self::Ok, RecordError> {
            Err($error)
        }
        fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, RecordError> {
            Err($error)
        }
        fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, RecordError> {
            Err($error)
        }
        fn serialize_tuple_struct(
            self,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleStruct, RecordError> {
            Err($error)
        }
        fn serialize_tuple_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleVariant, RecordError> {
            Err($error)
        }
        fn serialize_struct_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeStructVariant, RecordError> {
            Err($error)
        }
    };
}

struct RecordSerializer<'a> {
    record: &'a mut Record,
}

macro_rules! refuse_scalars {
    ($($method:ident: $ty:ty),* $(,)?) => {
        $(fn $method(self, _: $ty) -> Result<(), RecordError> {
            Err(not_a_record())
        })*
    };
}

impl<'a> ser::Serializer for RecordSerializer<'a> {
    type Ok = ();
    type Error = RecordError;
    type SerializeSeq = Impossible<(), RecordError>;
    type SerializeTuple = Impossible<(), RecordError>;
    type SerializeTupleStruct = Impossible<(), RecordError>;
    type SerializeTupleVariant = Impossible<(), RecordError>;
    type SerializeMap = MapColumns<'a>;
    type SerializeStruct = MapColumns<'a>;
    type SerializeStructVariant = Impossible<(), RecordError>;

    refuse_scalars!(
        serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32,
        serialize_u64: u64, serialize_f32: f32, serialize_f64: f64, serialize_char: char,
        serialize_str: &str, serialize_bytes: &[u8], serialize_unit_struct: &'static str,
    );

    fn serialize_none(self) -> Result<(), RecordError> {
        Err(not_a_record())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), RecordError> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), RecordError> {
        self.serialize_none()
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
    ) -> Result<(), RecordError> {
        self.serialize_none()
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), RecordError> {
        value.serialize(self)
    }
    refuse_sequences_and_variants!(not_a_record());

    fn serialize_map(self, _: Option<usize>) -> Result<MapColumns<'a>, RecordError> {
        Ok(MapColumns {
            record: self.record,
        })
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<MapColumns<'a>, RecordError> {
        self.serialize_map(None)
    }
}

/// Appends each field or map entry as a column.
struct MapColumns<'a> {
    record: &'a mut Record,
}

impl ser::SerializeMap for MapColumns<'_> {
    type Ok = ();
    type Error = RecordError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), RecordError> {
        self.record.names.push(plain(key.serialize(Cell)?)?);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), RecordError> {
        let name = self.record.names.last().map_or("", String::as_str);
        let cell = value
            .serialize(Cell)
            .map_err(|e| RecordError(format!("column `{name}`: {}", e.0)))?;
        self.record.cells.push(plain(cell)?);
        Ok(())
    }
    fn end(self) -> Result<(), RecordError> {
        Ok(())
    }
}

impl ser::SerializeStruct for MapColumns<'_> {
    type Ok = ();
    type Error = RecordError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), RecordError> {
        ser::SerializeMap::serialize_entry(self, key, value)
    }
    fn end(self) -> Result<(), RecordError> {
        Ok(())
    }
}

/// One scalar as its cell text.
struct Cell;

macro_rules! display_cell {
    ($($method:ident: $ty:ty),* $(,)?) => {
        $(fn $method(self, v: $ty) -> Result<String, RecordError> {
            Ok(v.to_string())
        })*
    };
}

fn nested() -> RecordError {
    RecordError("a column holds one scalar (flatten nested values)".into())
}

impl ser::Serializer for Cell {
    type Ok = String;
    type Error = RecordError;
    type SerializeSeq = Impossible<String, RecordError>;
    type SerializeTuple = Impossible<String, RecordError>;
    type SerializeTupleStruct = Impossible<String, RecordError>;
    type SerializeTupleVariant = Impossible<String, RecordError>;
    type SerializeMap = Impossible<String, RecordError>;
    type SerializeStruct = Impossible<String, RecordError>;
    type SerializeStructVariant = Impossible<String, RecordError>;

    display_cell!(
        serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_i128: i128, serialize_u8: u8, serialize_u16: u16,
        serialize_u32: u32, serialize_u64: u64, serialize_u128: u128, serialize_f32: f32,
        serialize_f64: f64, serialize_char: char, serialize_str: &str,
    );

    fn serialize_bytes(self, _: &[u8]) -> Result<String, RecordError> {
        Err(nested())
    }
    fn serialize_none(self) -> Result<String, RecordError> {
        Ok(String::new())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<String, RecordError> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<String, RecordError> {
        Ok(String::new())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<String, RecordError> {
        Ok(String::new())
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<String, RecordError> {
        Ok(variant.to_string())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<String, RecordError> {
        value.serialize(self)
    }
    refuse_sequences_and_variants!(nested());

    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, RecordError> {
        Err(nested())
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, RecordError> {
        Err(nested())
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use serde::Serialize;

    use super::*;

    #[derive(Serialize)]
    struct Row {
        iteration: usize,
        rate: f64,
        small: f64,
        #[serde(flatten)]
        extra: BTreeMap<String, f64>,
    }

    #[test]
    fn fields_and_flattened_entries_become_columns_in_order() {
        let row = Row {
            iteration: 3,
            rate: 1.0,
            small: 5.5e-5,
            extra: BTreeMap::from([("reward/a".into(), f64::NAN), ("reward/b".into(), -2.5)]),
        };
        let record = to_record(&row).unwrap();
        assert_eq!(
            record.names,
            ["iteration", "rate", "small", "reward/a", "reward/b"]
        );
        // Display's text, as `format!("{}", 5.5e-5f64)` etc. print it.
        assert_eq!(record.cells, ["3", "1", "0.000055", "NaN", "-2.5"]);
    }

    #[test]
    fn nested_values_and_quoting_are_refused() {
        #[derive(Serialize)]
        struct Nested {
            v: Vec<f64>,
        }
        let err = to_record(&Nested { v: vec![1.0] }).unwrap_err().to_string();
        assert!(err.contains("column `v`"), "{err}");
        let err = to_record(&BTreeMap::from([("a,b", 1)])).unwrap_err();
        assert!(err.to_string().contains("quoting"), "{err}");
        assert!(to_record(&1.0f64).is_err());
    }
}
