//! Rows of numbers from text files: a surveyed bed's profile
//! ([`Polygon::read_profile`](crate::scene::polygon::Polygon::read_profile)), a wave
//! maker's or a gate's drive record ([`Table::read`](crate::dynamics::Table::read)).

/// The rows of `text`, each `columns` numbers separated by spaces, tabs or commas. Blank
/// lines and lines beginning with `#` are skipped, and so is one line before the first
/// row that is not numbers (a header); a UTF-8 byte-order mark at the start is ignored
/// (a spreadsheet's, which would otherwise make the first row a header). `meaning` names
/// the columns in the message for a row of another length, as "(x, z)". An error gives
/// the line (1 for the first) and what is wrong there.
pub(crate) fn number_rows(
    text: &str,
    columns: usize,
    meaning: &str,
) -> Result<Vec<Vec<f64>>, (usize, String)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let (mut rows, mut header) = (Vec::new(), false);
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let numbers: Result<Vec<f64>, _> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|w| !w.is_empty())
            .map(str::parse::<f64>)
            .collect();
        match numbers {
            Ok(row) if row.len() == columns => rows.push(row),
            Ok(row) => {
                return Err((
                    n + 1,
                    format!("{} numbers, expected {columns} {meaning}", row.len()),
                ));
            }
            Err(_) if rows.is_empty() && !header => header = true,
            Err(e) => return Err((n + 1, format!("{line:?}: {e}"))),
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::number_rows;

    #[test]
    fn rows_headers_comments_and_errors() {
        let text = "\u{feff}# record\nt [s], x [m]\n0, 0\n\n0.5\t0.1\r\n1 0.2\n";
        let rows = number_rows(text, 2, "(t, x)").unwrap();
        assert_eq!(rows, vec![vec![0.0, 0.0], vec![0.5, 0.1], vec![1.0, 0.2]]);
        // Without a header, the byte-order mark does not cost the first row.
        let rows = number_rows("\u{feff}0 1\n2 3\n", 2, "").unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(
            number_rows("0 0\n1 0 5\n", 2, "(x, z)"),
            Err((2, "3 numbers, expected 2 (x, z)".into()))
        );
        let (line, reason) = number_rows("a b\n0 0\nc d\n", 2, "").unwrap_err();
        assert_eq!(line, 3);
        assert!(reason.contains("\"c d\""), "{reason}");
    }
}
