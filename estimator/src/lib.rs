//! quadest-estimator
