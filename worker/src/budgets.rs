//! The wall-clock budget of each kind's analyses (docs/design.md, "A budget per job"): a leaf
//! module, read by the configuration (which parses it) and by the pool (which enforces it).

use std::time::Duration;

/// The wall-clock budget of each kind's analyses: the kind's default
/// ([`analysis::Kind::default_budget_s`]) unless the worker's configuration names it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Budgets(Vec<(analysis::Kind, Duration)>);

impl Budgets {
    /// `kind=seconds` pairs, comma-separated (empty: every default). An unknown kind, a
    /// budget that is not a positive number of seconds, or a kind named twice is refused.
    pub fn parse(s: &str) -> Result<Budgets, String> {
        let mut out: Vec<(analysis::Kind, Duration)> = Vec::new();
        for pair in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (kind, secs) = pair
                .split_once('=')
                .ok_or_else(|| format!("`{pair}`: write kind=seconds"))?;
            let kind = analysis::Kind::parse(kind.trim()).map_err(|e| e.to_string())?;
            let secs: f64 = secs
                .trim()
                .parse()
                .ok()
                .filter(|x: &f64| x.is_finite() && *x > 0.0 && *x <= 1e7)
                .ok_or_else(|| {
                    format!("`{pair}`: the budget is a number of seconds in (0, 1e7]")
                })?;
            if out.iter().any(|(k, _)| *k == kind) {
                return Err(format!("`{}` is given twice", kind.as_str()));
            }
            out.push((kind, Duration::from_secs_f64(secs)));
        }
        Ok(Budgets(out))
    }

    /// The budget of one analysis of `kind`.
    pub fn of(&self, kind: analysis::Kind) -> Duration {
        self.0
            .iter()
            .find(|(k, _)| *k == kind)
            .map(|(_, d)| *d)
            .unwrap_or_else(|| Duration::from_secs(kind.default_budget_s()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use analysis::Kind;

    #[test]
    fn budgets_parse_over_the_defaults_and_refuse_what_is_not_a_budget() {
        let b = Budgets::parse(" modal=2.5, nonlinear_transmissibility = 7200 ").unwrap();
        assert_eq!(b.of(Kind::Modal), Duration::from_millis(2500));
        assert_eq!(
            b.of(Kind::NonlinearTransmissibility),
            Duration::from_secs(7200)
        );
        assert_eq!(
            b.of(Kind::Response),
            Duration::from_secs(Kind::Response.default_budget_s())
        );
        assert_eq!(Budgets::parse("").unwrap(), Budgets::default());
        for bad in [
            "modal",
            "modal=0",
            "modal=-1",
            "modal=x",
            "galley=10",
            "modal=1,modal=2",
            "modal=inf",
        ] {
            assert!(Budgets::parse(bad).is_err(), "{bad}");
        }
    }
}
