#pragma once
// Which scene runs where: worker slots on devices, scenes handed out in order. Apart from the
// process handling so it is testable alone, and so one worker per device (several GPUs) is a
// matter of the device list given.
#include <optional>
#include <string>
#include <vector>

namespace vklabel::batch {

struct Assignment {
  int scene = 0;  // manifest index
  int slot = 0;   // worker slot, 0 .. devices * slots_per_device - 1
  std::string device;  // as `vklabel --device` takes it; empty = the default device
};

class Scheduler {
 public:
  // `devices`: one entry per device to use ({""}: the default one, shared by every slot).
  Scheduler(std::vector<std::string> devices, int slots_per_device, std::vector<int> scenes);

  // The next scene and a free slot on the least busy device (the first such device on ties);
  // nullopt when every slot is busy or no scene waits.
  std::optional<Assignment> next();
  void finished(int slot);  // the worker in `slot` exited
  bool done() const;        // no scene waits and no slot is busy
  int busy() const;

 private:
  std::vector<std::string> devices_;
  int slots_per_device_;
  std::vector<int> waiting_;  // in reverse: back() is next
  std::vector<bool> busy_;    // per slot; slot s is on device s % devices
};

}  // namespace vklabel::batch
