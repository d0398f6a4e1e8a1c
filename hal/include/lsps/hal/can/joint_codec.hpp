// The drive protocol behind an interface, so SocketCanBus does not know which protocol it speaks.
// MitCodec is the first implementation; a CiA 402 (CANopen) codec can follow behind the same calls.
// The codec also owns the joint map: joint index -> (interface, node id, reply CAN id).
//
// Every call is noexcept and allocation-free: encode/decode run on the RT path.
#pragma once

#include <cstdint>

#include "lsps/hal/can/frame.hpp"
#include "lsps/hal/mit_command.hpp"

namespace lsps::hal::can {

// Where a joint lives on the CAN side.
struct JointAddress {
  int interface = 0;             // index into the bus's interface list
  std::uint8_t node_id = 1;      // drive id: command CAN id and first reply byte (MIT mode)
  std::uint32_t reply_can_id = 0;  // CAN id the drive answers on (mini-cheetah: the host id, 0)
};

// One joint's measured state in SI units.
struct DriveReply {
  double position_rad = 0, velocity_rad_s = 0, effort_Nm = 0;
};

enum class SpecialCommand : std::uint8_t { kEnable, kDisable, kSetZero };

// Why a received frame was or was not a reply of ours.
enum class DecodeStatus : std::uint8_t {
  kReply = 0,      // a valid reply of joint `joint`
  kErrorFrame,     // CAN_ERR_FLAG set (decoded separately, see error_frame.hpp)
  kRemoteFrame,    // RTR frame on a reply id
  kExtendedId,     // 29-bit frame where we expect 11-bit ids
  kUnknownId,      // a CAN id that is no reply id on this interface
  kWrongLength,    // a reply id with the wrong DLC
  kUnknownDrive,   // a reply whose drive id is not mapped on this interface
};
const char* to_string(DecodeStatus s) noexcept;

enum class EncodeStatus : std::uint8_t {
  kOk = 0,
  kNonFinite,    // a NaN or infinite field: not encoded (the bus counts and skips the joint)
  kBadJoint,     // joint index outside the map
};

class JointCodec {
 public:
  virtual ~JointCodec() = default;
  virtual int joints() const noexcept = 0;
  virtual JointAddress address(int joint) const noexcept = 0;
  // Reply CAN ids the bus must receive on interface `iface` (for the kernel receive filter);
  // writes at most `capacity` ids and returns how many there are.
  virtual int reply_ids(int iface, std::uint32_t* ids, int capacity) const noexcept = 0;

  // One joint's command (the hal::MitCommand of JointCommand::joint[joint]) as a frame.
  virtual EncodeStatus encode_command(int joint, const MitCommand& cmd, Frame& out) const noexcept = 0;
  virtual EncodeStatus encode_special(int joint, SpecialCommand s, Frame& out) const noexcept = 0;
  // Classifies a frame received on interface `iface`; on kReply fills `joint` and `reply`.
  virtual DecodeStatus decode_reply(int iface, const Frame& in, int& joint,
                                    DriveReply& reply) const noexcept = 0;
};

}  // namespace lsps::hal::can
