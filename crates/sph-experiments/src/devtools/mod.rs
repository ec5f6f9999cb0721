//! Developer tooling: the page checker behind `sphx check-pages`, which reads what
//! [`crate::output`] writes and builds none of it.

pub mod check_pages;
