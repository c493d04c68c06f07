//! Prints the flight events the tracker makes of a capture: `cargo run --example
//! feed_events -- FILE [sbs|jsonl|readsb|opensky] [UTC offset minutes] [aircraft db]`.
use rosa_stream::adapters::{FeedFormat, Parsed, aircraft_db::AircraftDb, tracker::Tracker};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let format = match args.get(2).map(String::as_str) {
        Some("jsonl") => FeedFormat::Jsonl,
        Some("readsb") => FeedFormat::Readsb,
        Some("opensky") => FeedFormat::Opensky,
        _ => FeedFormat::Sbs,
    };
    let offset: i32 = args.get(3).map_or(Ok(0), |s| s.parse())?;
    let db = match args.get(4) {
        Some(p) => AircraftDb::load(std::path::Path::new(p))?,
        None => AircraftDb::default(),
    };
    let config = rosa_stream::config::RosaConfig::discover()?;
    let airport = config.airport(&config.traffic.airport, None)?;
    let mut tracker = Tracker::new(config.adapter_settings(), &airport, db, "example")
        .map_err(anyhow::Error::msg)?;
    let mut events = Vec::new();
    for (i, line) in std::fs::read_to_string(&args[1])?.lines().enumerate() {
        match format.parse(line, offset) {
            Ok(Parsed::Observation(o)) => tracker.observe(&o, &mut events),
            Ok(Parsed::Snapshot(s)) => {
                for o in &s.observations {
                    tracker.observe(o, &mut events);
                }
                for (k, e) in &s.refused {
                    println!("line {}, aircraft {k}: {e}", i + 1);
                }
            }
            Ok(Parsed::Nothing) => {}
            Err(e) => println!("line {}: {e}", i + 1),
        }
        for e in events.drain(..) {
            println!("{e:?}");
        }
    }
    println!("{:?}", tracker.stats());
    Ok(())
}
