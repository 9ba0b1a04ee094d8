//! A summary table: the report writes it as an HTML `<table>`, the CLI prints the same cells as aligned text.

/// Title, text before the table, column headers (units included), rows of cells and notes after it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Heading of the table.
    pub title: String,
    /// Lines printed above the table (solver, status, …).
    pub intro: Vec<String>,
    /// Column headers, units included.
    pub header: Vec<String>,
    /// Each row as many cells as `header`; a shorter row's last cell spans the remaining columns.
    pub rows: Vec<Vec<String>>,
    /// Lines printed below the table (legend of marks, starts, …).
    pub notes: Vec<String>,
}

impl Table {
    /// A table of CSV text (read with the `csv` crate, so quoted cells may hold commas): the first record is
    /// the header; cells are trimmed, empty lines skipped.
    pub fn from_csv(title: &str, csv: &str) -> Table {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(csv.as_bytes());
        let mut records = reader
            .records()
            .filter_map(|r| r.ok())
            .map(|r| r.iter().map(|c| c.trim().to_string()).collect::<Vec<_>>())
            .filter(|r| !(r.len() == 1 && r[0].is_empty()));
        Table {
            title: title.to_string(),
            header: records.next().unwrap_or_default(),
            rows: records.collect(),
            ..Default::default()
        }
    }

    /// Aligned text: the first column left-aligned, the others right-aligned, two spaces between columns; the
    /// last cell of a row shorter than the widest spans the columns after it (left-aligned, not counted in the
    /// column widths).
    pub fn text(&self) -> String {
        let nc = self
            .rows
            .iter()
            .map(Vec::len)
            .chain([self.header.len()])
            .max()
            .unwrap_or(0);
        let cell = |r: &Vec<String>, c: usize| r.get(c).cloned().unwrap_or_default();
        // The last cell of a short row spans the columns after it (e.g. why a walk was not simulated).
        let spans = |r: &Vec<String>, c: usize| c > 0 && c + 1 == r.len() && r.len() < nc;
        let width: Vec<usize> = (0..nc)
            .map(|c| {
                self.rows
                    .iter()
                    .chain([&self.header])
                    .filter(|r| !spans(r, c))
                    .map(|r| cell(r, c).chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let line = |r: &Vec<String>| {
            let mut cells = Vec::with_capacity(nc);
            for c in 0..nc {
                let s = cell(r, c);
                if spans(r, c) {
                    cells.push(s);
                    break;
                }
                let pad = " ".repeat(width[c].saturating_sub(s.chars().count()));
                cells.push(if c == 0 {
                    format!("{s}{pad}")
                } else {
                    format!("{pad}{s}")
                });
            }
            cells.join("  ").trim_end().to_string()
        };
        let mut out = String::new();
        for l in &self.intro {
            out.push_str(l);
            out.push('\n');
        }
        if !self.intro.is_empty() {
            out.push('\n');
        }
        if !self.header.is_empty() {
            out.push_str(&line(&self.header));
            out.push('\n');
        }
        for r in &self.rows {
            out.push_str(&line(r));
            out.push('\n');
        }
        if !self.notes.is_empty() {
            out.push('\n');
        }
        for l in &self.notes {
            out.push_str(l);
            out.push('\n');
        }
        out
    }
}
