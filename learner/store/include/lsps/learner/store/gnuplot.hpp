// Running gnuplot on a script of ours (the learning curve, a sweep's report): the quoting of paths
// into a shell command line and into gnuplot string literals, and the call that reports why a plot
// failed. A plot is a convenience beside its CSV, never the record.
#pragma once

#include <filesystem>
#include <string>

namespace lsps::learner::store {

// A word quoted for a POSIX shell ('…', with ' written as '\'').
std::string shell_quote(const std::string& word);
// A gnuplot string literal: inside single quotes gnuplot reads '' as one quote and nothing else
// specially (an out path such as /tmp/it's must not end the string).
std::string gnuplot_quote(const std::string& s);
// Writes `script` to `script_path`, runs gnuplot on it and removes it. Returns false (and why in
// `error`: gnuplot missing, its messages) when gnuplot fails.
bool run_gnuplot(const std::filesystem::path& script_path, const std::string& script, std::string& error);

}  // namespace lsps::learner::store
