// MuJoCo's own renderer without a window: an OSMesa (Mesa's off-screen, software) GL context, so
// that videos render on a headless machine with no X server and no GPU. One frame = the scene of
// an mjData from a tracking camera, with text drawn over it by mjr_overlay, read back as RGB.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cemsac::render {

struct CameraOptions {
  std::string track_body;  // the body the camera follows; empty: "torso" if the model has one, else body 1
  double distance = 0;     // metres; 0: 3 m
  double azimuth = 90;     // degrees; 90 looks along +y, at the x-z plane the planar robots move in
  double elevation = -10;  // degrees
};

class OffscreenRenderer {
 public:
  // Renders frames of width x height pixels of models shaped like m (m is copied). Throws
  // std::runtime_error naming what failed (no OSMesa, no GL context).
  OffscreenRenderer(const mjModel* m, int width, int height, const CameraOptions& camera);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Draws d (its kinematics, centres of mass and camera/light poses computed: Scene::applyQpos
  // with for_rendering) and the overlay: `left` and `right` are mjr_overlay's two columns at the
  // top left, lines separated by '\n' (empty: no overlay). Writes width*height*3 bytes, rows top
  // to bottom.
  void render(const mjData* d, const std::string& left, const std::string& right, uint8_t* rgb);

  int width() const { return width_; }
  int height() const { return height_; }
  const std::string& trackedBody() const { return tracked_; }
  // "4.5 (Compatibility Profile) Mesa 22.3.6, llvmpipe (...)"
  const std::string& glDescription() const { return gl_; }

 private:
  struct Gl;
  int width_, height_;
  mjModel* m_ = nullptr;
  std::unique_ptr<Gl> gl_ctx_;
  mjvScene scn_;
  mjvCamera cam_;
  mjvOption opt_;
  mjrContext con_;
  std::vector<uint8_t> flipped_;
  std::string tracked_, gl_;
};

}  // namespace cemsac::render
