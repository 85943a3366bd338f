#pragma once
// An input/output log "t,u,y" of one axis (issue 4): uniform sampling, the input held per sample
// (a step, several steps, a PRBS...), the plant at rest at the start (possibly at a non-zero
// output level, estimated as the offset).
#include <optional>
#include <string>
#include <vector>

namespace pdilc::ident {

struct IoLog {
  std::string name = "log";  // file path or a label, used in every message
  double ts_s = 0.0;         // sample period [s]
  std::vector<double> t;     // [s], uniform
  std::vector<double> u;     // plant input [input units], held over [t_k, t_k + ts)
  std::vector<double> y;     // measured output [µm], sampled just before u(k) is applied
  std::vector<int> lines;    // file line of each sample (empty for logs made in code)

  std::size_t size() const { return y.size(); }
  double duration_s() const { return ts_s * static_cast<double>(size()); }
  // "FILE:LINE" of sample k, or "NAME sample k" for a log made in code.
  std::string where(std::size_t k) const;
};

// What the data themselves say about the log (used by validation and the fitter's starts).
struct LogFacts {
  std::size_t first_input_change = 0;  // first k with u(k) != u(k-1), u(-1) = 0
  std::size_t input_changes = 0;       // number of such k
  double noise_std = 0.0;              // measurement noise estimate [µm] (second differences, MAD)
  double output_span = 0.0;            // max(y) - min(y) [µm]
};
LogFacts log_facts(const IoLog& log);

// Minimum number of samples of any log the identifier accepts.
constexpr std::size_t kMinLogSamples = 50;

// Reads "t,u,y" (header exactly that). The sample period is taken from the first two rows
// unless `expected_ts_s` is given, in which case the log must match it. Throws pdilc::Error
// naming the file and line for a bad header, non-numbers, NaN/inf, non-uniform time, or a log
// too short.
IoLog read_io_log(const std::string& path, std::optional<double> expected_ts_s = std::nullopt);

// Builds a log from vectors (t is made uniform from ts_s); checks like read_io_log.
IoLog make_io_log(std::vector<double> u, std::vector<double> y, double ts_s, std::string name);

// Throws unless the log is usable at all: sizes agree, every value finite, uniform time, at
// least kMinLogSamples samples, an input that changes, and an output that responds.
void validate_io_log(const IoLog& log);

// Writes the log as CSV "t,u,y" atomically, with `comment` lines ("# ...") above the header.
void write_io_log(const std::string& path, const IoLog& log, const std::string& comment = "");

}  // namespace pdilc::ident
