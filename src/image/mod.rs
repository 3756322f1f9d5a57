//! Pictures and views: RADIANCE view options (`-vt? -vp -vd ...`, `VIEW=` header
//! lines, per-pixel rays and solid angles as evalglare uses them) and the RADIANCE
//! RGBE/XYZE picture format (header, resolution string, RLE scanlines).
//!
//! See the design reference §8.1 (per-pixel direction and solid angle), §10.2 (view
//! options) and §10.3 (RGBE format).

pub mod rgbe;
pub mod view;

pub use rgbe::{Format, Picture};
pub use view::{View, ViewFrame, ViewType, pixel_ray};
