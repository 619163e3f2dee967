//! The paper's reported numbers (section IV), for side-by-side tables. Rates in percent.

/// Table II: by number of nodes N = 5..10 (D3QN, S1, J in [2,10], D in [1,3]).
pub mod by_nodes {
    /// N.
    pub const N: [u32; 6] = [5, 6, 7, 8, 9, 10];
    /// SR, T_t = 100 s.
    pub const SR_100: [f64; 6] = [95.5, 94.4, 93.8, 92.9, 92.5, 91.5];
    /// DR.
    pub const DR: [f64; 6] = [99.9, 99.8, 99.8, 99.8, 99.8, 99.8];
    /// DSR (as printed in the paper, including its N = 8 value).
    pub const DSR: [f64; 6] = [95.4, 94.21, 93.61, 95.45, 92.71, 91.31];
    /// CR.
    pub const CR: [f64; 6] = [3.3, 3.4, 3.9, 3.9, 3.9, 3.7];
    /// SR, T_t = 200 s.
    pub const SR_200: [f64; 6] = [96.7, 96.2, 95.8, 95.8, 95.8, 95.9];
}

/// Table III: by data per node D^L_0 = 1, 2, 3.
pub mod by_data {
    /// D.
    pub const D: [f64; 3] = [1.0, 2.0, 3.0];
    /// SR.
    pub const SR: [f64; 3] = [94.9, 93.7, 92.8];
    /// DR.
    pub const DR: [f64; 3] = [99.8, 99.8, 99.7];
    /// DSR.
    pub const DSR: [f64; 3] = [94.71, 93.51, 92.52];
    /// CR.
    pub const CR: [f64; 3] = [2.8, 3.7, 3.9];
}

/// Table IV: by number of other UAVs J = 2..12, settings S1, S2, S3.
pub mod by_others {
    /// J.
    pub const J: [u32; 6] = [2, 4, 6, 8, 10, 12];
    /// CR per setting.
    pub const CR: [[f64; 6]; 3] = [
        [1.0, 2.4, 3.5, 5.0, 6.3, 7.9],
        [0.4, 0.8, 1.7, 1.9, 2.5, 3.2],
        [0.1, 0.2, 0.2, 0.3, 0.4, 0.4],
    ];
    /// SR per setting.
    pub const SR: [[f64; 6]; 3] = [
        [96.0, 94.6, 93.9, 92.2, 91.5, 90.7],
        [94.4, 94.0, 92.7, 93.2, 92.6, 91.8],
        [99.0, 98.8, 98.8, 98.8, 98.4, 98.2],
    ];
    /// DR per setting.
    pub const DR: [[f64; 6]; 3] = [
        [99.8, 99.8, 99.8, 99.8, 99.8, 99.9],
        [99.8, 99.8, 99.8, 99.8, 99.8, 99.8],
        [99.7, 99.7, 99.7, 99.7, 99.8, 99.7],
    ];
}

/// Table V: noisy observations at J = 20, S3 (CR).
pub mod noise {
    /// u.
    pub const U: [f64; 3] = [1.0, 3.0, 5.0];
    /// Noise on positions.
    pub const POSITION: [f64; 3] = [0.8, 1.1, 1.3];
    /// Noise on velocities.
    pub const VELOCITY: [f64; 3] = [0.6, 0.8, 1.0];
    /// Noise on both.
    pub const BOTH: [f64; 3] = [0.8, 1.2, 1.6];
    /// No noise.
    pub const CLEAN: f64 = 0.6;
}

/// Table VI: algorithms at S1.
pub mod algorithms {
    /// Names in the paper's order.
    pub const NAMES: [&str; 4] = ["D3QN", "Dueling DQN", "DDQN", "DQN"];
    /// SR.
    pub const SR: [f64; 4] = [94.1, 93.5, 92.5, 90.8];
    /// DR.
    pub const DR: [f64; 4] = [99.8, 99.7, 99.8, 99.0];
    /// DSR.
    pub const DSR: [f64; 4] = [93.91, 93.22, 92.31, 89.89];
    /// CR.
    pub const CR: [f64; 4] = [3.5, 4.0, 4.3, 4.2];
}

/// Baselines (IV-F).
pub mod baselines {
    /// Mission time with no other UAVs: nodes-as-waypoints, D3QN (s).
    pub const MISSION_TIME_J0: (f64, f64) = (112.54, 70.95);
    /// CR with 20 other UAVs: nodes-as-waypoints, no collision avoidance, D3QN (%).
    pub const CR_J20: (f64, f64, f64) = (26.4, 29.1, 0.6);
}
