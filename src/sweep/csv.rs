//! # `sweep.csv`: writer and reader
//!
//! Columns: `strategy`, `seed`, `target`, one column per varied key under its dotted name,
//! `status`, the metrics of [`super::metric_names`] (named as in `report.json`), `reason`, and
//! the grid position `run`, `combination`, `seed_index`. An empty cell is `null` in
//! `report.json`. Numbers are written as the shortest decimal that reads back to the same
//! `f64`, so a merge that reads shard files back writes the same bytes as the unsharded run.
//! Cells holding a comma, quote or newline are quoted (RFC 4180).

use super::{Plan, Row, SweepError, metric_names};
use crate::output::{OutputError, write_atomic_with};
use std::io::Write;
use std::path::Path;

/// The header of a plan's `sweep.csv`.
pub fn header(plan: &Plan) -> Vec<String> {
    let mut h: Vec<String> = ["strategy", "seed", "target"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend(plan.vary.iter().map(|v| v.key.clone()));
    h.push("status".into());
    h.extend(metric_names(plan.nav_only).iter().map(|s| s.to_string()));
    h.extend(["reason", "run", "combination", "seed_index"].map(String::from));
    h
}

fn quote(cell: &str) -> String {
    if cell.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", cell.replace('"', "\"\""))
    } else {
        cell.to_string()
    }
}

/// The cell of a metric: shortest round-trip decimal (`{:?}`), empty for `None`.
pub fn number(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| format!("{x:?}"))
}

fn cells(row: &Row) -> Vec<String> {
    let mut c = vec![
        row.strategy.clone(),
        row.seed.to_string(),
        row.target.clone(),
    ];
    c.extend(row.values.iter().cloned());
    c.push(row.status.clone());
    c.extend(row.metrics.iter().map(|&m| number(m)));
    c.push(row.reason.clone());
    c.extend([row.run, row.combination, row.seed_index].map(|n| n.to_string()));
    c
}

pub fn write(path: &Path, plan: &Plan, rows: &[Row]) -> Result<(), OutputError> {
    write_atomic_with(path, |w| {
        let line = |c: Vec<String>| c.iter().map(|s| quote(s)).collect::<Vec<_>>().join(",");
        writeln!(w, "{}", line(header(plan)))?;
        for r in rows {
            writeln!(w, "{}", line(cells(r)))?;
        }
        Ok(())
    })
}

/// Splits CSV text into records of cells (RFC 4180 quoting).
fn records(text: &str) -> Result<Vec<Vec<String>>, String> {
    let mut out = Vec::new();
    let mut record = Vec::new();
    let mut cell = String::new();
    let mut chars = text.chars().peekable();
    let mut quoted = false;
    let mut line = 1;
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    cell.push('"');
                }
                '"' => quoted = false,
                '\n' => {
                    line += 1;
                    cell.push(c);
                }
                _ => cell.push(c),
            }
            continue;
        }
        match c {
            '"' if cell.is_empty() => quoted = true,
            ',' => record.push(std::mem::take(&mut cell)),
            '\r' => {}
            '\n' => {
                record.push(std::mem::take(&mut cell));
                out.push(std::mem::take(&mut record));
                line += 1;
            }
            _ => cell.push(c),
        }
    }
    if quoted {
        return Err(format!("a quoted cell is not closed (line {line})"));
    }
    if !cell.is_empty() || !record.is_empty() {
        record.push(cell);
        out.push(record);
    }
    Ok(out)
}

/// Reads a `sweep.csv` written for `plan`.
pub fn read(path: &Path, plan: &Plan) -> Result<Vec<Row>, SweepError> {
    let name = path.display().to_string();
    let bad = |msg: String| SweepError::Input(format!("{name}: {msg}"));
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("cannot read it ({e}): is the shard complete?")))?;
    let recs = records(&text).map_err(bad)?;
    let expected = header(plan);
    let Some((head, body)) = recs.split_first() else {
        return Err(bad("is empty: rerun that shard".into()));
    };
    if *head != expected {
        return Err(bad(format!(
            "its header is not the one its sweep.json implies ({}): rerun that shard",
            expected.join(",")
        )));
    }
    let n_vary = plan.vary.len();
    let n_metrics = metric_names(plan.nav_only).len();
    let mut rows = Vec::with_capacity(body.len());
    for (i, rec) in body.iter().enumerate() {
        let line = i + 2;
        if rec.len() != expected.len() {
            return Err(bad(format!(
                "line {line} has {} cells, the header {}: rerun that shard",
                rec.len(),
                expected.len()
            )));
        }
        let int = |s: &str, col: &str| {
            s.parse::<u64>()
                .map_err(|_| bad(format!("line {line}: {col} '{s}' is not a whole number")))
        };
        let metrics = rec[4 + n_vary..4 + n_vary + n_metrics]
            .iter()
            .zip(metric_names(plan.nav_only))
            .map(|(s, col)| {
                if s.is_empty() {
                    Ok(None)
                } else {
                    s.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .map(Some)
                        .ok_or_else(|| bad(format!("line {line}: {col} '{s}' is not a number")))
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        let tail = 4 + n_vary + n_metrics;
        let row = Row {
            strategy: rec[0].clone(),
            seed: int(&rec[1], "seed")?,
            target: rec[2].clone(),
            values: rec[3..3 + n_vary].to_vec(),
            status: rec[3 + n_vary].clone(),
            metrics,
            reason: rec[tail].clone(),
            run: int(&rec[tail + 1], "run")? as usize,
            combination: int(&rec[tail + 2], "combination")? as usize,
            seed_index: int(&rec[tail + 3], "seed_index")? as usize,
        };
        // The grid position must agree with the plan, or the merge would mix sweeps.
        let consistent = row.run == row.combination * plan.seeds + row.seed_index
            && row.combination < plan.combinations()
            && row.seed_index < plan.seeds
            && row.values == plan.values_of(row.combination);
        if !consistent {
            return Err(bad(format!(
                "line {line}: run {} is not where sweep.json puts it: rerun that shard",
                row.run
            )));
        }
        rows.push(row);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_cells_round_trip() {
        let recs = records("a,\"b, c\",\"say \"\"hi\"\"\"\n1,,3\n").unwrap();
        assert_eq!(recs[0], vec!["a", "b, c", "say \"hi\""]);
        assert_eq!(recs[1], vec!["1", "", "3"]);
        assert_eq!(quote("b, c"), "\"b, c\"");
    }

    #[test]
    fn numbers_round_trip_exactly() {
        for x in [0.1, 1.0 / 3.0, -1e-300, 6.02e23, 0.0] {
            let s = number(Some(x));
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
        assert_eq!(number(None), "");
    }
}
