//! Logging categories as an enum, the per-instance switches of `fmi2SetDebugLogging`, and the
//! sink the messages go to.

use crate::status::{error, FmiResult, Status};
use std::fmt::{Debug, Write};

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

/// The logCalls message of one call: `fmi2GetReal(nvr=2, vr=[1, 2], value=[0.5, 3000.0]) ->
/// fmi2OK`. Written after the call (so getters show what they returned), and only when the
/// category is on: a call with logCalls off formats and allocates nothing.
pub struct CallLog {
    text: String,
    args: usize,
    succeeded: bool,
}

impl CallLog {
    /// The message of the function `name`; `succeeded`: its outputs were written.
    pub fn new(name: &str, succeeded: bool) -> CallLog {
        CallLog {
            text: format!("{name}("),
            args: 0,
            succeeded,
        }
    }

    /// Whether the call wrote its outputs (only then are they read and shown).
    pub fn succeeded(&self) -> bool {
        self.succeeded
    }

    fn sep(&mut self, name: &str) {
        if self.args > 0 {
            self.text.push_str(", ");
        }
        self.args += 1;
        self.text.push_str(name);
        self.text.push('=');
    }

    /// `name=value` (numbers in Rust's shortest round-trip form).
    pub fn arg(&mut self, name: &str, value: impl Debug) -> &mut CallLog {
        self.sep(name);
        let _ = write!(self.text, "{value:?}");
        self
    }

    /// `name=[v1, v2]`, or `name=NULL` for an array the master passed as a null pointer.
    pub fn values<T: Debug, E>(&mut self, name: &str, values: Result<&[T], E>) -> &mut CallLog {
        self.sep(name);
        match values {
            Ok(v) => {
                let _ = write!(self.text, "{v:?}");
            }
            Err(_) => self.text.push_str("NULL"),
        }
        self
    }

    /// An output array: its values when the call succeeded (`values` is only then evaluated),
    /// else `-` (not written).
    pub fn outputs<'a, T: Debug + 'a, E>(
        &mut self,
        name: &str,
        values: impl FnOnce() -> Result<&'a [T], E>,
    ) -> &mut CallLog {
        if self.succeeded {
            return self.values(name, values());
        }
        self.unwritten(name)
    }

    /// `name=-`: an output the failed call did not write.
    pub fn unwritten(&mut self, name: &str) -> &mut CallLog {
        self.sep(name);
        self.text.push('-');
        self
    }

    fn push_string(&mut self, s: Option<&str>) {
        match s {
            Some(s) => {
                let _ = write!(self.text, "{s:?}");
            }
            None => self.text.push_str("NULL"),
        }
    }

    /// `name="text"`, or `name=NULL`.
    pub fn string(&mut self, name: &str, value: Option<&str>) -> &mut CallLog {
        self.sep(name);
        self.push_string(value);
        self
    }

    /// `name=["a", NULL]`: strings, `NULL` for a null or non-UTF-8 one.
    pub fn strings<E>(&mut self, name: &str, values: Result<&[Option<&str>], E>) -> &mut CallLog {
        self.sep(name);
        let Ok(v) = values else {
            self.text.push_str("NULL");
            return self;
        };
        self.text.push('[');
        for (k, s) in v.iter().enumerate() {
            if k > 0 {
                self.text.push_str(", ");
            }
            self.push_string(*s);
        }
        self.text.push(']');
        self
    }

    /// The message, ending with the status the call returns.
    pub fn finish(mut self, status: Status) -> String {
        let _ = write!(self.text, ") -> {}", status.name());
        self.text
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
    fn call_messages_show_arguments_and_status() {
        let mut l = CallLog::new("fmi2GetReal", true);
        l.arg("nvr", 2usize)
            .values::<_, ()>("vr", Ok(&[1u32, 2][..]))
            .outputs::<_, ()>("value", || Ok(&[0.5, 1e-7][..]));
        assert_eq!(
            l.finish(Status::Ok),
            "fmi2GetReal(nvr=2, vr=[1, 2], value=[0.5, 1e-7]) -> fmi2OK"
        );
        let mut l = CallLog::new("fmi2GetReal", false);
        l.values::<u32, _>("vr", Err(error("null")))
            .outputs::<f64, ()>("value", || panic!("not read after a failure"));
        assert_eq!(
            l.finish(Status::Error),
            "fmi2GetReal(vr=NULL, value=-) -> fmi2Error"
        );
        let mut l = CallLog::new("fmi2SetString", true);
        l.strings::<()>("value", Ok(&[Some("a\"b"), None][..]))
            .string("file", None);
        assert_eq!(
            l.finish(Status::Ok),
            r#"fmi2SetString(value=["a\"b", NULL], file=NULL) -> fmi2OK"#
        );
        assert_eq!(
            CallLog::new("fmi2Reset", true).finish(Status::Ok),
            "fmi2Reset() -> fmi2OK"
        );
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
