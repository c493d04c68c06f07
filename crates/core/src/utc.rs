//! Civil time, through `jiff`: UTC text from epoch milliseconds, and epoch milliseconds from a
//! civil date and clock time at an offset from UTC. Only real dates pass (no 31 February, years
//! 1–9999 as feeds and reports write them), so the day generator, the feed parsers and every
//! report share one rule.

use jiff::Timestamp;
use jiff::civil::{Date, DateTime};
use jiff::tz::Offset;

/// Epoch milliseconds from 0001-01-01T00:00:00Z to 9999-12-31T23:59:59.999Z: the times a
/// feed, a report or an RFC 3339 text can carry.
pub const WRITABLE_MS: std::ops::RangeInclusive<i64> = -62_135_596_800_000..=253_402_300_799_999;

/// `2026-12-13T07:00:00Z` from epoch milliseconds (the second it falls in); a time beyond
/// what a calendar can write (past year 9999) is written as the number it is.
pub fn format_utc(ms: i64) -> String {
    match Timestamp::from_second(ms.div_euclid(1000)) {
        Ok(t) if WRITABLE_MS.contains(&ms) => t.strftime("%Y-%m-%dT%H:%M:%SZ").to_string(),
        _ => format!("{ms} ms after 1970-01-01T00:00:00Z"),
    }
}

/// Epoch milliseconds of `year-month-day hour:minute` plus `millis` (into the minute, up to
/// 60 999 for a leap second) on a clock `offset_minutes` from UTC; None when that is not a
/// real date and time.
pub fn civil_ms(
    (year, month, day): (i64, u32, u32),
    (hour, minute): (u32, u32),
    millis: i64,
    offset_minutes: i32,
) -> Option<i64> {
    if !(1..=9999).contains(&year) || !(0..61_000).contains(&millis) {
        return None;
    }
    let date = Date::new(year as i16, month.try_into().ok()?, day.try_into().ok()?).ok()?;
    let clock = DateTime::from_parts(
        date,
        jiff::civil::Time::new(hour.try_into().ok()?, minute.try_into().ok()?, 0, 0).ok()?,
    );
    let offset = Offset::from_seconds(offset_minutes.checked_mul(60)?).ok()?;
    Some(offset.to_timestamp(clock).ok()?.as_millisecond() + millis)
}

/// The civil date and clock time (milliseconds included) of epoch milliseconds on a clock
/// `offset_minutes` from UTC, for writing feeds; None outside years 1–9999.
pub fn civil_of(ms: i64, offset_minutes: i32) -> Option<DateTime> {
    let offset = Offset::from_seconds(offset_minutes.checked_mul(60)?).ok()?;
    let local = offset.to_datetime(Timestamp::from_millisecond(ms).ok()?);
    (1..=9999).contains(&local.year()).then_some(local)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_dates_only() {
        assert_eq!(civil_ms((1970, 1, 1), (0, 0), 0, 0), Some(0));
        assert_eq!(
            civil_ms((2026, 12, 14), (11, 50), 1_500, -300),
            Some(1_797_267_001_500)
        );
        assert_eq!(format_utc(1_797_267_001_500), "2026-12-14T16:50:01Z");
        assert_eq!(civil_ms((2026, 2, 31), (0, 0), 0, 0), None);
        assert_eq!(
            civil_ms((2024, 2, 29), (0, 0), 0, 0),
            Some(1_709_164_800_000)
        );
        assert_eq!(civil_ms((9_999_999_999, 1, 1), (0, 0), 0, 0), None);
        assert_eq!(civil_ms((2026, 1, 1), (24, 0), 0, 0), None);
        assert_eq!(
            format_utc(i64::MAX),
            format!("{} ms after 1970-01-01T00:00:00Z", i64::MAX)
        );
        let t = civil_of(1_797_267_001_500, -300).unwrap();
        assert_eq!(
            t.strftime("%Y/%m/%d %H:%M:%S%.3f").to_string(),
            "2026/12/14 11:50:01.500"
        );
    }
}
