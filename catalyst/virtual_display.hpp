#pragma once
// A virtual X server for a run without a display. Debian's ParaView renders through GLX
// only, so a machine with no DISPLAY (a batch node, CI) gets its own Xvfb (Mesa's
// software rasteriser) for the run, stopped when the run ends.
#include <memory>
#include <string>

namespace demvof::catalyst {

class VirtualDisplay {
 public:
  /// Starts Xvfb on a free display and sets DISPLAY when DISPLAY is unset or empty;
  /// returns null when a display is already set. Throws IoError when Xvfb cannot start.
  /// Xvfb's own messages go to `log_file`.
  static std::unique_ptr<VirtualDisplay> start_if_needed(const std::string& log_file);
  ~VirtualDisplay();
  VirtualDisplay(const VirtualDisplay&) = delete;
  VirtualDisplay& operator=(const VirtualDisplay&) = delete;
  const std::string& display() const { return display_; }

 private:
  VirtualDisplay(int pid, std::string display) : pid_(pid), display_(std::move(display)) {}
  int pid_;
  std::string display_;
};

}  // namespace demvof::catalyst
