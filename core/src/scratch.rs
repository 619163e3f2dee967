//! [`Scratch`]: a `Vec` reused from call to call whose clone keeps its spare capacity.
//!
//! A derived `Clone` of a `Vec` allocates just its length, so a cloned world (a restart's copy,
//! the benchmark's copy of a world mid-episode, a decision workload's states) would grow every
//! buffer of its step again, one reallocation at a time, on its first step. A `Scratch` clones
//! its contents into an allocation of the original's capacity instead: the same contents, so
//! nothing a caller can observe changes, and no growth on the copy's first step.

use std::ops::{Deref, DerefMut};

/// A reusable buffer (see the module's documentation). Dereferences to its `Vec`.
#[derive(Debug, PartialEq)]
pub struct Scratch<T>(Vec<T>);

impl<T> Default for Scratch<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T> Scratch<T> {
    /// An empty buffer that does not allocate.
    pub const fn new() -> Self {
        Self(Vec::new())
    }
}

impl<T: Clone> Clone for Scratch<T> {
    fn clone(&self) -> Self {
        let mut v = Vec::with_capacity(self.0.capacity());
        v.extend_from_slice(&self.0);
        Self(v)
    }
}

impl<T> Deref for Scratch<T> {
    type Target = Vec<T>;
    fn deref(&self) -> &Vec<T> {
        &self.0
    }
}

impl<T> DerefMut for Scratch<T> {
    fn deref_mut(&mut self) -> &mut Vec<T> {
        &mut self.0
    }
}

impl<'a, T> IntoIterator for &'a Scratch<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl<'a, T> IntoIterator for &'a mut Scratch<T> {
    type Item = &'a mut T;
    type IntoIter = std::slice::IterMut<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter_mut()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clone_keeps_the_contents_and_the_capacity() {
        let mut s = Scratch::new();
        s.extend([1.0, 2.0, 3.0]);
        s.reserve(61);
        let cap = s.capacity();
        assert!(cap >= 64);
        let c = s.clone();
        assert_eq!(*c, vec![1.0, 2.0, 3.0]);
        assert_eq!(c.capacity(), cap);
        // A derived clone would not: the reason for the type.
        assert!(s.0.clone().capacity() < cap);
        // Emptied, it still keeps the capacity.
        s.clear();
        let c = s.clone();
        assert!(c.is_empty());
        assert_eq!(c.capacity(), cap);
    }
}
