//! deckvib worker: runs analyses. `analyze` runs one offline (this module); the queue loop
//! claims jobs from the database and calls the same [`analysis::run`].

pub mod analyze;
