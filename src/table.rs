//! Plain-text tables: the paper's layout (one row per planner, one column per robot,
//! wrapped into blocks like its Table 2) and simple aligned key/value tables.

/// A table with a label column and value columns, printed in blocks that fit `width`.
pub struct PaperTable {
    pub title: String,
    pub columns: Vec<String>,
    pub rows: Vec<(String, Vec<String>)>,
}

impl PaperTable {
    pub fn new(title: impl Into<String>, columns: Vec<String>) -> Self {
        PaperTable { title: title.into(), columns, rows: Vec::new() }
    }

    pub fn row(&mut self, label: impl Into<String>, cells: Vec<String>) {
        self.rows.push((label.into(), cells));
    }

    pub fn render(&self, width: usize) -> String {
        let label_w = self.rows.iter().map(|(l, _)| l.len()).max().unwrap_or(0).max(6);
        let col_w: Vec<usize> = (0..self.columns.len())
            .map(|c| {
                let cells = self.rows.iter().filter_map(|(_, v)| v.get(c)).map(|s| s.len());
                cells.chain(std::iter::once(self.columns[c].len())).max().unwrap_or(0)
            })
            .collect();
        let mut out = format!("{}\n", self.title);
        let mut start = 0;
        while start < self.columns.len() {
            let mut end = start;
            let mut used = label_w;
            while end < self.columns.len() && (end == start || used + 2 + col_w[end] <= width) {
                used += 2 + col_w[end];
                end += 1;
            }
            out.push_str(&format!("{:<label_w$}", ""));
            for (name, w) in self.columns[start..end].iter().zip(&col_w[start..end]) {
                out.push_str(&format!("  {name:>w$}"));
            }
            out.push('\n');
            for (label, cells) in &self.rows {
                out.push_str(&format!("{label:<label_w$}"));
                for (c, w) in (start..end).zip(&col_w[start..end]) {
                    out.push_str(&format!("  {:>w$}", cells.get(c).map(String::as_str).unwrap_or("")));
                }
                out.push('\n');
            }
            start = end;
            if start < self.columns.len() {
                out.push('\n');
            }
        }
        out
    }
}

/// A number with `d` decimals, without a negative zero.
pub fn fixed(x: f64, d: usize) -> String {
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let s = format!("{x:.d$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') { s[1..].to_string() } else { s }
}
