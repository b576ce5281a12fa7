#pragma once
// The simulator's driver in a closed loop: it plays the command the controller chose for the last
// frame during the next frame period (the controller writes `*command`, the simulator reads it).

#include "tenax/sim/drivers.h"

namespace tenax {

class HeldCommandDriver : public Driver {
 public:
  explicit HeldCommandDriver(const Command* command) : command_(command) {}
  Command Next(const Simulator&) override { return *command_; }

 private:
  const Command* command_;
};

}  // namespace tenax
