#include "herd_listener.h"

#include <algorithm>
#include <chrono>

#include "frame_check.h"

namespace shellik_ogre {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

HerdListener::HerdListener(std::vector<Character>& herd, double fps, bool check)
    : herd_(herd), fps_(fps), check_(check) {
  if (!herd.empty()) {
    positions_.resize(herd.front().mesh().vertex_count());
    normals_.resize(herd.front().mesh().vertex_count());
  }
}

bool HerdListener::frameStarted(const Ogre::FrameEvent&) {
  // A fixed step rather than the event's measured time: the same frames on
  // any machine, so that runs (and --check) are reproducible.
  const double time = frame_ / fps_;
  for (Character& c : herd_) {
    Clock::time_point t0 = Clock::now();
    if (std::string e = c.solve(time); !e.empty()) {
      error_ = e;
      return false;
    }
    solve_ms.push_back(ms_since(t0));
    max_handle_error = std::max(max_handle_error, c.result().max_handle_error);

    // The yardstick runs before the OGRE upsample on odd frames and after it
    // on even ones, so that neither always finds the caches warmed by the other.
    auto yardstick = [&] {
      const Clock::time_point y0 = Clock::now();
      const shellik::Status s = c.instance().upsample(positions_, normals_);
      vector_upsample_ms.push_back(ms_since(y0));
      if (!s.ok()) error_ = c.name() + ": Instance::upsample into vectors: " + s.message();
    };
    if (frame_ % 2 == 1) yardstick();
    t0 = Clock::now();
    if (std::string e = c.upsample_into_mesh(); !e.empty()) {
      error_ = e;
      return false;
    }
    ogre_upsample_ms.push_back(ms_since(t0));
    if (frame_ % 2 == 0) yardstick();
    if (!error_.empty()) return false;

    if (check_) {
      if (std::string e = check_buffers(c, positions_, normals_); !e.empty()) {
        error_ = "check failed at frame " + std::to_string(frame_) + ": " + e;
        return false;
      }
    }
  }
  ++frame_;
  return true;
}

}  // namespace shellik_ogre
