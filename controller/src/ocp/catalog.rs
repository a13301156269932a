//! Problems with known solutions and the thesis-style vehicle problems, shared by the tests,
//! the CasADi cross-check and the benchmark.
