//! MPC
