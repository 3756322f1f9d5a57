//! Solstice's integration tests, one module per subject, built as one test binary.
//!
//! One binary instead of one per file: each test binary links the whole library with thin LTO,
//! which cost 70–100 s apiece, most of CI's build time. Run one subject with a filter:
//! `cargo test --release --test integration session::` (or any test name's part).

mod common;

mod analytic;
mod annual_dc;
mod annual_metrics;
mod annual_pipeline;
mod antimatter;
mod c_abi;
mod cache;
mod cal;
mod display;
mod fuzz_inputs;
mod generators;
mod glare;
mod gpu;
mod gpu_alternates;
mod gpu_antimatter;
mod gpu_display;
mod gpu_patterns;
mod header;
mod honeybee;
mod illum;
mod image_views;
mod input_errors;
mod json_output;
mod luminance;
mod materials;
mod mirror_shelf;
mod office;
mod radiance_interop;
mod radiance_rooms;
mod render;
mod session;
mod sky;
mod skymtx;
mod stability;
mod weather;
