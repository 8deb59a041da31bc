// The report of one end-to-end run, for a person (what `make demo` leaves): report.md with the
// run's outcome against the world's truth, its timeline from the run record (every state, what
// each step observed), and pictures — the belief after every observation (the articles'
// marginal and the top grasp states), the identified grasp state and the plan drawn on the
// article's rest shape beside what the world's grippers really held, and the daemon's own
// pictures of every reconfigure step (the laid garment, the DTW alignment, what was held).
#pragma once

#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/eval/end_to_end.hpp"

namespace unfurl::eval {

// Writes `dir`/report.md and its pictures (atomically; `dir` is created). `candidates_dir` is the
// catalogue the run's articles came from (their meshes name the vertices); `command` is quoted
// so anyone can rerun it; `see_also`, when not empty, a page beside it the report links to. An
// error only when report.md could not be written; a run record that cannot be read, or a picture
// that cannot be written, is said in the report.
Status write_run_report(const std::string& dir, const EndToEndRun& run,
                        const std::string& candidates_dir, const std::string& command,
                        const std::string& see_also = {});

}  // namespace unfurl::eval
