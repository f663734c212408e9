//! The combined spreadsheet: one sheet per table, numbers as numbers.
//!
//! Deterministic: rust_xlsxwriter stamps the workbook with its creation time unless told
//! otherwise, so the creation time is fixed ([`FIXED_CREATION`]); the archive entries then
//! depend only on the tables.

use std::path::Path;

use rust_xlsxwriter::{DocProperties, ExcelDateTime, Format, Workbook};

use crate::error::ReportError;
use crate::table::{Cell, Table};

/// The creation date written into every workbook (a fixed date, not the build time).
pub const FIXED_CREATION: (u16, u8, u8) = (2000, 1, 1);

/// Renders `tables` as xlsx bytes (`path` is only used in messages).
pub fn workbook_bytes(tables: &[&Table], path: &Path) -> Result<Vec<u8>, ReportError> {
    let err = |e: rust_xlsxwriter::XlsxError| ReportError::Xlsx {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let mut wb = Workbook::new();
    let (y, m, d) = FIXED_CREATION;
    let date = ExcelDateTime::from_ymd(y, m, d).map_err(err)?;
    wb.set_properties(
        &DocProperties::new()
            .set_creation_datetime(&date)
            .set_author("eventlab report"),
    );
    let bold = Format::new().set_bold();
    for table in tables {
        let ws = wb.add_worksheet();
        ws.set_name(&table.name).map_err(err)?;
        for (c, h) in table.header.iter().enumerate() {
            ws.write_string_with_format(0, c as u16, h, &bold)
                .map_err(err)?;
        }
        for (r, row) in table.rows.iter().enumerate() {
            let r = r as u32 + 1;
            for (c, cell) in row.iter().enumerate() {
                let c = c as u16;
                match cell {
                    Cell::Text(s) if !s.is_empty() => {
                        ws.write_string(r, c, s).map_err(err)?;
                    }
                    Cell::Num(v) if v.is_finite() => {
                        ws.write_number(r, c, *v).map_err(err)?;
                    }
                    Cell::Int(i) => {
                        ws.write_number(r, c, *i as f64).map_err(err)?;
                    }
                    _ => {}
                }
            }
        }
        ws.set_freeze_panes(1, 0).map_err(err)?;
    }
    wb.save_to_buffer().map_err(err)
}
