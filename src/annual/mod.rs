//! Annual climate-based daylight: sky matrices from weather (gendaymtx-compatible), daylight
//! coefficients with a direct-sun term, the blocked matrix product, and climate-based metrics
//! (DA, sDA, ASE, UDI, cDA, annual glare from DGPs).

pub mod coefficients;
pub mod matrix;
pub mod metrics;
pub mod pipeline;
pub mod product;
pub mod skymtx;
