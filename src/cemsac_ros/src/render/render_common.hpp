// What render_policy and render_bag share: the command-line options of a video, which steps
// become frames, and the overlay text.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

#include "offscreen_renderer.hpp"

namespace cemsac::render {

struct VideoOptions {
  std::string output;
  int width = 640, height = 480;
  double fps = 0;  // 0: real time at the frame spacing (1 / (every * dt))
  int every = 0;   // a frame every `every` env steps; 0: about 30 frames per simulated second
  int strip = 6;   // frames of a .png strip
  bool overlay = true;
  CameraOptions camera;
};

// The env steps between frames: `every`, or the spacing nearest to 30 frames per simulated second.
inline int frameSpacing(const VideoOptions& o, double dt) {
  if (o.every > 0) return o.every;
  return std::max(1, static_cast<int>(std::lround(1.0 / (30.0 * dt))));
}
inline double frameRate(const VideoOptions& o, double dt) {
  return o.fps > 0 ? o.fps : 1.0 / (frameSpacing(o, dt) * dt);
}

// Whether the state after episode step `step` (0 = the reset state) is a frame: every
// `spacing` steps, and the episode's last state.
inline bool frameDue(int step, int spacing, bool episode_ended) { return step % spacing == 0 || episode_ended; }

inline int toInt(const std::string& flag, const std::string& v) {
  size_t used = 0;
  int x = 0;
  try {
    x = std::stoi(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty()) throw std::invalid_argument(flag + " takes an integer, got '" + v + "'");
  return x;
}
inline double toDouble(const std::string& flag, const std::string& v) {
  size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty() || !std::isfinite(x))
    throw std::invalid_argument(flag + " takes a number, got '" + v + "'");
  return x;
}

// Consumes one video option at argv[i] (and its value); returns false if argv[i] is not one.
inline bool parseVideoOption(int argc, char** argv, int& i, VideoOptions& o) {
  const std::string a = argv[i];
  auto value = [&]() -> std::string {
    if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
    return argv[++i];
  };
  if (a == "-o" || a == "--output")
    o.output = value();
  else if (a == "--width")
    o.width = toInt(a, value());
  else if (a == "--height")
    o.height = toInt(a, value());
  else if (a == "--fps")
    o.fps = toDouble(a, value());
  else if (a == "--every")
    o.every = toInt(a, value());
  else if (a == "--strip")
    o.strip = toInt(a, value());
  else if (a == "--no-overlay")
    o.overlay = false;
  else if (a == "--track")
    o.camera.track_body = value();
  else if (a == "--distance")
    o.camera.distance = toDouble(a, value());
  else if (a == "--azimuth")
    o.camera.azimuth = toDouble(a, value());
  else if (a == "--elevation")
    o.camera.elevation = toDouble(a, value());
  else
    return false;
  if (o.every < 0) throw std::invalid_argument("--every must be >= 1");
  if (o.fps < 0) throw std::invalid_argument("--fps must be > 0");
  return true;
}

inline const char* kVideoOptionsHelp =
    "  -o, --output FILE   .mp4 (H.264), .gif, or .png (a strip of frames)   [required]\n"
    "  --width W --height H  frame size in pixels (640 x 480)\n"
    "  --every K           a frame every K env steps (default: about 30 per simulated second)\n"
    "  --fps F             frames per second of the video (default: real time)\n"
    "  --strip N           frames of a .png strip (6)\n"
    "  --no-overlay        no text on the frames\n"
    "  --track BODY        the body the camera follows (torso, or the first body)\n"
    "  --distance D --azimuth A --elevation E   the tracking camera (metres, degrees)\n";

// The value of the option at argv[i], consuming it (throws when it is missing).
using OptionValue = std::function<std::string()>;

// A video tool's command line: -h / --help prints usage and the video options and returns
// false (the tool then exits 0); the video options go to o; each other option goes to
// `option(flag, value)`, which returns false for a flag it does not know (an error naming it);
// the one positional argument (`what`: "bag", "checkpoint") goes to positional.
inline bool parseCommandLine(int argc, char** argv, const char* usage, const char* what, VideoOptions& o,
                             std::string& positional,
                             const std::function<bool(const std::string&, const OptionValue&)>& option) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const OptionValue value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::printf("%s%s", usage, kVideoOptionsHelp);
      return false;
    }
    if (parseVideoOption(argc, argv, i, o)) continue;
    if (!a.empty() && a[0] == '-') {
      if (!option(a, value)) throw std::invalid_argument("unknown option " + a + "\n" + usage);
    } else if (positional.empty()) {
      positional = a;
    } else {
      throw std::invalid_argument(std::string("one ") + what + " only, got a second: " + a);
    }
  }
  if (positional.empty()) throw std::invalid_argument(std::string("no ") + what + " given\n" + usage);
  if (o.output.empty()) throw std::invalid_argument("-o OUTPUT is required (.mp4, .gif or .png)");
  return true;
}

inline std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace cemsac::render
