//! The one table type of the report's pages: a header and rows of already formatted cells, rendered as a Markdown
//! table or as CSV. Every page computes typed results first, turns them into a [`Table`] (where the formatting of
//! numbers lives), and renders it here, so that no page spells `|---|` or a CSV separator itself.

/// A table of `N` columns: a header and rows of formatted cells. The width is part of the type, so a row of the
/// wrong length does not compile.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table<const N: usize> {
    header: [String; N],
    rows: Vec<[String; N]>,
}

impl<const N: usize> Table<N> {
    /// An empty table with this header.
    pub fn new<S: Into<String>>(header: [S; N]) -> Self {
        Self {
            header: header.map(Into::into),
            rows: Vec::new(),
        }
    }

    /// Appends one row.
    pub fn push(&mut self, row: [String; N]) {
        self.rows.push(row);
    }

    /// The column names.
    pub fn header(&self) -> &[String; N] {
        &self.header
    }

    /// The rows, in the order they were pushed.
    pub fn rows(&self) -> &[[String; N]] {
        &self.rows
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// A Markdown (GitHub) table: the header, the `|---|` separator and one line per row, each ending in a
    /// newline. A `|` inside a cell is escaped so that it cannot split the cell.
    pub fn markdown(&self) -> String {
        let line = |cells: &[String]| {
            let escaped: Vec<String> = cells.iter().map(|c| c.replace('|', "\\|")).collect();
            format!("| {} |\n", escaped.join(" | "))
        };
        let mut md = line(&self.header);
        md.push('|');
        md.push_str(&"---|".repeat(N));
        md.push('\n');
        for row in &self.rows {
            md.push_str(&line(row));
        }
        md
    }

    /// CSV with a header line, `\n` line ends, and a field quoted only where it must be (it holds a comma, a
    /// quote or a line break), written by the `csv` crate.
    pub fn csv(&self) -> String {
        let mut writer = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new());
        // Writing into a `Vec` cannot fail (no I/O), and every field is a `String`, so the bytes are UTF-8.
        for record in std::iter::once(&self.header).chain(&self.rows) {
            writer
                .write_record(record)
                .expect("writing CSV into memory cannot fail");
        }
        let bytes = writer
            .into_inner()
            .expect("flushing CSV into memory cannot fail");
        String::from_utf8(bytes).expect("CSV written from strings is UTF-8")
    }
}
