//! The report's sections as HTML, each from its part of [`super::model`]. So far the
//! port-change section; the rest are still laid out in [`super::page`].

pub mod changes;
