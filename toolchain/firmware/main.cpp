// The firmware example: the rt executor for D = 25, P = 19, N = 5 on a Cortex-M7 without an OS.
// All of its memory is static (.bss); it reports every rollout over semihosting (report.hpp), then
// the executor's counters and the stack high-water mark. Exit code: 0 ok, 2 set-up refused,
// 3 run failed, 4 the stack reserve was exhausted.
#include <cstdint>

#include "firmware_writer.hpp"
#include "report.hpp"
#include "scenario.hpp"

extern "C" std::uint32_t lsps_fw_stack_used_bytes(void);
extern "C" std::uint32_t lsps_fw_stack_reserve_bytes(void);

namespace {

using Cap = lsps::fw::FirmwareCapacity<float>;
lsps::fw::Scenario<Cap> g_scenario;
// In a RAM region of its own (sections.ld): not part of the executor's 16 KiB.
__attribute__((section(".bss.lsps_learner"))) lsps::fw::LearnerSide<Cap> g_learner;

void line(lsps::fw::FirmwareWriter& out, const char* tag, long a, long b) {
  out.begin(tag);
  out.integer(a);
  out.integer(b);
  out.end();
}

}  // namespace

int main() {
  namespace fw = lsps::fw;
  fw::FirmwareWriter out;
  fw::RolloutPrinter<Cap, fw::FirmwareWriter> printer{out};
  out.begin("lsps-fw");
  for (const int n : {fw::kJoints, fw::kFeatures, fw::kLatent, fw::kSteps, fw::kEpisodes}) out.integer(n);
  out.end();

  lsps::rt::Status st = g_scenario.setup(g_learner);
  if (!lsps::rt::ok(st)) {
    line(out, "error setup", static_cast<long>(st), 0);
    return 2;
  }
  st = g_scenario.run(g_learner, printer);
  if (!lsps::rt::ok(st)) {
    line(out, "error run", static_cast<long>(st), 0);
    return 3;
  }
  printer.counters(g_scenario.executor.counters());

  const std::uint32_t used = lsps_fw_stack_used_bytes();
  const std::uint32_t reserve = lsps_fw_stack_reserve_bytes();
  line(out, "stack", static_cast<long>(used), static_cast<long>(reserve));
  if (used >= reserve) return 4;
  out.begin("end");
  out.end();
  return 0;
}
