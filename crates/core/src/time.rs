//! UTC helpers: civil dates ⇄ Unix days, and absolute times from an ASTERIX time of day
//! (seconds since midnight, wrapping at 86 400 s) with midnight roll-over.

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's `days_from_civil`).
pub fn days_from_civil(year: i64, month: u32, day: u32) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let m = i64::from(month);
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + i64::from(day) - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The civil date of a day count since 1970-01-01.
pub fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

/// Parses `YYYY-MM-DD` (years 1-9999) into Unix days.
pub fn parse_date(text: &str) -> Result<i64, String> {
    let parts: Vec<&str> = text.split('-').collect();
    let bad = || format!("bad date '{text}' (expected YYYY-MM-DD)");
    let [y, m, d] = parts.as_slice() else {
        return Err(bad());
    };
    let (y, m, d): (i64, u32, u32) = (
        y.parse().map_err(|_| bad())?,
        m.parse().map_err(|_| bad())?,
        d.parse().map_err(|_| bad())?,
    );
    if !(1..=9999).contains(&y) || !(1..=12).contains(&m) || !(1..=31).contains(&d) {
        return Err(bad());
    }
    let days = days_from_civil(y, m, d);
    if civil_from_days(days) != (y, m, d) {
        return Err(bad());
    }
    Ok(days)
}

/// Formats Unix days as `YYYY-MM-DD`.
pub fn format_date(days: i64) -> String {
    let (y, m, d) = civil_from_days(days);
    format!("{y:04}-{m:02}-{d:02}")
}

/// Seconds per day.
pub const DAY_S: f64 = 86_400.0;

/// Turns ASTERIX times of day into a continuous time, seconds since midnight of the
/// recording date, unwrapping midnight: a time of day that jumps back by more than half a
/// day from the previous one is taken as the next day. Small backwards steps (reports out
/// of order) are kept as they are.
#[derive(Debug, Clone, Default)]
pub struct TodUnwrapper {
    last: Option<f64>,
    day_offset_s: f64,
}

impl TodUnwrapper {
    /// A fresh unwrapper; the first time of day is taken on day 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// Continuous seconds since midnight of day 0 for `tod_s`.
    pub fn unwrap(&mut self, tod_s: f64) -> f64 {
        if let Some(last) = self.last {
            let t = tod_s + self.day_offset_s;
            if t < last - DAY_S / 2.0 {
                self.day_offset_s += DAY_S;
            } else if t > last + DAY_S / 2.0 && self.day_offset_s >= DAY_S {
                // a late report from before midnight
                let t_prev = tod_s + self.day_offset_s - DAY_S;
                self.last = Some(last.max(t_prev));
                return t_prev;
            }
        }
        let t = tod_s + self.day_offset_s;
        self.last = Some(self.last.map_or(t, |l| l.max(t)));
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(days_from_civil(2000, 3, 1), 11_017);
        assert_eq!(civil_from_days(20_000), (2024, 10, 4));
        assert_eq!(
            parse_date("2026-12-13").map(format_date).as_deref(),
            Ok("2026-12-13")
        );
        assert!(parse_date("2026-02-30").is_err());
        assert!(parse_date("2026/02/03").is_err());
    }

    #[test]
    fn midnight_roll_over() {
        let mut u = TodUnwrapper::new();
        assert_eq!(u.unwrap(86_399.0), 86_399.0);
        assert_eq!(u.unwrap(0.5), 86_400.5);
        // a straggler from before midnight stays on day 0
        assert_eq!(u.unwrap(86_399.5), 86_399.5);
        assert_eq!(u.unwrap(1.0), 86_401.0);
        // small backwards steps are kept
        assert_eq!(u.unwrap(0.9), 86_400.9);
    }
}
