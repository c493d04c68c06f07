//! Key expressions of one airport's bus, and the message type each carries (the recorder
//! names the type in its schema records; replay knows which are inputs).

/// The topics under `rosa/<airport>/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Topic {
    FlightArrival,
    FlightUpdate,
    FlightCancel,
    Window,
    Recommended,
    Pareto,
    Errors,
    Clock,
    Feed,
    Movement,
    RunwayConfig,
    Disruption,
}

impl Topic {
    pub const ALL: [Topic; 12] = [
        Topic::FlightArrival,
        Topic::FlightUpdate,
        Topic::FlightCancel,
        Topic::Window,
        Topic::Recommended,
        Topic::Pareto,
        Topic::Errors,
        Topic::Clock,
        Topic::Feed,
        Topic::Movement,
        Topic::RunwayConfig,
        Topic::Disruption,
    ];

    /// The inputs a replay republishes by default.
    pub const INPUTS: [Topic; 5] = [
        Topic::FlightArrival,
        Topic::FlightUpdate,
        Topic::FlightCancel,
        Topic::RunwayConfig,
        Topic::Disruption,
    ];

    /// The key after `rosa/<airport>/`.
    pub fn suffix(self) -> &'static str {
        match self {
            Topic::FlightArrival => "flight-arrival",
            Topic::FlightUpdate => "flight-update",
            Topic::FlightCancel => "flight-cancel",
            Topic::Window => "horizon/window",
            Topic::Recommended => "schedule/recommended",
            Topic::Pareto => "schedule/pareto",
            Topic::Errors => "errors",
            Topic::Clock => "clock",
            Topic::Feed => "feed/raw",
            Topic::Movement => "feed/movements",
            Topic::RunwayConfig => "runway-config",
            Topic::Disruption => "disruptions",
        }
    }

    /// The Rust type of the messages on this topic.
    pub fn type_name(self) -> &'static str {
        match self {
            Topic::FlightArrival => "rosa::bus::messages::FlightAnnouncement",
            Topic::FlightUpdate => "rosa::bus::messages::FlightUpdate",
            Topic::FlightCancel => "rosa::bus::messages::FlightCancellation",
            Topic::Window => "rosa::bus::messages::PlanningWindow",
            Topic::Recommended => "rosa::bus::messages::RecommendedSchedule",
            Topic::Pareto => "rosa::bus::messages::ParetoSet",
            Topic::Errors => "rosa::bus::messages::Rejected",
            Topic::Clock => "rosa::bus::messages::ClockTick",
            Topic::Feed => "rosa::bus::messages::FeedBatch",
            Topic::Movement => "rosa::bus::messages::RunwayMovement",
            Topic::RunwayConfig => "rosa::bus::messages::RunwayConfigChange",
            Topic::Disruption => "rosa::bus::messages::Disruption",
        }
    }
}

/// Key expressions for one airport.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    prefix: String,
}

impl Keys {
    /// `airport` is lower-cased (`iad` → `rosa/iad/...`).
    pub fn new(airport: &str) -> Keys {
        Keys {
            prefix: format!("rosa/{}", airport.to_lowercase()),
        }
    }

    pub fn key(&self, topic: Topic) -> String {
        format!("{}/{}", self.prefix, topic.suffix())
    }

    /// A key under this airport's prefix that no bus topic uses (an export's derived
    /// channels, e.g. `tracks/a1b2c3`).
    pub fn under(&self, suffix: &str) -> String {
        format!("{}/{suffix}", self.prefix)
    }

    /// The liveliness token a node holds while it runs (`*` matches every node).
    pub fn node_token(&self, node: &str) -> String {
        format!("{}/node/{node}", self.prefix)
    }

    /// A study worker's queryable and liveliness token (`*` matches every worker).
    pub fn study_worker(&self, worker: &str) -> String {
        format!("{}/study/worker/{worker}", self.prefix)
    }

    /// Everything of this airport (what the recorder subscribes to).
    pub fn all(&self) -> String {
        format!("{}/**", self.prefix)
    }

    /// The topic of a full key of this airport, if it is one.
    pub fn topic_of(&self, key: &str) -> Option<Topic> {
        let suffix = key.strip_prefix(&self.prefix)?.strip_prefix('/')?;
        Topic::ALL.into_iter().find(|t| t.suffix() == suffix)
    }
}
