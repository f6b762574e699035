//! The exported FMI 2.0 Co-Simulation C API of the FMU: the generic shims of `fmi2-cs`
//! ([`fmi2_cs::export_fmi2!`]) emitted once for the gearbox [`Instance`]. The expansion is the
//! only `unsafe` code of the crate; the safety argument is in `fmi2_cs::ffi`.
#![allow(unsafe_code)]

use crate::instance::Instance;
pub use fmi2_cs::ffi::{
    Fmi2Boolean, Fmi2CallbackFunctions, Fmi2Component, Fmi2FmuState, Fmi2Logger, Fmi2Status,
};

fmi2_cs::export_fmi2!(Instance);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::{LogSink, Status};
    use crate::state::Call;
    use fmi2_cs::Slave;
    use std::sync::{Arc, Mutex};

    struct Sink(Arc<Mutex<Vec<(Status, String, String)>>>);
    impl LogSink for Sink {
        fn log(&self, status: Status, category: &str, message: &str) {
            self.0
                .lock()
                .unwrap()
                .push((status, category.into(), message.into()));
        }
    }

    #[test]
    fn a_panic_becomes_fatal_and_only_free_remains() {
        let log = Arc::new(Mutex::new(Vec::new()));
        let m = gearbox_nvh::model::Model::benchmark();
        let guid = crate::description::guid(&m, &crate::VariableTable::new(&m));
        let inst = Instance::instantiate("p", &guid, None, false, Box::new(Sink(log.clone())))
            .map_err(|e| e.1)
            .unwrap();
        let c = Box::into_raw(Box::new(inst)) as Fmi2Component;
        // SAFETY: `c` is a live instance made above and used by this thread only.
        unsafe {
            let s = fmi2_cs::ffi::with_instance::<Instance>(
                c,
                Call::EnterInitializationMode,
                |_| {},
                |_| panic!("boom"),
            );
            assert_eq!(s, Status::Fatal as Fmi2Status);
            assert_eq!(fmi2EnterInitializationMode(c), Status::Fatal as Fmi2Status);
            fmi2FreeInstance(c);
        }
        let log = log.lock().unwrap();
        assert!(log.iter().any(|(s, cat, msg)| *s == Status::Fatal
            && cat == "logStatusFatal"
            && msg.contains("fmi2EnterInitializationMode: internal error (panic): boom")));
    }
}
