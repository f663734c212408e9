//! A plain table (header + typed cells) that the CSV, xlsx and HTML writers all render, so
//! the three always show the same numbers.

/// One cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// Text.
    Text(String),
    /// A number; NaN renders as an empty cell.
    Num(f64),
    /// A count.
    Int(u64),
    /// Nothing.
    Empty,
}

impl Cell {
    /// Text of the cell as written to CSV: numbers in Rust's shortest round-trip form, so
    /// the same value always gives the same bytes.
    pub fn csv_text(&self) -> String {
        match self {
            Cell::Text(s) => s.clone(),
            Cell::Num(v) if v.is_finite() => format!("{v}"),
            Cell::Num(_) | Cell::Empty => String::new(),
            Cell::Int(i) => i.to_string(),
        }
    }

    /// Text of the cell for people (numbers rounded to 4 decimals).
    pub fn display_text(&self) -> String {
        match self {
            Cell::Num(v) if v.is_finite() => format!("{v:.4}"),
            other => other.csv_text(),
        }
    }
}

impl From<&str> for Cell {
    fn from(s: &str) -> Self {
        Cell::Text(s.to_string())
    }
}

impl From<String> for Cell {
    fn from(s: String) -> Self {
        Cell::Text(s)
    }
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Num(v)
    }
}

impl From<usize> for Cell {
    fn from(v: usize) -> Self {
        Cell::Int(v as u64)
    }
}

impl From<Option<f64>> for Cell {
    fn from(v: Option<f64>) -> Self {
        v.map_or(Cell::Empty, Cell::Num)
    }
}

/// A named table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Sheet name and CSV file stem (`Summary` → `summary.csv`).
    pub name: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// An empty table.
    pub fn new(name: &str, header: Vec<String>) -> Self {
        Self {
            name: name.into(),
            header,
            rows: Vec::new(),
        }
    }

    /// The CSV file name of this table.
    pub fn csv_name(&self) -> String {
        format!("{}.csv", self.name.to_lowercase().replace(' ', "_"))
    }

    /// Index of the column named `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// RFC 4180 CSV text (`\n` line ends, fields quoted when needed).
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        let line = |cells: &mut dyn Iterator<Item = String>, out: &mut String| {
            let fields: Vec<String> = cells.map(|c| quote(&c)).collect();
            out.push_str(&fields.join(","));
            out.push('\n');
        };
        line(&mut self.header.iter().cloned(), &mut out);
        for row in &self.rows {
            line(&mut row.iter().map(Cell::csv_text), &mut out);
        }
        out
    }
}

fn quote(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_and_formats() {
        let mut t = Table::new("Summary", vec!["a".into(), "b,c".into()]);
        t.rows.push(vec![Cell::Text("x\"y".into()), Cell::Num(0.1)]);
        t.rows.push(vec![Cell::Num(f64::NAN), Cell::Int(3)]);
        assert_eq!(t.to_csv(), "a,\"b,c\"\n\"x\"\"y\",0.1\n,3\n");
        assert_eq!(t.csv_name(), "summary.csv");
        assert_eq!(Cell::Num(2.0 / 3.0).display_text(), "0.6667");
    }
}
