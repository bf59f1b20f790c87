//! The validation suite of the analysis crate, one test binary (docs: VALIDATION.md lists
//! each case with its source, tolerance and figure): closed forms, invariants, independent
//! methods and the thesis' own numbers, one module per subject.

mod approval_check;
mod approval_edges;
mod frf_superposition;
mod kinds;
mod linear;
mod modal_damping;
mod nonlinear_continuation;
mod nonlinear_cross;
mod nonlinear_fidelity;
mod nonlinear_time_domain;
mod nsm;
mod plots;
mod response;
mod shanti_sagar;
mod support;
