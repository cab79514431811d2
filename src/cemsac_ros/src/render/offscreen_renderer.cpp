#include "offscreen_renderer.hpp"

#include <GL/osmesa.h>

#include <cstring>
#include <stdexcept>

namespace cemsac::render {

struct OffscreenRenderer::Gl {
  OSMesaContext ctx = nullptr;
  std::vector<uint8_t> buffer;  // OSMesa's colour buffer (RGBA); MuJoCo renders to its own FBO
  ~Gl() {
    if (ctx) OSMesaDestroyContext(ctx);
  }
};

OffscreenRenderer::OffscreenRenderer(const mjModel* m, int width, int height, const CameraOptions& camera)
    : width_(width), height_(height), gl_ctx_(new Gl) {
  if (width < 16 || height < 16 || width > 4096 || height > 4096) {
    throw std::invalid_argument("frame size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is not allowed: width and height must be in [16, 4096]");
  }
  gl_ctx_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!gl_ctx_->ctx) {
    throw std::runtime_error(
        "OSMesa could not create a GL context (is libosmesa6 installed? apt-get install libosmesa6)");
  }
  gl_ctx_->buffer.resize(static_cast<size_t>(width) * height * 4);
  if (!OSMesaMakeCurrent(gl_ctx_->ctx, gl_ctx_->buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
    throw std::runtime_error("OSMesa could not make its GL context current");
  }
  const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  gl_ = std::string(version ? version : "?") + ", " + (renderer ? renderer : "?");

  m_ = mj_copyModel(nullptr, m);
  if (!m_) throw std::runtime_error("MuJoCo could not copy the model for rendering");
  // the off-screen buffer must hold the frame
  m_->vis.global.offwidth = std::max(m_->vis.global.offwidth, width);
  m_->vis.global.offheight = std::max(m_->vis.global.offheight, height);
  mjv_defaultScene(&scn_);
  mjv_defaultCamera(&cam_);
  mjv_defaultOption(&opt_);
  mjr_defaultContext(&con_);
  mjv_makeScene(m_, &scn_, 2000);
  mjr_makeContext(m_, &con_, width >= 960 ? mjFONTSCALE_200 : width >= 480 ? mjFONTSCALE_150 : mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  if (con_.currentBuffer != mjFB_OFFSCREEN) throw std::runtime_error("MuJoCo's off-screen buffer is not available");

  int body = -1;
  if (!camera.track_body.empty()) {
    body = mj_name2id(m_, mjOBJ_BODY, camera.track_body.c_str());
    if (body < 0) throw std::invalid_argument("the model has no body '" + camera.track_body + "' to track");
  } else {
    body = mj_name2id(m_, mjOBJ_BODY, "torso");
    if (body < 0) body = m_->nbody > 1 ? 1 : 0;
  }
  const char* n = mj_id2name(m_, mjOBJ_BODY, body);
  tracked_ = n ? n : "body" + std::to_string(body);
  cam_.type = mjCAMERA_TRACKING;
  cam_.trackbodyid = body;
  // 3 m shows a 1-2 m robot whole with room to move (stat.extent would count the floor)
  cam_.distance = camera.distance > 0 ? camera.distance : 3.0;
  cam_.azimuth = camera.azimuth;
  cam_.elevation = camera.elevation;
  flipped_.resize(static_cast<size_t>(width) * height * 3);
}

OffscreenRenderer::~OffscreenRenderer() {
  if (m_) {
    mjr_freeContext(&con_);
    mjv_freeScene(&scn_);
    mj_deleteModel(m_);
  }
}

void OffscreenRenderer::render(const mjData* d, const std::string& left, const std::string& right, uint8_t* rgb) {
  OSMesaMakeCurrent(gl_ctx_->ctx, gl_ctx_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_);
  mjv_updateScene(m_, const_cast<mjData*>(d), &opt_, nullptr, &cam_, mjCAT_ALL, &scn_);
  const mjrRect viewport{0, 0, width_, height_};
  mjr_render(viewport, &scn_, &con_);
  if (!left.empty() || !right.empty()) {
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, left.c_str(), right.c_str(), &con_);
  }
  mjr_readPixels(flipped_.data(), nullptr, viewport, &con_);
  const size_t row = static_cast<size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y) std::memcpy(rgb + y * row, flipped_.data() + (height_ - 1 - y) * row, row);
}

}  // namespace cemsac::render
