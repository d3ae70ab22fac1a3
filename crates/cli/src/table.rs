//! A plain text table with right-aligned numeric columns.

/// Formats `rows` under `header`; columns listed in `right` are right-aligned.
pub fn render(header: &[&str], rows: &[Vec<String>], right: &[usize]) -> String {
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for row in rows {
        for (k, cell) in row.iter().enumerate() {
            widths[k] = widths[k].max(cell.chars().count());
        }
    }
    let line = |cells: Vec<&str>| {
        let parts: Vec<String> = cells
            .iter()
            .enumerate()
            .map(|(k, c)| if right.contains(&k) { format!("{c:>w$}", w = widths[k]) } else { format!("{c:<w$}", w = widths[k]) })
            .collect();
        parts.join("  ").trim_end().to_owned()
    };
    let mut out = line(header.to_vec());
    out.push('\n');
    for row in rows {
        out += &line(row.iter().map(String::as_str).collect());
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn aligns_columns() {
        let t = super::render(&["a", "num"], &[vec!["long".into(), "1".into()], vec!["x".into(), "22".into()]], &[1]);
        assert_eq!(t, "a     num\nlong    1\nx      22\n");
    }
}
