//! quadest
