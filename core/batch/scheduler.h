#pragma once
// Which scene runs where: worker slots on devices, scenes handed out in manifest order to the
// least busy device with a free slot as workers free up. Apart from the process handling so it
// is testable alone (tests inject the device list).
//
// A failed scene goes back to the queue once, for another device, so a broken GPU does not fail
// the scenes it happened to draw; a device whose last kFailuresToRetire scenes failed in a row
// takes no more (never the last device left), so it cannot drain the queue by failing fast.
#include <optional>
#include <string>
#include <vector>

namespace vklabel::batch {

struct Assignment {
  int scene = 0;   // manifest index
  int slot = 0;    // worker slot, 0 .. devices * slots_per_device - 1
  int device = 0;  // index into the scheduler's device list
  std::string device_arg;  // as `vklabel --device` takes it; empty = the default device
  int attempt = 1;         // 2: this scene failed on another device before
};

// Per entry of the device list: what its workers did so far.
struct DeviceTally {
  int done = 0, failed = 0, running = 0;
  double busy_seconds = 0;  // sum of its workers' run times
  bool retired = false;     // takes no more scenes (kFailuresToRetire failures in a row)
  int failure_streak = 0;
};

// What became of a scene whose worker exited: done, waiting for another device, or failed for good.
enum class SceneOutcome { Done, Retry, Failed };

class Scheduler {
 public:
  static constexpr int kFailuresToRetire = 2;
  static constexpr int kMaxAttempts = 2;

  // `devices`: one entry per device (`--device` arguments; {""}: the default one); the same
  // device listed twice is two entries with slots_per_device slots each.
  Scheduler(std::vector<std::string> devices, int slots_per_device, std::vector<int> scenes);

  // The next scene and a free slot on the least busy device that may take it (the first such
  // device on ties); nullopt when no free slot can take a waiting scene.
  std::optional<Assignment> next();
  // The worker in `slot` exited after `seconds`, with status 0 when `ok`.
  SceneOutcome finished(int slot, bool ok, double seconds);
  bool done() const;  // no scene waits and no slot is busy
  int busy() const;

  int deviceCount() const { return int(devices_.size()); }
  const std::vector<DeviceTally>& tallies() const { return tallies_; }
  const std::vector<int>& failedScenes() const { return failed_; }  // failed for good, in order

 private:
  struct Waiting {
    int scene = 0;
    std::vector<int> tried;  // devices it failed on
  };
  bool mayRun(const Waiting& w, int device) const;
  bool anyDeviceFor(const Waiting& w) const;
  void retire(int device);

  std::vector<std::string> devices_;
  int slots_per_device_;
  std::vector<Waiting> waiting_;  // front is next; retries go to the front
  struct Running {
    Waiting scene;
    bool busy = false;
  };
  std::vector<Running> slots_;  // slot s is on device s % devices
  std::vector<DeviceTally> tallies_;
  std::vector<int> failed_;
};

}  // namespace vklabel::batch
