//! What readers see: HTML pages, SVG plots and ParaView files, from records and analyses. No
//! function here runs a case.

pub mod drift_page;
pub mod page;
pub mod pareto_page;
pub mod plot;
pub mod reproduce;
pub mod scene_page;
pub mod search;
pub mod summary_page;
pub mod vtk;
