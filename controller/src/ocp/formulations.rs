//! The constant-speed (Ch. 5) and variable-speed (Ch. 6) obstacle-avoidance formulations.
