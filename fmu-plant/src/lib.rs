//! Vehicle plant FMUs: quarter car, half car, motorcycle, full car, tractor–semitrailer
//! half truck and seat with seated body (see `README.md` for equations and sources).
//!
//! Layers: [`mech`] (generic linear multibody mechanics + RK4), [`plant`] (corners,
//! measuring points, port-contract outputs, metrics), [`vehicles`] (parameters and how each
//! vehicle becomes a mechanism), `fmu` (variable tables and the FMI glue), [`metrics`]
//! (online ISO 2631 Wk RMS, tyre-force RMS/max, fourth-power road damage).

// Matrix and vector code over fixed arrays reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod composed;
pub mod fmu;
pub mod mech;
pub mod metrics;
pub mod plant;
pub mod vehicles;

pub use fmu::{FullCar, HalfCar, HalfTruck, Motorcycle, QuarterCar, Seat};

fmi_cs::export_fmus!(QuarterCar, HalfCar, Motorcycle, FullCar, HalfTruck, Seat);

#[cfg(test)]
mod tests;
