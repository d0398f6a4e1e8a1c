// Fault injection for the crash-matrix test (tests/apps/test_kill_resume.cpp): with the
// environment variable LSPS_CRASH_AT="<point>:<n>", the n-th passage of this process through
// crash_point("<point>") ends it with SIGKILL — what kill -9 or a power cut does, but exactly at a
// write boundary of the run folder instead of wherever a timer happens to land. The points are
// named where they are called (run/src/run.cpp: "settings", "log-created", "log-append",
// "policy-numbered", "policy-latest", "curve"). Without the variable (always, outside that test)
// a passage costs one relaxed atomic load.
#pragma once

namespace lsps::learner::store {

void crash_point(const char* point) noexcept;

}  // namespace lsps::learner::store
