// libFuzzer target for everything that decodes received CAN frames: the input is a sequence of
// 16-byte records (can_id LE32, len, 3 ignored bytes, 8 data bytes). Each batch is pushed through a
// socketpair into SocketCanBus::read() (receive filter, reply decoder, error-frame decoder, stale
// logic) and, with the direction reversed, into the drive emulator (command decoder, specials);
// single frames also go through the codec, the byte-level unpackers and the candump formatter.
// Invariants: decoded values are finite and inside the joint's ranges; nothing crashes (ASan/UBSan).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "lsps/hal/can/candump_log.hpp"
#include "lsps/hal/can/error_frame.hpp"
#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/can/mit_codec.hpp"
#include "lsps/hal/can/socketcan_bus.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/sim/drive_emulator/damped_inertia_plant.hpp"
#include "lsps/sim/drive_emulator/drive_emulator.hpp"

namespace can = lsps::hal::can;
namespace mit = lsps::hal::can::mit;

namespace {

constexpr int kJoints = 4;

struct Harness {
  can::SeqpacketFrameSocket host, drive_side, emu_in, injector;
  can::MitCodec codec;
  can::SocketCanBus bus;
  lsps::sim::DampedInertiaPlant plant{kJoints, lsps::sim::DampedInertiaJoint{}};
  lsps::sim::DriveEmulator emulator;
  lsps::hal::JointState state;

  Harness() {
    if (!can::SeqpacketFrameSocket::make_pair(host, "fz0", drive_side, "fzd") ||
        !can::SeqpacketFrameSocket::make_pair(emu_in, "fze", injector, "fzi"))
      std::abort();
    can::MitCodecConfig cc;
    cc.joints = kJoints;
    for (int j = 0; j < kJoints; ++j) cc.joint[j].address = {0, static_cast<std::uint8_t>(j + 1), 0};
    cc.joint[2].ranges.position_min_rad = -0.5;
    cc.joint[2].ranges.position_max_rad = 2.0;
    if (codec.configure(cc) != nullptr) std::abort();
    can::SocketCanBusConfig bc;
    bc.accept_all_ids = true;
    can::FrameTransport* t[1] = {&host};
    if (bus.init(bc, codec, t) != nullptr) std::abort();
    lsps::sim::DriveEmulatorConfig ec;
    ec.drives = kJoints;
    for (int d = 0; d < kJoints; ++d) ec.drive[d].address = {0, static_cast<std::uint8_t>(d + 1), 0};
    ec.start_enabled = true;
    ec.command_timeout_ns = 0;
    can::FrameTransport* e[1] = {&emu_in};
    if (emulator.init(ec, plant, e) != nullptr) std::abort();
  }
};

void check(bool ok) {
  if (!ok) std::abort();
}

void check_reply(const can::MitCodec& codec, int joint, const can::DriveReply& r) {
  const mit::Ranges& g = codec.ranges(joint);
  check(std::isfinite(r.position_rad) && r.position_rad >= g.position_min_rad && r.position_rad <= g.position_max_rad);
  check(std::isfinite(r.velocity_rad_s) && r.velocity_rad_s >= g.velocity_min_rad_s && r.velocity_rad_s <= g.velocity_max_rad_s);
  check(std::isfinite(r.effort_Nm) && r.effort_Nm >= g.torque_min_Nm && r.effort_Nm <= g.torque_max_Nm);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Harness h;
  const std::size_t records = size / 16;
  if (records > 64) return 0;  // a batch fits the socket buffers
  for (std::size_t k = 0; k < records; ++k) {
    const std::uint8_t* r = data + 16 * k;
    can::Frame f{};
    std::memcpy(&f.can_id, r, 4);
    f.len = r[4];  // deliberately unchecked: decoders must cope with len > 8
    std::memcpy(f.data, r + 8, 8);

    int joint = -1;
    can::DriveReply reply;
    if (h.codec.decode_reply(0, f, joint, reply) == can::DecodeStatus::kReply) check_reply(h.codec, joint, reply);
    (void)mit::special_of(f);
    (void)mit::unpack_command(f.data);
    (void)mit::unpack_reply(f.data);
    can::CanErrorCounters ec;
    can::ControllerState cs = can::ControllerState::kErrorActive;
    (void)can::count_error_frame(f, ec, cs);
    char line[128];
    check(can::format_candump_line(line, sizeof line, f, 1'700'000'000'000'000'000LL, "vcan0") > 0);

    can::Frame wire = f;
    if (wire.len > CAN_MAX_DLEN) wire.len = CAN_MAX_DLEN;  // the kernel rejects longer frames
    if (h.drive_side.send(wire) != can::IoResult::kOk) break;
    if (h.injector.send(wire) != can::IoResult::kOk) break;
  }
  h.bus.write([] {
    lsps::hal::JointCommand c;
    c.joints = kJoints;
    return c;
  }());
  h.bus.read(h.state, lsps::hal::monotonic_ns());
  for (int j = 0; j < kJoints; ++j) {
    check(std::isfinite(h.state.position_rad[j]) && std::isfinite(h.state.velocity_rad_s[j]) &&
          std::isfinite(h.state.effort_Nm[j]));
  }
  // The bus sent commands to drive_side; discard them so the pair never fills.
  can::Frame sink;
  std::int64_t stamp;
  while (h.drive_side.receive(sink, stamp) == can::IoResult::kOk) {
  }
  h.emulator.service(lsps::hal::monotonic_ns());
  while (h.injector.receive(sink, stamp) == can::IoResult::kOk) {
  }
  return 0;
}
