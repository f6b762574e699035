//! `fmi2Status` and the error type of the safe API.

/// fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

impl Status {
    /// The C name (`fmi2OK`, ...), for messages.
    pub const fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }

    /// The status of a C code; unknown codes are `Fatal`.
    pub fn from_code(c: i32) -> Status {
        match c {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            5 => Status::Pending,
            _ => Status::Fatal,
        }
    }
}

/// A failed call: the status to return and the message for the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct FmiError {
    pub status: Status,
    pub message: String,
}

pub type FmiResult<T = Status> = Result<T, FmiError>;

/// An `fmi2Error` with a message.
pub fn error(message: impl Into<String>) -> FmiError {
    FmiError {
        status: Status::Error,
        message: message.into(),
    }
}

/// An `fmi2Discard` with a message.
pub fn discard(message: impl Into<String>) -> FmiError {
    FmiError {
        status: Status::Discard,
        message: message.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip() {
        for s in [
            Status::Ok,
            Status::Warning,
            Status::Discard,
            Status::Error,
            Status::Fatal,
            Status::Pending,
        ] {
            assert_eq!(Status::from_code(s as i32), s);
        }
        assert_eq!(Status::from_code(17), Status::Fatal);
        assert_eq!(error("x").status, Status::Error);
        assert_eq!(discard("x").status, Status::Discard);
    }
}
