//! The printable report: drawings, the whole page per kind, the sections.

mod drawing;
mod html;
mod sections;
