//! Conversions between rapier's math types and nalgebra (the only module that sees rapier's types).
