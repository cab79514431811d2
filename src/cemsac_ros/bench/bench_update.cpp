// bench_update: the cost of one SAC update (batch 256, 256-256, both critics + actor + targets
// + Adam) at the Hopper, HalfCheetah, Ant and Humanoid sizes with 1 and 2 threads, next to the
// machine's float32 GEMM peak measured in the same run; TD3 critic/actor updates; the replay
// buffer's sampling cost. With --torch it also runs the PyTorch peer in the same run and prints
// the ratios and whether each goal was met.
//
//   rosrun cemsac_ros bench_update [--torch | --torch-runsh] [--reps R] [--seconds S]
//                                  [--replay-capacity N] [--torch-script PATH] [--no-td3] [--no-replay]
//                                  [--tasks T,..] [--threads 1,2] [--backends openblas/fp32,..] [--no-peaks]
//
// Timing: a monotonic clock; each case warms up (30 updates), then R repetitions, each running
// batches of 10 updates until S seconds have passed; the printed ms is the median repetition.
// Batches are pre-generated random tensors, as in the peer; replay sampling is not part of an
// update (it has its own line). The peak is the best of several 1024^3 sgemm calls on 1 or 2
// OpenBLAS threads; for the updates OpenBLAS is pinned to 1 thread (the core's own threads split
// the work).
//
// --torch (side by side, interleaved): for every case and each of R rounds, one peak
// measurement, one fresh process of the peer (shared/bench/sac_torch/sac_update.py, run exactly as its
// run.sh runs it: OPENBLAS_NUM_THREADS=1 for one thread; OMP_WAIT_POLICY=PASSIVE and
// OPENBLAS_NUM_THREADS=2 for its best two-thread setting; SECS seconds, default 1.0) and one
// repetition of ours; every figure is the median over the rounds. The machine is shared: pairing
// the two sides round by round keeps a change of load from favouring either. --torch-runsh
// instead runs run.sh once after our pass (ROUNDS/SECS as run.sh reads them).
// Backends (nn/gemm/backend.hpp): every SAC case runs on openblas fp32, onednn fp32 and onednn
// bf16, one line each (backend=, precision=); the oneDNN f32 and bf16 1024^3 matmul peaks of the
// same run are printed as yardsticks next to OpenBLAS's. --torch also runs the peer with bf16
// autocast (its --bf16, as run.sh with BF16=1), the fair peer of our bf16, where the CPU has
// AVX512_BF16 (elsewhere the peer's bf16 is emulated and neither it nor a bf16 ratio is shown).
// Every figure line names the CPU by family and AVX-512 flags (util/cpu.hpp's label: family 25
// came with and without AVX-512). Only the backends asked for are checked at start; one this
// machine cannot run (bf16 without AVX-512) is skipped with a line saying why, as is its peak.
// --tasks Hopper,Ant limits the sizes,
// --threads 1 the thread counts, --backends onednn/bf16 the backends; --no-peaks skips the
// yardsticks. With them one case runs alone for as long as --seconds says: the way to profile
// one update, e.g. perf record -g -- bench_update --tasks Humanoid --threads 1 --backends
// onednn/bf16 --no-peaks --no-td3 --no-replay --reps 1 --seconds 20.
// bf16_convert: the fp32 -> bf16 rounding of 65,536 values in its generic and AVX-512 builds.
// The BLAS kernel family is printed; OPENBLAS_CORETYPE (set before the process starts) selects
// it and the peer inherits it, so both sides always run the same kernels.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/nn/gemm/bf16.hpp"
#include "cemsac/nn/gemm/onednn.hpp"

#include "cemsac/rl/replay_buffer.hpp"
#include "cemsac/rl/sac.hpp"
#include "cemsac/rl/td3.hpp"
#include "cemsac/util/blas.hpp"
#include "cemsac/util/cpu.hpp"
#include "flop_count.hpp"

#ifndef CEMSAC_DEFAULT_TORCH_SCRIPT
#define CEMSAC_DEFAULT_TORCH_SCRIPT "../shared/bench/sac_torch/run.sh"
#endif

namespace {

using Clock = std::chrono::steady_clock;
using cemsac::Rng;
namespace rl = cemsac::rl;

struct Task {
  const char* name;  // as the PyTorch peer names it
  int obs, act;
  double bound;
};
const Task kTasks[] = {
    {"Hopper", 11, 3, 1.0}, {"HalfCheetah", 17, 6, 1.0}, {"Ant", 111, 8, 1.0}, {"Humanoid", 376, 17, 0.4}};

struct Options {
  bool torch = false, torch_runsh = false, td3 = true, replay = true;
  std::string tasks;  // comma-separated names; empty = all four
  std::vector<int> threads{1, 2};
  std::string backends;  // comma-separated backend/precision pairs; empty = all three
  bool peaks = true;
  int reps = 5;
  double seconds = 0.5;
  long replay_capacity = 1000000;
  std::string torch_script;
};

struct Timing {
  double median_ms = 0, min_ms = 0;
  std::vector<double> reps_ms;
};

Timing summarize(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms.front(), ms};
}

double loadAverage() {
  double l = -1;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
  }
  return l;
}

// Runs f() (one update) in batches of 10 until `seconds` pass, `reps` times.
template <class F>
Timing timeIt(F&& f, const Options& o, int warmup = 30) {
  for (int i = 0; i < warmup; ++i) f();
  std::vector<double> ms;
  for (int r = 0; r < o.reps; ++r) {
    long n = 0;
    const auto t0 = Clock::now();
    double t = 0;
    do {
      for (int i = 0; i < 10; ++i) f();
      n += 10;
      t = std::chrono::duration<double>(Clock::now() - t0).count();
    } while (t < o.seconds);
    ms.push_back(1e3 * t / n);
  }
  return summarize(ms);
}

rl::Batch randomBatch(int n, const Task& t, uint64_t seed) {
  rl::Batch b(n, t.obs, t.act);
  b.size = n;
  Rng rng(seed);
  for (auto& v : b.obs) v = static_cast<float>(rng.normal());
  for (auto& v : b.next_obs) v = static_cast<float>(rng.normal());
  for (auto& v : b.act) v = static_cast<float>(rng.uniform(-t.bound, t.bound));
  for (auto& v : b.reward) v = static_cast<float>(rng.normal());
  for (int i = 0; i < n; ++i) b.terminated[i] = rng.uniform() < 0.01 ? 1.0f : 0.0f;
  return b;
}

// Peak float32 GEMM rate: best of several runs of one 1024^3 sgemm on `threads` OpenBLAS threads.
double peakGflops(int threads, int runs = 7) {
  const int n = 1024;
  std::vector<float> a(n * n), b(n * n), c(n * n);
  Rng rng(1);
  for (auto& v : a) v = static_cast<float>(rng.uniform(-1, 1));
  for (auto& v : b) v = static_cast<float>(rng.uniform(-1, 1));
  cemsac::util::blas::setThreads(threads);
  double best = 0;
  for (int r = 0; r < runs; ++r) {
    const int it = 10;
    const auto t0 = Clock::now();
    for (int i = 0; i < it; ++i) {
      cemsac::util::blas::gemm<float>(cemsac::util::blas::Trans::kNo, cemsac::util::blas::Trans::kNo, n, n, n, 1.0f,
                                      a.data(), n, b.data(), n, 0.0f, c.data(), n);
    }
    const double t = std::chrono::duration<double>(Clock::now() - t0).count() / it;
    best = std::max(best, 2.0 * n * n * n / t / 1e9);
  }
  cemsac::util::blas::setThreads(1);
  return best;
}

// The backends every SAC case runs on.
struct Backend {
  const char* backend;
  const char* precision;
};
const Backend kBackends[] = {{"openblas", "fp32"}, {"onednn", "fp32"}, {"onednn", "bf16"}};

cemsac::nn::GemmConfig gemmOf(const Backend& b, int threads) {
  cemsac::nn::GemmConfig g;
  g.backend = b.backend;  // resolve() refuses a name the registry does not hold
  g.precision = cemsac::nn::precisionFromString(b.precision);
  g.threads = threads;
  return g;
}

// oneDNN's 1024^3 matmul peak on `threads` threads, each running its own single-threaded matmul
// (as the update's threads do); the sum of their rates.
double oneDnnPeak(bool bf16, int threads) {
  std::vector<double> r(threads);
  std::vector<std::thread> ts;
  for (int i = 0; i < threads; ++i) ts.emplace_back([&, i] { r[i] = cemsac::nn::oneDnnPeakGflops(bf16, 1024, 10); });
  for (auto& t : ts) t.join();
  double sum = 0;
  for (double v : r) sum += v;
  return sum;
}

// Microseconds per fp32 -> bf16 conversion of n values (a 256 x 256 layer's weights: each bf16
// forward converts its layers' weights and inputs), generic or AVX-512 build: the best of 7.
double bf16ConvertUs(bool vectorised, size_t n) {
  std::vector<float> src(n);
  for (size_t i = 0; i < n; ++i) src[i] = static_cast<float>(i % 97) * 0.013f - 0.6f;
  std::vector<uint16_t> dst(n);
  const int calls = 2000;
  double best = 1e30;
  for (int rep = 0; rep < 7; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int c = 0; c < calls; ++c) cemsac::nn::roundToBf16(src.data(), dst.data(), n, vectorised);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  if (dst[n / 2] == 0xffff) std::printf("#\n");  // keeps the conversions observable
  return best / calls * 1e6;
}

// Times SAC updates at one size, thread count and backend; appends the repetitions to reps.
void sacTime(const Task& t, int threads, const Backend& be, const Options& o, std::vector<double>& reps) {
  rl::SacConfig c;
  c.threads = threads;
  c.gemm = gemmOf(be, threads);
  Rng init = Rng::stream(1, "bench_init");
  rl::Sac sac(t.obs, rl::ActionBox::symmetric(t.act, t.bound), c, init);
  std::vector<rl::Batch> batches;
  for (int i = 0; i < 8; ++i) batches.push_back(randomBatch(c.batch_size, t, 100 + i));
  Rng noise = Rng::stream(1, "bench_noise");
  int k = 0;
  // the first update of these networks on its own: where a kernel path builds its code on first
  // use (oneDNN's gemm:jit on AVX2), that one-time cost shows here and not in the median
  const auto f0 = Clock::now();
  sac.update(batches[k++ % 8].view(), noise);
  const double first_ms = 1e3 * std::chrono::duration<double>(Clock::now() - f0).count();
  const Timing tm = timeIt([&] { sac.update(batches[k++ % 8].view(), noise); }, o);
  reps.insert(reps.end(), tm.reps_ms.begin(), tm.reps_ms.end());
  std::printf(
      "# sac_update obs=%d act=%d threads=%d backend=%s precision=%s pass_median_ms=%.3f pass_min_ms=%.3f "
      "first_update_ms=%.3f load=%.2f\n",
      t.obs, t.act, threads, be.backend, be.precision, tm.median_ms, tm.min_ms, first_ms, loadAverage());
  std::fflush(stdout);
}

void td3Ms(const Task& t, int threads, const Options& o) {
  rl::Td3Config c;
  c.threads = threads;
  Rng init = Rng::stream(1, "bench_init");
  rl::Td3 td3(t.obs, rl::ActionBox::symmetric(t.act, t.bound), c, init);
  std::vector<rl::Batch> batches;
  for (int i = 0; i < 8; ++i) batches.push_back(randomBatch(c.batch_size, t, 200 + i));
  Rng noise = Rng::stream(1, "bench_noise");
  int k = 0;
  const Timing tc = timeIt([&] { td3.updateCritic(batches[k++ % 8].view(), noise); }, o);
  const Timing ta = timeIt([&] { td3.updateActor(batches[k++ % 8].view()); }, o);
  const double fc = cemsac::bench::td3CriticFlops(t.obs, t.act, c.hidden, c.batch_size);
  const double fa = cemsac::bench::td3ActorFlops(t.obs, t.act, c.hidden, c.batch_size);
  std::printf("td3_critic_update obs=%d act=%d batch=%d threads=%d ms=%.3f gflops=%.1f\n", t.obs, t.act, c.batch_size,
              threads, tc.median_ms, fc / (tc.median_ms * 1e6));
  std::printf("td3_actor_update obs=%d act=%d batch=%d threads=%d ms=%.3f gflops=%.1f\n", t.obs, t.act, c.batch_size,
              threads, ta.median_ms, fa / (ta.median_ms * 1e6));
  std::fflush(stdout);
}

void replayUs(const Task& t, const Options& o, double sac1_ms, double sac2_ms) {
  rl::ReplayBuffer buf(t.obs, t.act, rl::ReplayConfig{o.replay_capacity});
  std::vector<double> obs(t.obs), next(t.obs), act(t.act);
  Rng rng(3);
  for (auto& v : obs) v = rng.normal();
  for (auto& v : act) v = rng.uniform(-t.bound, t.bound);
  const auto f0 = Clock::now();
  for (long i = 0; i < o.replay_capacity; ++i) {
    obs[i % t.obs] += 1e-3;  // every transition differs a little; pages are all touched
    next[i % t.obs] = obs[i % t.obs];
    buf.add(obs.data(), act.data(), 0.5, next.data(), i % 1000 == 999, false);
  }
  const double fill_s = std::chrono::duration<double>(Clock::now() - f0).count();
  rl::Batch b(256, t.obs, t.act);
  Rng srng(4);
  Options so = o;
  so.seconds = std::min(o.seconds, 0.3);
  const Timing tm = timeIt([&] { buf.sample(srng, 256, b); }, so, 100);
  const double us = tm.median_ms * 1e3;
  std::printf(
      "replay_sample obs=%d act=%d batch=256 size=%ld us=%.1f fraction_of_update_threads1=%.2f%% "
      "fraction_of_update_threads2=%.2f%%\n",
      t.obs, t.act, buf.size(), us, 100 * us / (sac1_ms * 1e3), 100 * us / (sac2_ms * 1e3));
  std::printf("# replay obs=%d act=%d memory_mb=%.0f fill_s=%.2f\n", t.obs, t.act,
              rl::ReplayBuffer::bytesPerTransition(t.obs, t.act) * double(buf.size()) / 1e6, fill_s);
  std::fflush(stdout);
}

std::string dirOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

// One fresh process of the peer for one task and thread setting, as run.sh runs it; returns its
// ms per update, or a negative value on failure.
double torchOnce(const Options& o, const Task& t, int threads, bool bf16 = false) {
  const char* secs = std::getenv("SECS") ? std::getenv("SECS") : "1.0";
  const std::string env = threads == 1 ? "OPENBLAS_NUM_THREADS=1" : "OMP_WAIT_POLICY=PASSIVE OPENBLAS_NUM_THREADS=2";
  const std::string cmd =
      "cd '" + dirOf(o.torch_script) + "' && " + env + " /usr/bin/python3 sac_update.py --threads " +
      std::to_string(threads) + " --seconds " + secs + " --envs " + t.name +
      (bf16 ? " --bf16 --tag torch-bf16-threads" : " --tag torch-threads") + std::to_string(threads) + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char line[512];
  double ms = -1;
  while (std::fgets(line, sizeof line, p)) {
    char tag[64], task[64];
    double v = 0;
    if (std::sscanf(line, "%63s %63s %lf", tag, task, &v) == 3) ms = v;
  }
  if (pclose(p) != 0) return -1;
  return ms;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Runs the PyTorch peer; returns "torch-threads<T> <Task>" -> median ms.
std::map<std::string, double> runTorch(const Options& o) {
  std::map<std::string, double> r;
  const std::string cmd = "bash '" + o.torch_script + "' 2>/dev/null";
  std::printf("# running the PyTorch peer: %s (ROUNDS=%s SECS=%s)\n", cmd.c_str(),
              std::getenv("ROUNDS") ? std::getenv("ROUNDS") : "5", std::getenv("SECS") ? std::getenv("SECS") : "1.0");
  std::fflush(stdout);
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    std::printf("# could not start %s\n", o.torch_script.c_str());
    return r;
  }
  char line[512];
  while (std::fgets(line, sizeof line, p)) {
    char tag[64], task[64];
    double ms = 0;
    if (std::sscanf(line, "%63s %63s median_ms=%lf", tag, task, &ms) == 3) {
      r[std::string(tag) + " " + task] = ms;
    }
  }
  const int rc = pclose(p);
  if (rc != 0) std::printf("# the PyTorch peer exited with status %d (is python3-torch installed?)\n", rc);
  return r;
}

void usage() {
  std::printf(
      "usage: bench_update [--torch | --torch-runsh] [--torch-script PATH] [--reps R] [--seconds S]\n"
      "                    [--replay-capacity N] [--no-td3] [--no-replay] [--tasks Hopper,HalfCheetah,Ant,Humanoid]\n"
      "                    [--threads 1,2] [--backends openblas/fp32,onednn/fp32,onednn/bf16] [--no-peaks]\n");
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  o.torch_script =
      std::getenv("CEMSAC_TORCH_SCRIPT") ? std::getenv("CEMSAC_TORCH_SCRIPT") : CEMSAC_DEFAULT_TORCH_SCRIPT;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--torch")
      o.torch = true;
    else if (a == "--torch-runsh")
      o.torch_runsh = true;
    else if (a == "--torch-script")
      o.torch_script = next();
    else if (a == "--reps")
      o.reps = std::max(1, std::atoi(next()));
    else if (a == "--seconds")
      o.seconds = std::atof(next());
    else if (a == "--replay-capacity")
      o.replay_capacity = std::max(1L, std::atol(next()));
    else if (a == "--no-td3")
      o.td3 = false;
    else if (a == "--no-replay")
      o.replay = false;
    else if (a == "--tasks")
      o.tasks = next();
    else if (a == "--threads") {
      o.threads.clear();
      const std::string list = next();
      for (const std::string& v : {std::string("1"), std::string("2")}) {
        if (("," + list + ",").find("," + v + ",") != std::string::npos) o.threads.push_back(std::stoi(v));
      }
      if (o.threads.empty()) {
        std::printf("# --threads %s names neither 1 nor 2\n", list.c_str());
        return 2;
      }
    } else if (a == "--backends")
      o.backends = next();
    else if (a == "--no-peaks")
      o.peaks = false;
    else {
      usage();
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  const cemsac::util::CpuFeatures& cpu = cemsac::util::cpu();
  // every figure line ends with the CPU's label: family, AVX-512 flags, oneDNN's ISA (and limit)
  const std::string label = cemsac::util::cpuLabel();
  const char* F = label.c_str();
  std::printf(
      "# bench_update: openblas_core=%s (OPENBLAS_CORETYPE=%s) %s reps=%d seconds=%.2f load=%.2f\n# cpu: %s; %s\n",
      cemsac::util::blas::coreName(), std::getenv("OPENBLAS_CORETYPE") ? std::getenv("OPENBLAS_CORETYPE") : "unset", F,
      o.reps, o.seconds, loadAverage(), cemsac::util::cpuDescription().c_str(),
      cemsac::nn::autoBackendReason().c_str());
  const bool bf16_ok = cemsac::nn::bf16Unavailable().empty();
  // the peer's bf16 autocast is emulated without AVX512_BF16 (Hopper 293 ms against 13.7 fp32 on
  // an AVX2-only VM): it runs, and bf16 ratios are printed, only where the CPU has the instructions
  const bool bf16_native = cpu.avx512_bf16 && cpu.onednn_avx512_bf16;
  if ((o.torch || o.torch_runsh) && !bf16_native) {
    std::printf("# bf16 ratios against the peer are reported only where the CPU has AVX512_BF16 (%s)\n", F);
  }
  std::vector<Task> tasks;
  for (const Task& t : kTasks) {
    if (o.tasks.empty() || ("," + o.tasks + ",").find("," + std::string(t.name) + ",") != std::string::npos) {
      tasks.push_back(t);
    }
  }
  if (tasks.empty()) {
    std::printf("# --tasks %s names none of Hopper, HalfCheetah, Ant, Humanoid\n", o.tasks.c_str());
    return 2;
  }
  std::vector<Backend> backends;
  bool named = false;
  for (const Backend& be : kBackends) {
    const std::string name = std::string(be.backend) + "/" + be.precision;
    if (!o.backends.empty() && ("," + o.backends + ",").find("," + name + ",") == std::string::npos) continue;
    named = true;
    // only the backends asked for are checked; one this machine cannot run is skipped, saying why
    const std::string problem = cemsac::nn::gemmSelfCheck(gemmOf(be, 1));
    if (problem.empty()) {
      backends.push_back(be);
    } else {
      std::printf("# skipped backend=%s precision=%s: %s\n", be.backend, be.precision, problem.c_str());
    }
  }
  if (!named) {
    std::printf("# --backends %s names none of openblas/fp32, onednn/fp32, onednn/bf16\n", o.backends.c_str());
    return 2;
  }
  if (backends.empty()) {
    std::printf("# none of the backends asked for runs on this machine (above)\n");
    return 1;
  }
  double peak1 = 0, peak2 = 0;
  if (o.peaks) {
    peak1 = peakGflops(1);
    peak2 = peakGflops(2);
    std::printf("peak_sgemm n=1024 threads=1 gflops=%.1f %s\n", peak1, F);
    std::printf("peak_sgemm n=1024 threads=2 gflops=%.1f %s\n", peak2, F);
    for (int threads : {1, 2}) {
      std::printf("peak_onednn precision=fp32 n=1024 threads=%d gflops=%.1f %s\n", threads, oneDnnPeak(false, threads),
                  F);
      if (bf16_ok) {
        std::printf("peak_onednn precision=bf16 n=1024 threads=%d gflops=%.1f %s\n", threads, oneDnnPeak(true, threads),
                    F);
      }
    }
    if (!bf16_ok) std::printf("# skipped peak_onednn precision=bf16: %s\n", cemsac::nn::bf16Unavailable().c_str());
    {
      const size_t n = 256 * 256;
      const double generic = bf16ConvertUs(false, n), vec = bf16ConvertUs(true, n);
      if (cemsac::util::useAvx512()) {
        std::printf("bf16_convert n=%zu generic_us=%.2f vectorised_us=%.2f speedup=%.2f %s\n", n, generic, vec,
                    generic / vec, F);
      } else {
        std::printf("bf16_convert n=%zu generic_us=%.2f %s\n# bf16_convert: no AVX-512 build here (%s)\n", n, generic,
                    F, cpu.avx512f ? "the ISA limit rules it out" : "this CPU lacks AVX-512");
      }
    }
    std::fflush(stdout);
  }
  std::map<std::string, std::vector<double>> reps;
  std::map<std::string, double> torch, peak;
  auto key = [](const Task& t, int threads, const Backend& b) {
    return std::string(t.name) + "/" + std::to_string(threads) + "/" + b.backend + "/" + b.precision;
  };
  const Backend& blas = kBackends[0];
  if (o.torch) {
    // interleaved, round by round: the peak, the peer (fp32, bf16), ours on each backend
    for (const Task& t : tasks) {
      for (int threads : o.threads) {
        std::vector<std::unique_ptr<rl::Sac>> sacs;
        rl::SacConfig c;
        c.threads = threads;
        for (const Backend& be : backends) {
          Rng init = Rng::stream(1, "bench_init");
          c.gemm = gemmOf(be, threads);
          sacs.push_back(std::make_unique<rl::Sac>(t.obs, rl::ActionBox::symmetric(t.act, t.bound), c, init));
        }
        std::vector<rl::Batch> batches;
        for (int i = 0; i < 8; ++i) batches.push_back(randomBatch(c.batch_size, t, 100 + i));
        Rng noise = Rng::stream(1, "bench_noise");
        int k = 0;
        std::vector<double> tms, tbs, pk;
        Options single = o;
        single.reps = 1;
        for (int r = 0; r < o.reps; ++r) {
          // the peak first: OpenBLAS's own threads spin for a while after it, and the peer's
          // interpreter start-up, not our timing, absorbs that
          pk.push_back(peakGflops(threads, 3));
          const double tt = torchOnce(o, t, threads), tb = bf16_native ? torchOnce(o, t, threads, true) : -1;
          if (tt > 0) tms.push_back(tt);
          if (tb > 0) tbs.push_back(tb);
          for (size_t b = 0; b < sacs.size(); ++b) {
            rl::Sac& sac = *sacs[b];
            const Timing tm = timeIt([&] { sac.update(batches[k++ % 8].view(), noise); }, single, r == 0 ? 30 : 10);
            reps[key(t, threads, backends[b])].push_back(tm.median_ms);
            std::printf(
                "# round %d %s threads=%d backend=%s precision=%s ours_ms=%.3f torch_ms=%.3f torch_bf16_ms=%.3f "
                "peak_gflops=%.1f load=%.2f\n",
                r, t.name, threads, backends[b].backend, backends[b].precision, tm.median_ms, tt, tb, pk.back(),
                loadAverage());
            std::fflush(stdout);
          }
        }
        if (!tms.empty()) torch["torch-threads" + std::to_string(threads) + " " + t.name] = median(tms);
        if (!tbs.empty()) torch["torch-bf16-threads" + std::to_string(threads) + " " + t.name] = median(tbs);
        peak[std::string(t.name) + "/" + std::to_string(threads)] = median(pk);
      }
    }
  } else {
    for (const Task& t : tasks) {
      for (int threads : o.threads) {
        for (const Backend& be : backends) sacTime(t, threads, be, o, reps[key(t, threads, be)]);
        peak[std::string(t.name) + "/" + std::to_string(threads)] = threads == 1 ? peak1 : peak2;
      }
    }
    if (o.torch_runsh) torch = runTorch(o);
  }
  std::map<std::string, double> ours;
  for (const Task& t : tasks) {
    for (int threads : o.threads) {
      for (const Backend& be : backends) {
        const Timing tm = summarize(reps[key(t, threads, be)]);
        const double flops = cemsac::bench::sacUpdateFlops(t.obs, t.act, {256, 256}, 256);
        std::printf(
            "sac_update obs=%d act=%d batch=256 threads=%d backend=%s precision=%s ms=%.3f gflops=%.1f "
            "peak_gflops=%.1f %s\n",
            t.obs, t.act, threads, be.backend, be.precision, tm.median_ms, flops / (tm.median_ms * 1e6),
            peak[std::string(t.name) + "/" + std::to_string(threads)], F);
        ours[key(t, threads, be)] = tm.median_ms;
      }
    }
  }
  std::fflush(stdout);
  if (o.td3) {
    for (const Task& t : tasks) {
      for (int threads : o.threads) td3Ms(t, threads, o);
    }
  }
  if (o.replay && ours.count(key(tasks[0], 1, blas)) && ours.count(key(tasks[0], 2, blas))) {
    for (const Task& t : tasks) replayUs(t, o, ours[key(t, 1, blas)], ours[key(t, 2, blas)]);
  } else if (o.replay) {
    std::printf("# replay_sample needs openblas/fp32 on 1 and 2 threads (its fractions): skipped\n");
  }
  std::printf("# load average at the end: %.2f\n", loadAverage());
  if (!o.torch && !o.torch_runsh) return 0;
  for (const auto& kv : torch) std::printf("torch %s median_ms=%.4f %s\n", kv.first.c_str(), kv.second, F);

  // issue 12's goals (Zen 5), for every size: 1 thread onednn fp32 >= 2.4x the peer's fp32;
  // 1 thread bf16 >= 3.8x the peer's fp32 and >= 3x its bf16; 2 threads onednn fp32 >= 4.2x the
  // peer's best 2-thread setting. On Zen 4 (family 25) the goal is bf16 >= 2.5x the peer's fp32.
  bool all = !torch.empty();
  auto goal = [&](const Task& t, int threads, const Backend& be, const char* peer, double need) {
    if (!ours.count(key(t, threads, be))) return;  // a case --threads / --backends left out
    const auto it = torch.find(std::string(peer) + std::to_string(threads) + " " + t.name);
    if (it == torch.end()) {
      std::printf("# no %s figure for %s threads=%d\n", peer, t.name, threads);
      all = false;
      return;
    }
    const double mine = ours[key(t, threads, be)], speedup = it->second / mine;
    const bool met = speedup >= need;
    all = all && met;
    std::printf(
        "goal obs=%d act=%d threads=%d backend=%s precision=%s vs=%s%d torch_ms=%.3f ours_ms=%.3f need=%.1fx "
        "got=%.2fx met=%s %s\n",
        t.obs, t.act, threads, be.backend, be.precision, peer, threads, it->second, mine, need, speedup,
        met ? "yes" : "no", F);
  };
  for (const Task& t : tasks) {
    for (int threads : o.threads) {
      for (const Backend& be : backends) {
        if (std::strcmp(be.precision, "bf16") == 0 && !bf16_native) continue;
        const auto it = torch.find("torch-threads" + std::to_string(threads) + " " + t.name);
        if (it != torch.end()) {
          std::printf(
              "ratio obs=%d act=%d threads=%d backend=%s precision=%s torch_ms=%.3f ours_ms=%.3f speedup=%.2f\n", t.obs,
              t.act, threads, be.backend, be.precision, it->second, ours[key(t, threads, be)],
              it->second / ours[key(t, threads, be)]);
        }
      }
    }
    if (!cpu.onednn_avx512 || !bf16_native) {
      // issue 12's goals were set for Zen 4 and Zen 5 with AVX-512 and AVX512_BF16
      if (&t == &tasks[0]) std::printf("# no speed goals are set for this CPU class (%s): ratios only\n", F);
      all = false;
    } else if (cpu.family == 25) {
      goal(t, 1, kBackends[2], "torch-threads", 2.5);
    } else {
      goal(t, 1, kBackends[1], "torch-threads", 2.4);
      goal(t, 1, kBackends[2], "torch-threads", 3.8);
      goal(t, 1, kBackends[2], "torch-bf16-threads", 3.0);
      goal(t, 2, kBackends[1], "torch-threads", 4.2);
    }
  }
  std::printf("goals %s\n", !cpu.onednn_avx512 || !bf16_native ? "none_for_this_cpu" : all ? "all_met" : "not_all_met");
  return 0;
}
