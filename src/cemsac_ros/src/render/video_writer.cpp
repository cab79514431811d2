#include "video_writer.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cemsac::render {
namespace {

bool endsWith(const std::string& s, const std::string& tail) {
  if (s.size() < tail.size()) return false;
  std::string end = s.substr(s.size() - tail.size());
  for (char& c : end) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return end == tail;
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string tail(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.size() > 600 ? "..." + s.substr(s.size() - 600) : s;
}

}  // namespace

VideoKind videoKindOf(const std::string& path) {
  if (endsWith(path, ".mp4")) return VideoKind::kMp4;
  if (endsWith(path, ".gif")) return VideoKind::kGif;
  if (endsWith(path, ".png")) return VideoKind::kPngStrip;
  throw std::invalid_argument("output " + path +
                              " has an unknown kind: name a .mp4 (video), .gif (animation) or "
                              ".png (a strip of frames) file");
}

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps, int strip)
    : path_(path), kind_(videoKindOf(path)), width_(width), height_(height), strip_(strip), fps_(fps) {
  if (kind_ == VideoKind::kMp4 && (width % 2 || height % 2)) {
    throw std::invalid_argument("an .mp4 needs an even width and height (H.264, yuv420p), got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(fps > 0) || !std::isfinite(fps)) throw std::invalid_argument("the frame rate must be > 0");
  if (kind_ == VideoKind::kPngStrip && (strip < 1 || strip > 32)) {
    throw std::invalid_argument("a frame strip has 1 to 32 frames, got " + std::to_string(strip));
  }
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) {
    throw std::runtime_error("ffmpeg is not installed: apt-get install ffmpeg");
  }
  tmp_ = path_ + ".part" + std::to_string(::getpid());
  log_ = tmp_ + ".log";
  if (kind_ != VideoKind::kPngStrip) start(width, height, fps);
}

void VideoWriter::start(int w, int h, double fps) {
  std::ostringstream cmd;
  cmd.precision(10);
  cmd << "ffmpeg -hide_banner -loglevel error -nostdin -y -f rawvideo -pix_fmt rgb24 -s " << w << "x" << h
      << " -framerate " << fps << " -i - ";
  switch (kind_) {
    case VideoKind::kMp4:
      cmd << "-c:v libx264 -preset veryfast -crf 23 -pix_fmt yuv420p -movflags +faststart -f mp4 ";
      break;
    case VideoKind::kGif:
      cmd << "-filter_complex "
             "'split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse=dither=bayer:bayer_scale=4' "
             "-loop 0 -f gif ";
      break;
    case VideoKind::kPngStrip:
      cmd << "-frames:v 1 -c:v png -f image2pipe ";
      break;
  }
  cmd << quote(tmp_) << " 2> " << quote(log_);
  pipe_ = ::popen(cmd.str().c_str(), "w");
  if (!pipe_) throw std::runtime_error("cannot start ffmpeg: " + std::string(std::strerror(errno)));
}

void VideoWriter::add(const uint8_t* rgb) {
  if (closed_) throw std::logic_error("VideoWriter::add after close");
  const size_t n = static_cast<size_t>(width_) * height_ * 3;
  if (kind_ == VideoKind::kPngStrip) {
    last_.assign(rgb, rgb + n);
    if (frames_ % stride_ == 0) {
      last_kept_ = frames_;
      kept_.emplace_back(rgb, rgb + n);
      if (kept_.size() >= static_cast<size_t>(2 * strip_)) {  // keep every other one, twice the stride
        std::vector<std::vector<uint8_t>> half;
        for (size_t i = 0; i < kept_.size(); i += 2) half.push_back(std::move(kept_[i]));
        kept_ = std::move(half);
        stride_ *= 2;
      }
    }
    ++frames_;
    return;
  }
  if (std::fwrite(rgb, 1, n, pipe_) != n) {
    finishFfmpeg();  // throws with ffmpeg's reason
    throw std::runtime_error("writing a frame to ffmpeg failed");
  }
  ++frames_;
}

size_t VideoWriter::framesInFile() const {
  if (kind_ != VideoKind::kPngStrip) return frames_;
  return std::min(kept_.size(), static_cast<size_t>(strip_));
}

void VideoWriter::finishFfmpeg() {
  if (!pipe_) return;
  const int status = ::pclose(pipe_);
  pipe_ = nullptr;
  if (status != 0) {
    const std::string why = tail(log_);
    abandon();
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
      throw std::runtime_error("ffmpeg is not installed: apt-get install ffmpeg");
    throw std::runtime_error("ffmpeg failed writing " + path_ + (why.empty() ? std::string() : ": " + why));
  }
}

void VideoWriter::close() {
  if (closed_) return;
  if (frames_ == 0) {
    abandon();
    throw std::runtime_error("no frames to write to " + path_);
  }
  if (kind_ == VideoKind::kPngStrip) {
    // evenly spaced over the kept frames, ending with the last frame, side by side
    if (last_kept_ != frames_ - 1) kept_.push_back(last_);
    const size_t k = framesInFile();
    const size_t row = static_cast<size_t>(width_) * 3;
    std::vector<uint8_t> strip(row * k * height_);
    for (size_t j = 0; j < k; ++j) {
      const size_t src = k == 1 ? 0 : (j * (kept_.size() - 1)) / (k - 1);
      for (int y = 0; y < height_; ++y) {
        std::memcpy(strip.data() + y * row * k + j * row, kept_[src].data() + y * row, row);
      }
    }
    start(width_ * static_cast<int>(k), height_, 1.0);
    if (std::fwrite(strip.data(), 1, strip.size(), pipe_) != strip.size()) {
      finishFfmpeg();
      throw std::runtime_error("writing the strip to ffmpeg failed");
    }
  }
  finishFfmpeg();
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    abandon();
    throw std::runtime_error("cannot move the finished video to " + path_ + ": " + why);
  }
  std::remove(log_.c_str());
  closed_ = true;
}

void VideoWriter::abandon() {
  if (pipe_) {
    ::pclose(pipe_);
    pipe_ = nullptr;
  }
  std::remove(tmp_.c_str());
  std::remove(log_.c_str());
  closed_ = true;
}

VideoWriter::~VideoWriter() {
  if (!closed_) abandon();
}

}  // namespace cemsac::render
