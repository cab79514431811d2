// Writes RGB frames as a video through Debian's ffmpeg, chosen by the output's extension:
//   .mp4  H.264 (yuv420p, plays everywhere; width and height must be even)
//   .gif  an animated GIF with a palette made from the frames
//   .png  a frame strip: `strip` frames evenly spaced over the whole run, side by side
// The file appears only when close() succeeds: ffmpeg writes a temporary file beside it, which is
// renamed at the end and removed on any failure, so no half-written video is ever left behind.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace cemsac::render {

enum class VideoKind { kMp4, kGif, kPngStrip };

// The kind of an output path; throws std::invalid_argument naming the supported extensions.
VideoKind videoKindOf(const std::string& path);

class VideoWriter {
 public:
  // fps: frames per second of the video (the strip ignores it). Throws std::invalid_argument on
  // a bad size or path, std::runtime_error when ffmpeg is missing or cannot start.
  VideoWriter(const std::string& path, int width, int height, double fps, int strip = 6);
  ~VideoWriter();  // without close(): abandons the file (nothing is left)
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // One frame: width*height*3 bytes, rows top to bottom.
  void add(const uint8_t* rgb);
  // Finishes the file; throws std::runtime_error with ffmpeg's message if it failed.
  void close();

  size_t frames() const { return frames_; }
  // Frames written to the file: frames() for a video, the strip's count for a .png.
  size_t framesInFile() const;
  VideoKind kind() const { return kind_; }

 private:
  void start(int w, int h, double fps);
  void finishFfmpeg();
  void abandon();

  std::string path_, tmp_, log_;
  VideoKind kind_;
  int width_, height_, strip_;
  double fps_;
  FILE* pipe_ = nullptr;
  size_t frames_ = 0;
  bool closed_ = false;
  // the strip: every stride-th frame, the stride doubling whenever 2*strip are kept
  std::vector<std::vector<uint8_t>> kept_;
  size_t stride_ = 1;
  std::vector<uint8_t> last_;  // the last frame, which ends the strip
  size_t last_kept_ = 0;       // index of the newest kept frame
};

}  // namespace cemsac::render
