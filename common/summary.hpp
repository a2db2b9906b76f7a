#pragma once
// Machine-readable run summaries (--summary-json). Written atomically (temp file + rename) so a reader never
// sees half a file; helpers turn histograms into the {mean, p50, p99, max} objects every summary uses.
#include <nlohmann/json.hpp>
#include <string>

#include "common/histogram.hpp"

namespace mmt {

//! {mean, p50, p99, max} of a histogram of ns samples, converted with `scale` (e.g. 1e-6 for ms).
nlohmann::json stats_json(const Histogram& h, double scale);

//! At start, so that a run's results are never lost at its end: ConfigError naming `option` and the fix when the
//! file `path` could not be written (its folder missing or not writable, or the file itself read-only). Empty
//! paths pass. Creates nothing.
void check_writable_file(const std::string& option, const std::string& path);
//! The same for an output folder, which is created when missing.
void check_writable_dir(const std::string& option, const std::string& path);

//! Writes `j` to `path`; RuntimeError naming the path when it cannot be written.
void write_json_file(const std::string& path, const nlohmann::json& j);

}  // namespace mmt
