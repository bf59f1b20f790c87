//! End-to-end tests of the service: each test spawns the real server on port 0 with its own
//! temp database and talks HTTP; queue tests run real `deckvib-worker` processes beside it.

mod access;
mod approval;
mod bad_inputs;
mod budgets;
mod contract;
mod excitation;
mod openapi;
mod queue;
mod references;
mod report_html;
mod report_wait;
mod resources;
mod scale;
mod spectra;
mod web;
