//! The runway configuration the tracker plans with: set from the bus (from the time a change
//! names) or detected from the landings and take-offs it sees (see the module above).

use super::{TrackEvent, Tracker};
use rosa_bus::messages::{Header, RunwayConfigChange};
use rosa_core::airport::RunwayConfiguration;
use rosa_core::airport::surveillance::RunwayEndGeo;
use rosa_core::model::Operation;

impl Tracker {
    /// Tracks with configuration `index` from now on.
    pub(super) fn use_configuration(&mut self, index: usize) {
        let c = &self.configurations[index];
        let ends = |ids: &[String]| -> Vec<RunwayEndGeo> {
            ids.iter()
                .filter_map(|id| self.geo.end(id).cloned())
                .collect()
        };
        self.arrival_ends = ends(&c.arrival_runways);
        self.departure_ends = ends(&c.departure_runways);
        if index != self.active {
            self.stats.configuration_changes += 1;
        }
        self.active = index;
        self.stats.configuration = c.id.clone();
        self.evidence = (Vec::new(), 0);
    }

    /// A runway configuration change from the bus: used from its effective time on (by the
    /// feed's clock). An unknown configuration is an error (the horizon refuses it on record).
    pub fn schedule_configuration(&mut self, m: &RunwayConfigChange) -> Result<(), String> {
        let Some(index) = self
            .configurations
            .iter()
            .position(|c| c.id == m.configuration)
        else {
            return Err(format!(
                "unknown runway configuration \"{}\"",
                m.configuration
            ));
        };
        self.pending.retain(|(at, _)| *at < m.effective_ms);
        self.pending.push((m.effective_ms, index));
        self.apply_due_configurations();
        Ok(())
    }

    pub(super) fn apply_due_configurations(&mut self) {
        while let Some(&(at, index)) = self.pending.first() {
            if self.now_ms == i64::MIN || at > self.now_ms {
                break;
            }
            self.pending.remove(0);
            if index != self.active {
                self.use_configuration(index);
            }
        }
    }

    /// Weighs a landing or take-off on `end` as evidence of the flow in use; publishes and
    /// uses another configuration once the evidence is clear.
    pub(super) fn weigh_flow(
        &mut self,
        operation: Operation,
        end: &str,
        now: i64,
        events: &mut Vec<TrackEvent>,
    ) {
        if !self.config.flow_detection {
            return;
        }
        let fits = |c: &RunwayConfiguration| c.takes(operation, end);
        let (mut run, mut count) = std::mem::take(&mut self.evidence);
        if fits(&self.configurations[self.active]) {
            // Fits the flow in use: neutral for the configurations it fits too, else the
            // run is broken.
            run.retain(|&i| fits(&self.configurations[i]));
            self.evidence = if run.is_empty() {
                (run, 0)
            } else {
                (run, count)
            };
            return;
        }
        let fitting: Vec<usize> = (0..self.configurations.len())
            .filter(|&i| i != self.active && fits(&self.configurations[i]))
            .collect();
        if fitting.is_empty() {
            // No configuration takes it (a one-off, such as a landing on a departure
            // runway): it says nothing about the flow.
            self.evidence = (run, count);
            return;
        }
        run.retain(|i| fitting.contains(i));
        if run.is_empty() {
            (run, count) = (fitting, 0);
        }
        if run.is_empty() {
            return;
        }
        count += 1;
        if count < self.config.flow_change_operations {
            self.evidence = (run, count);
            return;
        }
        let (from, to) = (self.active, run[0]);
        let reason = format!(
            "detected: {count} landings and take-offs in a row on runways {} does not use for \
             them (the last a {} on {end})",
            self.configurations[from].id,
            match operation {
                Operation::Arrival => "landing",
                Operation::Departure => "take-off",
            }
        );
        tracing::info!(from = %self.configurations[from].id, to = %self.configurations[to].id, "{reason}");
        events.push(TrackEvent::Configuration(RunwayConfigChange {
            header: Header::at(now),
            configuration: self.configurations[to].id.clone(),
            effective_ms: now,
            reason,
            source: self.source.clone(),
        }));
        self.stats.configurations_detected += 1;
        self.pending.retain(|(at, _)| *at <= now);
        self.use_configuration(to);
    }
}
