//! A portable digest of an episode (FNV-1a over the bit patterns of every state and reward),
//! so that golden tests can check bit-identical behaviour across targets and versions.

use crate::policy::Policy;
use crate::world::World;

/// FNV-1a, 64-bit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Digest(u64);

impl Default for Digest {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    /// Mixes in bytes.
    pub fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// Mixes in a u64 (little-endian).
    pub fn u64(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }
    /// Mixes in an f64's bit pattern.
    pub fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    /// Mixes in the observable state of a world.
    pub fn world(&mut self, w: &World) {
        let u = w.uav();
        for x in [
            u.position.x,
            u.position.y,
            u.heading,
            u.velocity.x,
            u.velocity.y,
            w.time_s(),
            w.collected(),
        ] {
            self.f64(x);
        }
        for n in w.nodes() {
            self.f64(n.remaining);
        }
        for o in w.others() {
            for x in [
                o.position.x,
                o.position.y,
                o.velocity.x,
                o.velocity.y,
                o.destination.x,
                o.destination.y,
            ] {
                self.f64(x);
            }
        }
    }
    /// Mixes in the observable state of a world flying a team: every member's UAV, flags and
    /// data, then [`Digest::world`].
    pub fn team(&mut self, w: &World) {
        for m in w.team() {
            let u = &m.uav;
            for x in [
                u.position.x,
                u.position.y,
                u.heading,
                u.velocity.x,
                u.velocity.y,
                m.collected,
            ] {
                self.f64(x);
            }
            self.u64(status_bits(&m.status));
        }
        self.world(w);
    }
    /// The digest value.
    pub fn value(&self) -> u64 {
        self.0
    }
    /// The digest as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// Runs `policy` to the end of the episode, hashing the state and reward after every step.
pub fn episode_digest(world: &mut World, policy: &mut dyn Policy) -> Digest {
    let mut d = Digest::default();
    policy.reset(world);
    d.world(world);
    while !world.is_done() {
        let a = policy.act(world);
        let out = world.step(a);
        d.u64(a as u64);
        d.f64(out.reward);
        d.f64(out.min_clearance);
        d.world(world);
    }
    // One UAV never collides with a team mate: the bits are the ones recorded before teams.
    d.u64(status_bits(world.status()));
    d
}

/// [`episode_digest`] for a team: one policy per member, each deciding from its member's view
/// as [`crate::trajectory::run_team_with`] flies them, every member's state and rewards hashed.
pub fn team_episode_digest<P: Policy>(world: &mut World, policies: &mut [P]) -> Digest {
    let mut d = Digest::default();
    d.team(world);
    crate::trajectory::run_team_with(world, policies, |w| {
        for out in w.last_team_step() {
            d.u64(out.action.map_or(u64::MAX, |a| a as u64));
            d.f64(out.reward);
            d.f64(out.min_clearance);
        }
        d.team(w);
    });
    d.u64(status_bits(world.status()));
    d
}

/// A status's flags as bits (arrived, other-UAV and team-mate collision, zone, timeout).
fn status_bits(st: &crate::world::Status) -> u64 {
    st.arrived as u64
        | (st.collided_uav as u64) << 1
        | (st.collided_zone as u64) << 2
        | (st.timed_out as u64) << 3
        | (st.collided_mate as u64) << 4
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_reference_values() {
        let mut d = Digest::default();
        assert_eq!(d.value(), 0xcbf29ce484222325);
        d.bytes(b"a");
        assert_eq!(d.value(), 0xaf63dc4c8601ec8c);
        let mut d = Digest::default();
        d.bytes(b"foobar");
        assert_eq!(d.value(), 0x85944171f73967e8);
    }
}
