//! stsc's integration tests, one test binary with a module per area (one
//! binary links the crate once; forty took most of a clean `cargo test`).
//! Snapshots live in `snapshots/` beside these files, named `suite__MODULE__NAME`.

mod common;

mod box_library_read;
mod chair_contact;
mod check_vs_simulation;
mod choregraphe_robustness;
mod choregraphe_writers;
mod cli_check;
mod cli_compile;
mod cli_conventions;
mod cli_plot;
mod cli_simulate;
mod controller_python;
mod convert;
mod corpus_choregraphe;
mod corpus_python;
mod feet_rolling;
mod fsr_positions;
mod inspect_corpus;
mod invalid_inputs;
mod json_schema;
mod layers;
mod nao_v6;
mod paper_plan;
mod plot;
mod properties;
mod python_box;
mod python_preflight;
mod python_qi;
mod python_roundtrip;
mod python_runtime;
mod python_snapshots;
mod readme;
mod roundtrip_formats;
mod seat_tolerance;
mod simulate;
mod simulate_run;
mod snapshots_compile;
mod sweep;
mod trials;
mod unknown_joints;
