//! Logging categories as an enum, the per-instance switches of `fmi2SetDebugLogging`, and the
//! sink the messages go to.

use crate::status::{error, FmiResult, Status};

/// The log categories an FMU declares (their descriptions are the FMU's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogCategory {
    /// Events found during a communication step.
    Events,
    StatusWarning,
    StatusDiscard,
    StatusError,
    StatusFatal,
    /// Every call of the API.
    Calls,
    /// All of the above.
    All,
}

impl LogCategory {
    /// Every category, in the order of the modelDescription.
    pub const ALL: [LogCategory; 7] = [
        LogCategory::Events,
        LogCategory::StatusWarning,
        LogCategory::StatusDiscard,
        LogCategory::StatusError,
        LogCategory::StatusFatal,
        LogCategory::Calls,
        LogCategory::All,
    ];

    /// The name in the modelDescription and in `fmi2SetDebugLogging`.
    pub const fn name(self) -> &'static str {
        match self {
            LogCategory::Events => "logEvents",
            LogCategory::StatusWarning => "logStatusWarning",
            LogCategory::StatusDiscard => "logStatusDiscard",
            LogCategory::StatusError => "logStatusError",
            LogCategory::StatusFatal => "logStatusFatal",
            LogCategory::Calls => "logCalls",
            LogCategory::All => "logAll",
        }
    }

    pub fn from_name(name: &str) -> Option<LogCategory> {
        LogCategory::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The category of a message of a status, and whether it is reported whatever the switches
    /// (errors and fatal errors are).
    pub fn of_status(status: Status) -> (LogCategory, bool) {
        match status {
            Status::Warning => (LogCategory::StatusWarning, false),
            Status::Discard => (LogCategory::StatusDiscard, false),
            Status::Error => (LogCategory::StatusError, true),
            Status::Fatal => (LogCategory::StatusFatal, true),
            _ => (LogCategory::All, false),
        }
    }
}

/// Where log messages go (the master's logger, or a test's collector).
pub trait LogSink {
    fn log(&self, status: Status, category: &str, message: &str);
}

/// The switches of the categories (`loggingOn` of fmi2Instantiate, fmi2SetDebugLogging).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Categories([bool; 7]);

impl Categories {
    pub fn new(on: bool) -> Categories {
        Categories([on; 7])
    }

    /// Whether messages of a category are passed on (its own switch or logAll).
    pub fn enabled(&self, c: LogCategory) -> bool {
        self.0[c as usize] || self.0[LogCategory::All as usize]
    }

    /// fmi2SetDebugLogging: no names switch every category; `logAll` switches all. An unknown
    /// name is an error and changes nothing.
    pub fn set(&mut self, on: bool, names: &[&str]) -> FmiResult {
        if names.is_empty() {
            *self = Categories::new(on);
            return Ok(Status::Ok);
        }
        if let Some(n) = names.iter().find(|n| LogCategory::from_name(n).is_none()) {
            let all: Vec<&str> = LogCategory::ALL.iter().map(|c| c.name()).collect();
            return Err(error(format!(
                "unknown log category {n:?} (declared: {})",
                all.join(", ")
            )));
        }
        for c in names.iter().filter_map(|n| LogCategory::from_name(n)) {
            match c {
                LogCategory::All => *self = Categories::new(on),
                c => self.0[c as usize] = on,
            }
        }
        Ok(Status::Ok)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_round_trip() {
        for (i, a) in LogCategory::ALL.iter().enumerate() {
            assert_eq!(*a as usize, i);
            assert_eq!(LogCategory::from_name(a.name()), Some(*a));
            for b in &LogCategory::ALL[i + 1..] {
                assert_ne!(a.name(), b.name());
            }
        }
    }

    #[test]
    fn switches() {
        let mut c = Categories::new(false);
        assert!(!c.enabled(LogCategory::Calls));
        c.set(true, &["logCalls"]).unwrap();
        assert!(c.enabled(LogCategory::Calls));
        assert!(!c.enabled(LogCategory::Events));
        assert!(c.set(true, &["logNothing"]).is_err());
        c.set(true, &["logAll"]).unwrap();
        assert!(c.enabled(LogCategory::Events));
        c.set(false, &[]).unwrap();
        assert!(!c.enabled(LogCategory::StatusError));
        assert_eq!(
            LogCategory::of_status(Status::Error),
            (LogCategory::StatusError, true)
        );
    }
}
