//! The FMU states an instance has handed out (fmi2GetFMUstate, fmi2DeSerializeFMUstate): owned
//! here, addressed by the opaque pointer value the master holds. A pointer is only ever compared
//! with the addresses of live states, never dereferenced, so no `unsafe` is needed and a stale
//! or foreign pointer is refused instead of being trusted.

use crate::status::{error, FmiError};

#[derive(Debug)]
pub struct StateRegistry<T> {
    states: Vec<Box<T>>,
}

impl<T> Default for StateRegistry<T> {
    fn default() -> Self {
        StateRegistry { states: Vec::new() }
    }
}

impl<T> StateRegistry<T> {
    /// Keep a new state; returns its handle (the address of the boxed state, stable until it is
    /// removed).
    pub fn insert(&mut self, state: T) -> usize {
        let b = Box::new(state);
        let handle = &*b as *const T as usize;
        self.states.push(b);
        handle
    }

    fn position(&self, handle: usize) -> Result<usize, FmiError> {
        self.states
            .iter()
            .position(|b| &**b as *const T as usize == handle)
            .ok_or_else(|| {
                error(format!(
                    "FMU state {handle:#x} was not created by this instance or was already freed"
                ))
            })
    }

    pub fn get(&self, handle: usize) -> Result<&T, FmiError> {
        let k = self.position(handle)?;
        Ok(&self.states[k])
    }

    pub fn get_mut(&mut self, handle: usize) -> Result<&mut T, FmiError> {
        let k = self.position(handle)?;
        Ok(&mut self.states[k])
    }

    /// Free a state.
    pub fn remove(&mut self, handle: usize) -> Result<(), FmiError> {
        let k = self.position(handle)?;
        self.states.swap_remove(k);
        Ok(())
    }

    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_address_live_states_only() {
        let mut r = StateRegistry::default();
        let a = r.insert(1.0f64);
        let b = r.insert(2.0f64);
        assert_ne!(a, b);
        assert_eq!(*r.get(a).unwrap(), 1.0);
        *r.get_mut(b).unwrap() = 3.0;
        assert_eq!(*r.get(b).unwrap(), 3.0);
        r.remove(a).unwrap();
        assert!(r.get(a).is_err());
        assert!(r.remove(a).is_err());
        assert!(r.get(12345).is_err());
        assert_eq!(r.len(), 1);
    }
}
