//! The walker's event log: a ring buffer allocated once at configuration,
//! written from the real-time path without allocating.

/// What happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EventKind {
    /// `activate` was called; the ramp to the start posture begins.
    Activated {
        /// Ramp duration (s).
        ramp: f64,
    },
    /// The ramp ended; the program runs.
    Running,
    /// `deactivate` was called; the walker holds and stops.
    Deactivated,
    /// A joint sample was NaN or infinite.
    NonFinite {
        /// Program joint index.
        joint: usize,
    },
    /// A joint's encoder stamp stopped advancing.
    Stale {
        /// Program joint index.
        joint: usize,
        /// Age of the sample (s).
        age: f64,
    },
    /// A joint position changed by more than the bound in one tick.
    EncoderJump {
        /// Program joint index.
        joint: usize,
        /// Change (rad).
        jump: f64,
    },
    /// The tick came late (or the clock went backwards).
    LateTick {
        /// Time since the previous tick (s).
        dt: f64,
    },
    /// The tracking error exceeded the bound.
    TrackingError {
        /// Program joint index.
        joint: usize,
        /// Setpoint minus measurement (rad).
        error: f64,
    },
    /// A motor current stayed at its limit.
    CurrentSaturation {
        /// Program joint index.
        joint: usize,
        /// Current (A).
        current: f64,
    },
    /// A Jacobi task's `J J^T` was singular; the task was skipped this tick.
    JacobiSingular {
        /// Task index.
        task: usize,
    },
    /// The walker entered safe hold.
    SafeHold,
}

impl EventKind {
    /// Whether this event is a fault that triggers safe hold.
    pub fn is_fault(&self) -> bool {
        matches!(
            self,
            Self::NonFinite { .. }
                | Self::Stale { .. }
                | Self::EncoderJump { .. }
                | Self::LateTick { .. }
                | Self::TrackingError { .. }
                | Self::CurrentSaturation { .. }
        )
    }
}

/// An event with its time (s, the walker's clock).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// Time (s).
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
}

/// Fixed-capacity ring buffer of events; the oldest are overwritten.
#[derive(Clone, Debug)]
pub struct EventLog {
    buf: Vec<Event>,
    head: usize,
    len: usize,
    total: u64,
}

impl EventLog {
    /// A log holding the last `capacity` (at least 1) events.
    pub fn with_capacity(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            buf: vec![
                Event {
                    t: 0.0,
                    kind: EventKind::SafeHold,
                };
                capacity
            ],
            head: 0,
            len: 0,
            total: 0,
        }
    }

    /// Appends an event. Allocation-free.
    pub fn push(&mut self, t: f64, kind: EventKind) {
        let cap = self.buf.len();
        self.buf[(self.head + self.len) % cap] = Event { t, kind };
        if self.len < cap {
            self.len += 1;
        } else {
            self.head = (self.head + 1) % cap;
        }
        self.total += 1;
    }

    /// Events held, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &Event> {
        let cap = self.buf.len();
        (0..self.len).map(move |i| &self.buf[(self.head + i) % cap])
    }

    /// Number of events held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no event is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of events ever pushed (held or overwritten).
    pub fn total(&self) -> u64 {
        self.total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_keeps_the_newest() {
        let mut log = EventLog::with_capacity(3);
        for i in 0..5 {
            log.push(f64::from(i), EventKind::Running);
        }
        let ts: Vec<f64> = log.iter().map(|e| e.t).collect();
        assert_eq!(ts, vec![2.0, 3.0, 4.0]);
        assert_eq!(log.total(), 5);
        assert_eq!(log.len(), 3);
    }
}
