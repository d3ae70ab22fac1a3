//! Tests only (`tests/`): the real-time methods under hostile probe states, fuzzed through the
//! `skelbench-method` interface (`tests/fuzz_methods.rs`), and the suite with methods that fail
//! in every way a method can and a scene without its files (`tests/faults.rs`). The scene and
//! reader fuzzing lives with the readers (`crates/scene/tests/fuzz.rs`); `scripts/fuzz.sh` runs
//! both fuzz targets with many cases. The determinism of every method family across processes
//! is tested on the binary (`crates/cli/tests/determinism.rs`).
