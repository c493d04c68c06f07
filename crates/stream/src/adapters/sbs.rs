//! SBS-1 (BaseStation) text, as dump1090/readsb serve it on TCP port 30003: 22
//! comma-separated fields per line, `MSG` lines carrying transmission types 1–8. Empty
//! fields mean "not in this message"; the tracker merges them per aircraft.

use super::{LineError, Observation};

/// What to do with a line: an observation, or nothing (non-`MSG` lines are not aircraft
/// data: `SEL`, `ID`, `AIR`, `STA`, `CLK`).
pub type Parsed = Option<Observation>;

const FIELDS: usize = 22;

/// Parses one line (with or without its `\r\n`). `utc_offset_min` is the receiver's clock
/// offset from UTC: dump1090 writes local time.
pub fn parse(line: &str, utc_offset_min: i32) -> Result<Parsed, LineError> {
    let line = line.trim_end_matches(['\r', '\n']);
    if line.trim().is_empty() {
        return Ok(None);
    }
    let mut f: [&str; FIELDS] = [""; FIELDS];
    let mut n = 0;
    for (i, part) in line.split(',').enumerate() {
        if i >= FIELDS {
            return Err(LineError::new("line", format!("more than {FIELDS} fields")));
        }
        f[i] = part.trim();
        n = i + 1;
    }
    match f[0] {
        "MSG" => {}
        "SEL" | "ID" | "AIR" | "STA" | "CLK" => return Ok(None),
        other => {
            return Err(LineError::new(
                "message type",
                format!("MSG, SEL, ID, AIR, STA or CLK, found \"{other}\""),
            ));
        }
    }
    // dump1090 writes all 22 fields; a few producers drop the trailing empty ones.
    if n < 10 {
        return Err(LineError::new(
            "line",
            format!("at least 10 of {FIELDS} fields for a MSG line, found {n}"),
        ));
    }
    let transmission: u8 = f[1]
        .parse()
        .ok()
        .filter(|t| (1..=8).contains(t))
        .ok_or_else(|| LineError::new("transmission type", format!("1–8, found \"{}\"", f[1])))?;
    let icao24 = u32::from_str_radix(f[4], 16)
        .ok()
        .filter(|_| f[4].len() == 6)
        .ok_or_else(|| LineError::new("hex ident", format!("6 hex digits, found \"{}\"", f[4])))?;
    // Generated date/time (7, 8); the logged one (9, 10) when it is missing.
    let time_ms = match (f[6], f[7]) {
        ("", _) | (_, "") => time_ms(f[8], f[9], utc_offset_min)?,
        (d, t) => time_ms(d, t, utc_offset_min)?,
    };
    let callsign = Some(f[10].trim())
        .filter(|c| !c.is_empty())
        .map(str::to_owned);
    let number = |i: usize, name: &'static str| -> Result<Option<f64>, LineError> {
        // readsb may suffix geometric values with H.
        let v = f[i].trim_end_matches('H');
        if v.is_empty() {
            return Ok(None);
        }
        v.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .map(Some)
            .ok_or_else(|| LineError::new(name, format!("a number, found \"{}\"", f[i])))
    };
    let lat = number(14, "latitude")?;
    let lon = number(15, "longitude")?;
    if lat.is_some() != lon.is_some() {
        return Err(LineError::new("latitude/longitude", "both or neither"));
    }
    if let (Some(la), Some(lo)) = (lat, lon)
        && !((-90.0..=90.0).contains(&la) && (-180.0..=180.0).contains(&lo))
    {
        return Err(LineError::new(
            "latitude/longitude",
            format!("a position on Earth, found {la}, {lo}"),
        ));
    }
    let on_ground = match f[21] {
        "" => (transmission == 2).then_some(true),
        "-1" | "1" => Some(true),
        "0" => Some(false),
        other => {
            return Err(LineError::new(
                "is on ground",
                format!("-1, 0 or empty, found \"{other}\""),
            ));
        }
    };
    Ok(Some(Observation {
        time_ms,
        icao24,
        callsign,
        icao_type: None,
        altitude_ft: number(11, "altitude")?,
        ground_speed_kt: number(12, "ground speed")?,
        track_deg: number(13, "track")?,
        lat,
        lon,
        vertical_rate_fpm: number(16, "vertical rate")?,
        on_ground,
    }))
}

/// `YYYY/MM/DD` + `HH:MM:SS.mmm` in the receiver's local time → UTC epoch milliseconds.
fn time_ms(date: &str, time: &str, utc_offset_min: i32) -> Result<i64, LineError> {
    let bad_date = || LineError::new("date", format!("YYYY/MM/DD, found \"{date}\""));
    let bad_time = || LineError::new("time", format!("HH:MM:SS.mmm, found \"{time}\""));
    let mut d = date.split('/');
    let (Some(y), Some(m), Some(dd), None) = (d.next(), d.next(), d.next(), d.next()) else {
        return Err(bad_date());
    };
    let (y, m, dd): (i64, u32, u32) = match (y.parse(), m.parse(), dd.parse()) {
        (Ok(y), Ok(m), Ok(dd)) if (1..=12).contains(&m) && (1..=31).contains(&dd) => (y, m, dd),
        _ => return Err(bad_date()),
    };
    let mut t = time.split(':');
    let (Some(h), Some(mi), Some(s), None) = (t.next(), t.next(), t.next(), t.next()) else {
        return Err(bad_time());
    };
    let (h, mi): (i64, i64) = match (h.parse(), mi.parse()) {
        (Ok(h), Ok(mi)) if (0..24).contains(&h) && (0..60).contains(&mi) => (h, mi),
        _ => return Err(bad_time()),
    };
    let seconds: f64 = s
        .parse()
        .ok()
        .filter(|s: &f64| (0.0..61.0).contains(s))
        .ok_or_else(bad_time)?;
    let millis = (seconds * 1000.0).round() as i64;
    rosa_core::utc::civil_ms((y, m, dd), (h as u32, mi as u32), millis, utc_offset_min)
        .ok_or_else(bad_date)
}

/// Formats an SBS `MSG` line (the inverse of [`parse`]), for captures and benchmarks.
pub fn format(o: &Observation, transmission: u8, utc_offset_min: i32) -> String {
    let (date, time) = match rosa_core::utc::civil_of(o.time_ms, utc_offset_min) {
        Some(t) => (
            t.strftime("%Y/%m/%d").to_string(),
            t.strftime("%H:%M:%S%.3f").to_string(),
        ),
        None => (String::new(), String::new()),
    };
    let num =
        |v: Option<f64>, decimals: usize| v.map(|x| format!("{x:.decimals$}")).unwrap_or_default();
    let ground = match o.on_ground {
        Some(true) => "-1",
        Some(false) => "0",
        None => "",
    };
    format!(
        "MSG,{transmission},1,1,{:06X},1,{date},{time},{date},{time},{},{},{},{},{},{},{},,,,,{ground}",
        o.icao24,
        o.callsign.as_deref().unwrap_or(""),
        num(o.altitude_ft, 0),
        num(o.ground_speed_kt, 0),
        num(o.track_deg, 0),
        num(o.lat, 5),
        num(o.lon, 5),
        num(o.vertical_rate_fpm, 0),
    )
}
