//! Everything the trainer writes for people to read: the paper's tables and the ones beyond it
//! (`tables/`), the training curves (`curves`), the trajectory figures (`trajectories`), the
//! paper's reported numbers (`paper`), one cell formatter (`cells`) and one SVG + PNG writer
//! (`chart`).

pub mod cells;
pub mod chart;
pub mod curves;
pub mod paper;
pub mod paper_figures;
pub mod tables;
pub mod trajectories;
