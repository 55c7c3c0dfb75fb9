//! `zd sweep --out ROWS.parquet`: the rows as one Parquet row group, each
//! column typed by its values (whole numbers as INT64, other numbers as
//! DOUBLE, true/false as BOOLEAN, anything else as UTF-8 text the CSV's
//! cell holds), every column optional (null where a run has no figure).

use std::sync::Arc;

use anyhow::{anyhow, Result};
use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use serde_json::Value;
use zd_scenario::sweep::{cell, Row};

/// A column's Parquet type.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Int,
    Double,
    Bool,
    Text,
}

/// The type every present value of `column` has (text when they differ).
fn kind(rows: &[Row], column: &str) -> Kind {
    let present = || {
        rows.iter()
            .filter_map(|r| r.get(column))
            .filter(|v| !v.is_null())
    };
    if present().next().is_none() {
        Kind::Text
    } else if present().all(|v| v.as_i64().is_some()) {
        Kind::Int
    } else if present().all(Value::is_number) {
        Kind::Double
    } else if present().all(Value::is_boolean) {
        Kind::Bool
    } else {
        Kind::Text
    }
}

fn field(name: &str, kind: Kind) -> Result<Arc<Type>> {
    let physical = match kind {
        Kind::Int => Physical::INT64,
        Kind::Double => Physical::DOUBLE,
        Kind::Bool => Physical::BOOLEAN,
        Kind::Text => Physical::BYTE_ARRAY,
    };
    let mut b = Type::primitive_type_builder(name, physical).with_repetition(Repetition::OPTIONAL);
    if kind == Kind::Text {
        b = b.with_logical_type(Some(LogicalType::String));
    }
    Ok(Arc::new(b.build()?))
}

/// Writes `rows` under `header` to `out` as a Parquet file.
///
/// # Errors
/// The writer's, as one line.
pub fn write(out: std::fs::File, header: &[String], rows: &[Row]) -> Result<()> {
    let kinds: Vec<Kind> = header.iter().map(|c| kind(rows, c)).collect();
    let fields = header
        .iter()
        .zip(&kinds)
        .map(|(c, &k)| field(c, k))
        .collect::<Result<Vec<_>>>()?;
    let schema = Type::group_type_builder("zd_sweep")
        .with_fields(fields)
        .build()?;
    let props = Arc::new(WriterProperties::builder().build());
    let mut writer = SerializedFileWriter::new(out, Arc::new(schema), props)?;
    let mut group = writer.next_row_group()?;
    let mut k = 0;
    while let Some(mut column) = group.next_column()? {
        let values: Vec<&Value> = rows
            .iter()
            .filter_map(|r| r.get(&header[k]))
            .filter(|v| !v.is_null())
            .collect();
        let defined: Vec<i16> = rows
            .iter()
            .map(|r| i16::from(r.get(&header[k]).is_some_and(|v| !v.is_null())))
            .collect();
        let levels = Some(defined.as_slice());
        match kinds[k] {
            Kind::Int => {
                let v: Vec<i64> = values.iter().filter_map(|v| v.as_i64()).collect();
                column.typed::<Int64Type>().write_batch(&v, levels, None)?;
            }
            Kind::Double => {
                let v: Vec<f64> = values.iter().filter_map(|v| v.as_f64()).collect();
                column.typed::<DoubleType>().write_batch(&v, levels, None)?;
            }
            Kind::Bool => {
                let v: Vec<bool> = values.iter().filter_map(|v| v.as_bool()).collect();
                column.typed::<BoolType>().write_batch(&v, levels, None)?;
            }
            Kind::Text => {
                let v: Vec<ByteArray> = values
                    .iter()
                    .map(|v| ByteArray::from(cell(v).as_str()))
                    .collect();
                column
                    .typed::<ByteArrayType>()
                    .write_batch(&v, levels, None)?;
            }
        }
        column.close()?;
        k += 1;
    }
    group.close()?;
    writer.close().map(|_| ()).map_err(|e| anyhow!("{e}"))
}
