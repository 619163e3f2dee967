//! The replay memory D of Algorithm 1: a preallocated ring buffer of transitions
//! (s, a, r, s', terminal, truncated, and the actions allowed in s'), sampled uniformly.

use std::io::{Read, Write};

use rand::RngExt;
use uav_core::rng::WorldRng;

/// One minibatch, laid out for the learner: row-major `[batch, obs]` states.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Batch {
    /// Observations s, `[batch × obs]`.
    pub states: Vec<f32>,
    /// Actions a.
    pub actions: Vec<u32>,
    /// Rewards r.
    pub rewards: Vec<f32>,
    /// Next observations s', `[batch × obs]`.
    pub next_states: Vec<f32>,
    /// 1 where s' is terminal (arrival): no bootstrap.
    pub terminal: Vec<f32>,
    /// 1 where the episode was cut at s' by the deadline only.
    pub truncated: Vec<f32>,
    /// The discount of the bootstrap from s': γ^n for an n-step transition.
    pub discount: Vec<f32>,
    /// 1 where the transition is a demonstration (its action is the demonstrator's).
    pub expert: Vec<f32>,
    /// The actions the target may bootstrap over in s' (bit i: action i; all bits unless
    /// training behind the shield).
    pub next_masks: Vec<u64>,
}

impl Batch {
    /// Number of transitions.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// No transitions.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// Empties the batch, keeping its memory.
    pub fn clear(&mut self) {
        self.states.clear();
        self.actions.clear();
        self.rewards.clear();
        self.next_states.clear();
        self.terminal.clear();
        self.truncated.clear();
        self.discount.clear();
        self.expert.clear();
        self.next_masks.clear();
    }
}

/// A ring buffer of at most `capacity` transitions of `obs`-float observations.
#[derive(Clone, Debug, PartialEq)]
pub struct Replay {
    obs: usize,
    capacity: usize,
    len: usize,
    next: usize,
    states: Vec<f32>,
    next_states: Vec<f32>,
    actions: Vec<u32>,
    rewards: Vec<f32>,
    terminal: Vec<u8>,
    truncated: Vec<u8>,
    discount: Vec<f32>,
    next_masks: Vec<u64>,
}

impl Replay {
    /// An empty buffer; memory for all `capacity` transitions is reserved up front.
    pub fn new(capacity: usize, obs: usize) -> Self {
        assert!(capacity > 0 && obs > 0);
        Self {
            obs,
            capacity,
            len: 0,
            next: 0,
            states: vec![0.0; capacity * obs],
            next_states: vec![0.0; capacity * obs],
            actions: vec![0; capacity],
            rewards: vec![0.0; capacity],
            terminal: vec![0; capacity],
            truncated: vec![0; capacity],
            discount: vec![0.0; capacity],
            next_masks: vec![0; capacity],
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Nothing stored yet.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Stores a transition whose bootstrap from `s_next`, over the actions of `next_mask`, is
    /// discounted by `discount` (γ^n), overwriting the oldest when full.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        s: &[f32],
        a: usize,
        r: f32,
        s_next: &[f32],
        terminal: bool,
        truncated: bool,
        discount: f32,
        next_mask: u64,
    ) {
        debug_assert_eq!(s.len(), self.obs);
        let i = self.next;
        self.states[i * self.obs..(i + 1) * self.obs].copy_from_slice(s);
        self.next_states[i * self.obs..(i + 1) * self.obs].copy_from_slice(s_next);
        self.actions[i] = a as u32;
        self.rewards[i] = r;
        self.terminal[i] = terminal as u8;
        self.truncated[i] = truncated as u8;
        self.discount[i] = discount;
        self.next_masks[i] = next_mask;
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Samples `n` transitions uniformly (with replacement) into `batch`.
    pub fn sample(&self, n: usize, rng: &mut WorldRng, batch: &mut Batch) {
        batch.clear();
        self.sample_append(n, rng, batch, false);
    }

    /// Samples `n` more transitions uniformly (with replacement) onto the end of `batch`,
    /// marked as demonstrations when `expert`.
    pub fn sample_append(&self, n: usize, rng: &mut WorldRng, batch: &mut Batch, expert: bool) {
        assert!(n == 0 || self.len > 0, "sampling an empty replay memory");
        let o = self.obs;
        for _ in 0..n {
            let i = rng.random_range(0..self.len);
            batch
                .states
                .extend_from_slice(&self.states[i * o..(i + 1) * o]);
            batch
                .next_states
                .extend_from_slice(&self.next_states[i * o..(i + 1) * o]);
            batch.actions.push(self.actions[i]);
            batch.rewards.push(self.rewards[i]);
            batch.terminal.push(self.terminal[i] as f32);
            batch.truncated.push(self.truncated[i] as f32);
            batch.discount.push(self.discount[i]);
            batch.expert.push(expert as u8 as f32);
            batch.next_masks.push(self.next_masks[i]);
        }
    }

    /// Writes the buffer (only the filled part) in a little-endian binary form.
    pub fn write_to(&self, w: &mut impl Write) -> std::io::Result<()> {
        for x in [self.obs, self.capacity, self.len, self.next] {
            w.write_all(&(x as u64).to_le_bytes())?;
        }
        let n = self.len;
        let o = self.obs;
        write_f32s(w, &self.states[..n * o])?;
        write_f32s(w, &self.next_states[..n * o])?;
        for a in &self.actions[..n] {
            w.write_all(&a.to_le_bytes())?;
        }
        write_f32s(w, &self.rewards[..n])?;
        w.write_all(&self.terminal[..n])?;
        w.write_all(&self.truncated[..n])?;
        write_f32s(w, &self.discount[..n])?;
        for m in &self.next_masks[..n] {
            w.write_all(&m.to_le_bytes())?;
        }
        Ok(())
    }

    /// Reads a buffer written by [`Replay::write_to`].
    pub fn read_from(r: &mut impl Read) -> std::io::Result<Self> {
        let mut u = [0u64; 4];
        for x in &mut u {
            let mut b = [0u8; 8];
            r.read_exact(&mut b)?;
            *x = u64::from_le_bytes(b);
        }
        let [obs, capacity, len, next] = u.map(|x| x as usize);
        let bad = |m: &str| std::io::Error::new(std::io::ErrorKind::InvalidData, m.to_string());
        if obs == 0
            || capacity == 0
            || len > capacity
            || next >= capacity
            || obs > 4096
            || capacity > 1 << 28
        {
            return Err(bad("replay header is corrupt"));
        }
        let mut replay = Replay::new(capacity, obs);
        replay.len = len;
        replay.next = next;
        read_f32s(r, &mut replay.states[..len * obs])?;
        read_f32s(r, &mut replay.next_states[..len * obs])?;
        for a in &mut replay.actions[..len] {
            let mut b = [0u8; 4];
            r.read_exact(&mut b)?;
            *a = u32::from_le_bytes(b);
        }
        read_f32s(r, &mut replay.rewards[..len])?;
        r.read_exact(&mut replay.terminal[..len])?;
        r.read_exact(&mut replay.truncated[..len])?;
        read_f32s(r, &mut replay.discount[..len])?;
        for m in &mut replay.next_masks[..len] {
            let mut b = [0u8; 8];
            r.read_exact(&mut b)?;
            *m = u64::from_le_bytes(b);
        }
        Ok(replay)
    }
}

fn write_f32s(w: &mut impl Write, v: &[f32]) -> std::io::Result<()> {
    let mut buf = Vec::with_capacity(v.len() * 4);
    for x in v {
        buf.extend_from_slice(&x.to_le_bytes());
    }
    w.write_all(&buf)
}

fn read_f32s(r: &mut impl Read, out: &mut [f32]) -> std::io::Result<()> {
    let mut buf = vec![0u8; out.len() * 4];
    r.read_exact(&mut buf)?;
    for (x, c) in out.iter_mut().zip(buf.chunks_exact(4)) {
        *x = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use uav_core::rng::SeedableRng;

    #[test]
    fn ring_buffer_overwrites_the_oldest() {
        let mut r = Replay::new(3, 2);
        for k in 0..5 {
            let s = [k as f32, 0.0];
            r.push(&s, k, k as f32, &s, k == 4, false, 0.99, u64::MAX);
        }
        assert_eq!(r.len(), 3);
        let mut rewards: Vec<f32> = r.rewards.clone();
        rewards.sort_by(f32::total_cmp);
        assert_eq!(rewards, vec![2.0, 3.0, 4.0]);
    }

    #[test]
    fn samples_are_whole_transitions() {
        let mut r = Replay::new(100, 3);
        for k in 0..50 {
            let s = [k as f32, k as f32 + 0.5, -(k as f32)];
            let s2 = [k as f32 + 1.0, 0.0, 0.0];
            r.push(
                &s,
                k % 7,
                k as f32 * 10.0,
                &s2,
                k % 5 == 0,
                k % 3 == 0,
                k as f32,
                1 << (k % 11),
            );
        }
        let mut b = Batch::default();
        r.sample(64, &mut WorldRng::seed_from_u64(1), &mut b);
        assert_eq!(b.len(), 64);
        for i in 0..64 {
            let k = b.states[i * 3] as usize;
            assert_eq!(b.states[i * 3 + 1], k as f32 + 0.5);
            assert_eq!(b.next_states[i * 3], k as f32 + 1.0);
            assert_eq!(b.actions[i] as usize, k % 7);
            assert_eq!(b.rewards[i], k as f32 * 10.0);
            assert_eq!(b.terminal[i], k.is_multiple_of(5) as u8 as f32);
            assert_eq!(b.truncated[i], k.is_multiple_of(3) as u8 as f32);
            assert_eq!(b.discount[i], k as f32);
            assert_eq!(b.next_masks[i], 1 << (k % 11));
        }
    }

    #[test]
    fn round_trips_through_bytes() {
        let mut r = Replay::new(10, 2);
        for k in 0..13 {
            r.push(
                &[k as f32, 1.0],
                k % 3,
                0.5,
                &[2.0, k as f32],
                false,
                k % 2 == 0,
                0.9,
                (k as u64) << 30,
            );
        }
        let mut bytes = Vec::new();
        r.write_to(&mut bytes).unwrap();
        let back = Replay::read_from(&mut bytes.as_slice()).unwrap();
        assert_eq!(back, r);
        assert!(Replay::read_from(&mut &bytes[..20]).is_err());
    }
}
