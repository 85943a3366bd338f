#pragma once
// The sizes pdilc refuses before it allocates: one place for every limit, and one message that
// says which value asked for how much memory, and what the limit is. Without them a typing error
// (ts_s = 1e-9, --dx 1e-9, delay_samples = 100000000) becomes an allocation of terabytes.
#include <cstddef>
#include <string>

namespace pdilc {

// Samples of one trial (trajectory length). Measured: a learning run holds ~550 bytes per
// sample (traces of the first, the running and the last trial, tables, contour errors), ~900
// with --out (the CSV text is built in memory), so the limit is about 1-2 GB.
constexpr std::size_t kMaxTrialSamples = 2'000'000;
constexpr double kBytesPerTrialSample = 550.0;
// PDILC position-grid nodes (tables, crossings, errors on the grid: ~80 bytes a node).
constexpr std::size_t kMaxGridNodes = kMaxTrialSamples;
constexpr double kBytesPerGridNode = 80.0;
// Whole-sample input delay. Each delay sample is a state of the closed loop, whose dense
// transition matrix and eigenvalues (the stability check) cost dim^2 memory and dim^3 time:
// 1000 samples take ~2 s and 40 MB.
constexpr long long kMaxDelaySamples = 1000;
// Input files read whole into memory. TOML parsing (toml11) costs ~300 bytes and ~30 µs a value,
// and time quadratic in the length of a line, hence the much smaller limits on TOML text.
constexpr std::size_t kMaxInputFileBytes = 256u << 20;  // CSV files
constexpr std::size_t kMaxTomlBytes = 16u << 20;
constexpr std::size_t kMaxTomlLineBytes = 4096;
// Arrays and inline tables nested in a TOML document. toml11 parses them by recursion, one
// stack frame chain per level: 10 000 levels (a 40 kB file) overflow the 8 MB stack. pdilc's
// documents nest 2 deep ([[a]] headers, arrays of arrays); 32 leaves room and costs nothing.
constexpr std::size_t kMaxTomlNesting = 32;
// Samples of an identification log (2 M: 33 min at 1 kHz). The fit evaluates the model's
// recursion and its derivatives over every sample in every Levenberg-Marquardt iteration of every
// start and order, so its time grows with the samples (measured in docs/reliability.md).
constexpr std::size_t kMaxLogSamples = 2'000'000;
// Worker threads of one process (--threads): more than the machines pdilc runs on have cores
// only costs memory (each evaluator thread holds its own trial traces).
constexpr int kMaxThreads = 64;

// "1.5 GB", "80 PB": a byte count for messages.
std::string memory_text(double bytes);

// "COUNT UNIT would need MEMORY of memory; the limit is LIMIT UNIT (MEMORY)", given the memory
// at the count and at the limit.
std::string size_message(double count, std::size_t limit, double count_bytes, double limit_bytes,
                         const std::string& unit);

// Throws pdilc::Error "WHAT: " + size_message(...) unless 0 <= count <= limit, for a memory
// linear in the count (a double, so that an overflowing product is caught too). Returns it.
std::size_t require_size(double count, std::size_t limit, double bytes_each,
                         const std::string& what, const std::string& unit);

// Throws pdilc::Error "OPTION N: expected 1..64" unless 1 <= threads <= kMaxThreads:
// the one check of every --threads.
void require_thread_count(long long threads, const std::string& option = "--threads");

}  // namespace pdilc
