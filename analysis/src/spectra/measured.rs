//! Measured deck spectra: frequency–value pairs as a handheld meter or an analyser exports
//! them, with what the values mean (quantity, metric, unit).
//!
//! CSV needs a header row. The frequency column is the first whose header starts with `f`
//! (`f`, `freq`, `frequency`, `Frequency [Hz]`…); the value column is the one headed `value`,
//! or else the only other column. The delimiter is taken from the header (`;`, tab or `,`);
//! with `;` or tab a decimal comma is accepted, as European meters write it. Every bad cell
//! is reported with its line and column (1-based, as a spreadsheet shows them) and nothing is
//! kept.

use super::convert::{parse_unit, ConvertError, Metric, Quantity};

/// One bad cell or row of a CSV file.
#[derive(Debug, Clone, PartialEq, thiserror::Error, serde::Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[error("line {line}, column {column} ({column_name}): {detail}")]
pub struct CsvError {
    /// 1-based line of the file.
    pub line: u64,
    /// 1-based column.
    pub column: usize,
    /// The column's header (`""` where there is none).
    pub column_name: String,
    pub detail: String,
}

/// Samples as read, in the file's unit: `frequency_hz` strictly ascending and > 0, values ≥ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    pub frequency_hz: Vec<f64>,
    pub value: Vec<f64>,
}

/// Parses a CSV export; `Err` lists every problem found (up to 50, then stops reading).
pub fn parse_csv(text: &str) -> Result<Samples, Vec<CsvError>> {
    let delimiter = sniff_delimiter(text.lines().next().unwrap_or(""));
    let mut rdr = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers: Vec<String> = match rdr.headers() {
        Ok(h) => h.iter().map(str::to_string).collect(),
        Err(e) => return Err(vec![csv_error(1, 0, "", format!("unreadable header: {e}"))]),
    };
    let cols = Columns::find(headers, delimiter != b',').map_err(|e| vec![e])?;
    let (f, v, mut errors) = cols.read_records(rdr.records());
    if errors.is_empty() && f.is_empty() {
        errors.push(csv_error(
            2,
            cols.fcol,
            &cols.headers[cols.fcol],
            "no data rows after the header".into(),
        ));
    }
    if errors.is_empty() {
        Ok(Samples {
            frequency_hz: f,
            value: v,
        })
    } else {
        Err(errors)
    }
}

/// The delimiter the header row uses: `;`, else tab, else `,`.
fn sniff_delimiter(header_line: &str) -> u8 {
    if header_line.contains(';') {
        b';'
    } else if header_line.contains('\t') {
        b'\t'
    } else {
        b','
    }
}

/// A [`CsvError`] at a 0-based `column` (reported 1-based, as a spreadsheet shows it).
fn csv_error(line: u64, column: usize, name: &str, detail: String) -> CsvError {
    CsvError {
        line,
        column: column + 1,
        column_name: name.to_string(),
        detail,
    }
}

/// The header row and the two columns read from each record.
struct Columns {
    headers: Vec<String>,
    /// Frequency column (0-based).
    fcol: usize,
    /// Value column (0-based).
    vcol: usize,
    /// Whether `2,5` reads as 2.5 (`;`- or tab-separated files, as European meters write).
    decimal_comma: bool,
}

impl Columns {
    /// Picks the frequency and value columns from the header (see the module doc).
    fn find(headers: Vec<String>, decimal_comma: bool) -> Result<Columns, CsvError> {
        let lower: Vec<String> = headers.iter().map(|h| h.to_lowercase()).collect();
        let Some(fcol) = lower.iter().position(|h| h.starts_with('f')) else {
            return Err(csv_error(
                1,
                0,
                "",
                "missing column: no header starts with `f` (frequency)".into(),
            ));
        };
        let others: Vec<usize> = (0..headers.len()).filter(|&i| i != fcol).collect();
        let vcol = match lower.iter().position(|h| h == "value") {
            Some(i) => i,
            None if others.len() == 1 => others[0],
            None => {
                return Err(csv_error(
                    1,
                    others.first().copied().unwrap_or(headers.len()),
                    "",
                    format!(
                        "missing column: expected a column headed `value` or exactly one column besides `{}`",
                        headers[fcol]
                    ),
                ))
            }
        };
        Ok(Columns {
            headers,
            fcol,
            vcol,
            decimal_comma,
        })
    }

    /// Reads every record into frequencies, values and errors, stopping after 50 errors.
    fn read_records(
        &self,
        records: impl Iterator<Item = csv::Result<csv::StringRecord>>,
    ) -> (Vec<f64>, Vec<f64>, Vec<CsvError>) {
        const MAX_ERRORS: usize = 50;
        let (mut f, mut v, mut errors) = (Vec::new(), Vec::new(), Vec::new());
        for rec in records {
            if errors.len() >= MAX_ERRORS {
                break;
            }
            let rec = match rec {
                Ok(r) => r,
                Err(e) => {
                    let line = e.position().map_or(0, |p| p.line());
                    errors.push(csv_error(line, 0, "", format!("unreadable row: {e}")));
                    continue;
                }
            };
            if rec.iter().all(str::is_empty) {
                continue; // blank line
            }
            self.read_row(&rec, &mut f, &mut v, &mut errors);
        }
        (f, v, errors)
    }

    /// Checks one non-blank record; its pair is kept only when both cells are numbers (the
    /// range and order errors go to `errors`, which fails the whole file anyway).
    fn read_row(
        &self,
        rec: &csv::StringRecord,
        f: &mut Vec<f64>,
        v: &mut Vec<f64>,
        errors: &mut Vec<CsvError>,
    ) {
        let line = rec.position().map_or(0, |p| p.line());
        let (fcol, vcol) = (self.fcol, self.vcol);
        let (fx, vx) = (
            self.cell(rec, line, fcol, errors),
            self.cell(rec, line, vcol, errors),
        );
        if let Some(fx) = fx {
            if fx <= 0.0 {
                errors.push(csv_error(
                    line,
                    fcol,
                    &self.headers[fcol],
                    format!("frequency must be > 0 Hz, is {fx}"),
                ));
            } else if let Some(prev) = f.last().filter(|p| fx <= **p) {
                errors.push(csv_error(
                    line,
                    fcol,
                    &self.headers[fcol],
                    format!("frequencies must be strictly ascending: {fx} follows {prev}"),
                ));
            }
        }
        if let Some(vx) = vx.filter(|x| *x < 0.0) {
            errors.push(csv_error(
                line,
                vcol,
                &self.headers[vcol],
                format!("value must be ≥ 0, is {vx}"),
            ));
        }
        if let (Some(fx), Some(vx)) = (fx, vx) {
            f.push(fx);
            v.push(vx);
        }
    }

    /// The number in column `col`, or `None` with its error pushed.
    fn cell(
        &self,
        rec: &csv::StringRecord,
        line: u64,
        col: usize,
        errors: &mut Vec<CsvError>,
    ) -> Option<f64> {
        let name = &self.headers[col];
        match rec.get(col) {
            None | Some("") => {
                errors.push(csv_error(line, col, name, "missing value".into()));
                None
            }
            Some(s) => self.number(s).or_else(|| {
                errors.push(csv_error(
                    line,
                    col,
                    name,
                    format!("`{s}` is not a finite number"),
                ));
                None
            }),
        }
    }

    /// A finite number, with a decimal comma where the delimiter allows one.
    fn number(&self, s: &str) -> Option<f64> {
        let owned;
        let s = if self.decimal_comma && s.contains(',') {
            owned = s.replace(',', ".");
            owned.as_str()
        } else {
            s
        };
        s.parse::<f64>().ok().filter(|x| x.is_finite())
    }
}

/// A measured spectrum in SI, with the unit it came in.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    pub quantity: Quantity,
    pub metric: Metric,
    /// The unit as the user wrote it (values are kept in SI: m, m/s, m/s², or their squares
    /// per Hz for a PSD).
    pub original_unit: String,
    pub frequency_hz: Vec<f64>,
    pub value_si: Vec<f64>,
}

impl Measured {
    /// Converts samples in `unit` to SI, checking that the unit fits `quantity` and `metric`.
    pub fn new(
        samples: Samples,
        quantity: Quantity,
        metric: Metric,
        unit: &str,
    ) -> Result<Measured, MeasuredError> {
        let u = parse_unit(unit)?;
        if u.quantity != quantity {
            return Err(MeasuredError::UnitQuantity {
                unit: unit.to_string(),
                quantity,
            });
        }
        u.check_metric(unit, metric)?;
        Ok(Measured {
            quantity,
            metric,
            original_unit: unit.to_string(),
            value_si: samples.value.iter().map(|x| x * u.to_si).collect(),
            frequency_hz: samples.frequency_hz,
        })
    }
}

/// Why measured samples cannot be given their meaning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeasuredError {
    #[error(transparent)]
    Unit(#[from] ConvertError),
    #[error("unit `{unit}` is not a unit of {quantity:?}")]
    UnitQuantity { unit: String, quantity: Quantity },
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A handheld vibration meter's export: `;`-separated, decimal comma, units in the header.
    #[test]
    fn handheld_meter_export() {
        let text = "Frequency [Hz];Velocity RMS [mm/s]\n2,5;0,81\n3,15;1,42\n\n4;2,05\n";
        let s = parse_csv(text).unwrap();
        assert_eq!(s.frequency_hz, vec![2.5, 3.15, 4.0]);
        assert_eq!(s.value, vec![0.81, 1.42, 2.05]);
        let m = Measured::new(s, Quantity::Velocity, Metric::Rms, "mm/s").unwrap();
        assert_eq!(m.original_unit, "mm/s");
        assert!((m.value_si[1] - 1.42e-3).abs() < 1e-18);
    }

    fn first(text: &str) -> CsvError {
        parse_csv(text).unwrap_err().remove(0)
    }

    #[test]
    fn bad_files_name_line_and_column() {
        let e = first("frequency_hz,value\n1,0.1\n2,abc\n");
        assert_eq!((e.line, e.column, e.column_name.as_str()), (3, 2, "value"));
        assert!(e.detail.contains("not a finite number"), "{e}");

        let e = first("frequency_hz,value\n1,0.1\n-2,0.3\n");
        assert_eq!((e.line, e.column), (3, 1));
        assert!(e.detail.contains("> 0 Hz"), "{e}");

        let e = first("frequency_hz,value\n1,0.1\n3,0.2\n2,0.3\n");
        assert_eq!((e.line, e.column), (4, 1));
        assert!(e.detail.contains("ascending"), "{e}");

        let e = first("frequency_hz,value\n1,0.1\n2\n");
        assert_eq!(
            (e.line, e.column, e.detail.as_str()),
            (3, 2, "missing value")
        );

        let e = first("amplitude,value\n1,0.1\n");
        assert_eq!(e.line, 1);
        assert!(e.detail.starts_with("missing column"), "{e}");

        let e = first("f,a,b\n1,2,3\n");
        assert!(e.detail.starts_with("missing column"), "{e}");

        let e = first("frequency_hz,value\n");
        assert!(e.detail.contains("no data rows"), "{e}");
    }

    #[test]
    fn every_bad_cell_is_listed() {
        let errs = parse_csv("f,value\nx,1\n2,y\n3,-1\n").unwrap_err();
        let at: Vec<(u64, usize)> = errs.iter().map(|e| (e.line, e.column)).collect();
        assert_eq!(at, vec![(2, 1), (3, 2), (4, 2)]);
    }

    #[test]
    fn unit_must_fit_quantity_and_metric() {
        let s = || parse_csv("f,value\n1,1\n").unwrap();
        assert!(Measured::new(s(), Quantity::Velocity, Metric::Rms, "m/s^2").is_err());
        assert!(Measured::new(s(), Quantity::Velocity, Metric::Psd, "mm/s").is_err());
        let m = Measured::new(s(), Quantity::Acceleration, Metric::Psd, "g^2/Hz").unwrap();
        assert!((m.value_si[0] - 9.80665f64.powi(2)).abs() < 1e-12);
    }
}
