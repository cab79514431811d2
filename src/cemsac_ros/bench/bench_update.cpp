// bench_update: the cost of one SAC update (batch 256, 256-256, both critics + actor + targets
// + Adam) at the Hopper, HalfCheetah, Ant and Humanoid sizes with 1 and 2 threads, next to the
// machine's float32 GEMM peak measured in the same run; TD3 critic/actor updates; the replay
// buffer's sampling cost. With --torch it also runs the PyTorch peer in the same run and prints
// the ratios and whether each goal was met.
//
//   rosrun cemsac_ros bench_update [--torch | --torch-runsh] [--reps R] [--seconds S]
//                                  [--replay-capacity N] [--torch-script PATH] [--no-td3] [--no-replay]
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
// The BLAS kernel family is printed; OPENBLAS_CORETYPE (set before the process starts) selects
// it and the peer inherits it, so both sides always run the same kernels.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "cemsac/rl/replay_buffer.hpp"
#include "cemsac/rl/sac.hpp"
#include "cemsac/rl/td3.hpp"
#include "cemsac/util/blas.hpp"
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
const Task kTasks[] = {{"Hopper", 11, 3, 1.0}, {"HalfCheetah", 17, 6, 1.0}, {"Ant", 111, 8, 1.0}, {"Humanoid", 376, 17, 0.4}};

struct Options {
  bool torch = false, torch_runsh = false, td3 = true, replay = true;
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
  cemsac::blas::setThreads(threads);
  double best = 0;
  for (int r = 0; r < runs; ++r) {
    const int it = 10;
    const auto t0 = Clock::now();
    for (int i = 0; i < it; ++i) {
      cemsac::blas::gemm<float>(cemsac::blas::Trans::kNo, cemsac::blas::Trans::kNo, n, n, n, 1.0f, a.data(), n,
                                b.data(), n, 0.0f, c.data(), n);
    }
    const double t = std::chrono::duration<double>(Clock::now() - t0).count() / it;
    best = std::max(best, 2.0 * n * n * n / t / 1e9);
  }
  cemsac::blas::setThreads(1);
  return best;
}

// Times SAC updates at one size and thread count; appends the repetitions to reps.
void sacTime(const Task& t, int threads, const Options& o, std::vector<double>& reps) {
  rl::SacConfig c;
  c.threads = threads;
  Rng init = Rng::stream(1, "bench_init");
  rl::Sac sac(t.obs, rl::ActionBox::symmetric(t.act, t.bound), c, init);
  std::vector<rl::Batch> batches;
  for (int i = 0; i < 8; ++i) batches.push_back(randomBatch(c.batch_size, t, 100 + i));
  Rng noise = Rng::stream(1, "bench_noise");
  int k = 0;
  const Timing tm = timeIt([&] { sac.update(batches[k++ % 8].view(), noise); }, o);
  reps.insert(reps.end(), tm.reps_ms.begin(), tm.reps_ms.end());
  std::printf("# sac_update obs=%d act=%d threads=%d pass_median_ms=%.3f pass_min_ms=%.3f load=%.2f\n", t.obs, t.act,
              threads, tm.median_ms, tm.min_ms, loadAverage());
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
  std::printf("replay_sample obs=%d act=%d batch=256 size=%ld us=%.1f fraction_of_update_threads1=%.2f%% "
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
double torchOnce(const Options& o, const Task& t, int threads) {
  const char* secs = std::getenv("SECS") ? std::getenv("SECS") : "1.0";
  const std::string env = threads == 1 ? "OPENBLAS_NUM_THREADS=1" : "OMP_WAIT_POLICY=PASSIVE OPENBLAS_NUM_THREADS=2";
  const std::string cmd = "cd '" + dirOf(o.torch_script) + "' && " + env + " /usr/bin/python3 sac_update.py --threads " +
                          std::to_string(threads) + " --seconds " + secs + " --envs " + t.name +
                          " --tag torch-threads" + std::to_string(threads) + " 2>/dev/null";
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
      "                    [--replay-capacity N] [--no-td3] [--no-replay]\n");
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  o.torch_script = std::getenv("CEMSAC_TORCH_SCRIPT") ? std::getenv("CEMSAC_TORCH_SCRIPT") : CEMSAC_DEFAULT_TORCH_SCRIPT;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--torch") o.torch = true;
    else if (a == "--torch-runsh") o.torch_runsh = true;
    else if (a == "--torch-script") o.torch_script = next();
    else if (a == "--reps") o.reps = std::max(1, std::atoi(next()));
    else if (a == "--seconds") o.seconds = std::atof(next());
    else if (a == "--replay-capacity") o.replay_capacity = std::max(1L, std::atol(next()));
    else if (a == "--no-td3") o.td3 = false;
    else if (a == "--no-replay") o.replay = false;
    else {
      usage();
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  std::printf("# bench_update: openblas_core=%s (OPENBLAS_CORETYPE=%s) reps=%d seconds=%.2f load=%.2f\n",
              cemsac::blas::coreName(), std::getenv("OPENBLAS_CORETYPE") ? std::getenv("OPENBLAS_CORETYPE") : "unset",
              o.reps, o.seconds, loadAverage());
  const double peak1 = peakGflops(1), peak2 = peakGflops(2);
  std::printf("peak_sgemm n=1024 threads=1 gflops=%.1f\n", peak1);
  std::printf("peak_sgemm n=1024 threads=2 gflops=%.1f\n", peak2);
  std::fflush(stdout);

  std::map<std::string, std::vector<double>> reps;
  std::map<std::string, double> torch, peak;
  auto key = [](const Task& t, int threads) { return std::string(t.name) + "/" + std::to_string(threads); };
  if (o.torch) {
    // interleaved, round by round: ours, the peer, the peak
    for (const Task& t : kTasks) {
      for (int threads : {1, 2}) {
        rl::SacConfig c;
        c.threads = threads;
        Rng init = Rng::stream(1, "bench_init");
        rl::Sac sac(t.obs, rl::ActionBox::symmetric(t.act, t.bound), c, init);
        std::vector<rl::Batch> batches;
        for (int i = 0; i < 8; ++i) batches.push_back(randomBatch(c.batch_size, t, 100 + i));
        Rng noise = Rng::stream(1, "bench_noise");
        int k = 0;
        auto one = [&] { sac.update(batches[k++ % 8].view(), noise); };
        std::vector<double> tms, pk;
        Options single = o;
        single.reps = 1;
        for (int r = 0; r < o.reps; ++r) {
          // the peak first: OpenBLAS's own threads spin for a while after it, and the peer's
          // interpreter start-up, not our timing, absorbs that
          pk.push_back(peakGflops(threads, 3));
          const double tt = torchOnce(o, t, threads);
          if (tt > 0) tms.push_back(tt);
          const Timing tm = timeIt(one, single, r == 0 ? 30 : 10);
          reps[key(t, threads)].push_back(tm.median_ms);
          std::printf("# round %d %s threads=%d ours_ms=%.3f torch_ms=%.3f peak_gflops=%.1f load=%.2f\n", r, t.name,
                      threads, tm.median_ms, tt, pk.back(), loadAverage());
          std::fflush(stdout);
        }
        if (!tms.empty()) torch["torch-threads" + std::to_string(threads) + " " + t.name] = median(tms);
        peak[key(t, threads)] = median(pk);
      }
    }
  } else {
    for (const Task& t : kTasks) {
      for (int threads : {1, 2}) {
        sacTime(t, threads, o, reps[key(t, threads)]);
        peak[key(t, threads)] = threads == 1 ? peak1 : peak2;
      }
    }
    if (o.torch_runsh) torch = runTorch(o);
  }
  std::map<std::string, double> ours;
  for (const Task& t : kTasks) {
    for (int threads : {1, 2}) {
      const Timing tm = summarize(reps[key(t, threads)]);
      const double flops = cemsac::bench::sacUpdateFlops(t.obs, t.act, {256, 256}, 256);
      std::printf("sac_update obs=%d act=%d batch=256 threads=%d ms=%.3f gflops=%.1f peak_gflops=%.1f\n", t.obs, t.act,
                  threads, tm.median_ms, flops / (tm.median_ms * 1e6), peak[key(t, threads)]);
      ours[key(t, threads)] = tm.median_ms;
    }
  }
  std::fflush(stdout);
  if (o.td3) {
    for (const Task& t : kTasks) {
      for (int threads : {1, 2}) td3Ms(t, threads, o);
    }
  }
  if (o.replay) {
    for (const Task& t : kTasks) replayUs(t, o, ours[key(t, 1)], ours[key(t, 2)]);
  }
  std::printf("# load average at the end: %.2f\n", loadAverage());
  if (!o.torch && !o.torch_runsh) return 0;
  for (const auto& kv : torch) std::printf("torch %s median_ms=%.4f\n", kv.first.c_str(), kv.second);

  bool all = !torch.empty();
  for (const Task& t : kTasks) {
    const double flops = cemsac::bench::sacUpdateFlops(t.obs, t.act, {256, 256}, 256);
    for (int threads : {1, 2}) {
      const auto it = torch.find("torch-threads" + std::to_string(threads) + " " + t.name);
      const double mine = ours[key(t, threads)];
      if (it == torch.end()) {
        std::printf("# no torch figure for %s threads=%d\n", t.name, threads);
        all = false;
        continue;
      }
      const double speedup = it->second / mine;
      std::printf("ratio obs=%d act=%d threads=%d torch_ms=%.3f ours_ms=%.3f speedup=%.2f\n", t.obs, t.act, threads,
                  it->second, mine, speedup);
      const double need = threads == 1 ? 1.4 : 2.0;
      const bool met = speedup >= need;
      all = all && met;
      std::printf("goal speedup_vs_torch obs=%d act=%d threads=%d need=%.1fx got=%.2fx met=%s\n", t.obs, t.act, threads,
                  need, speedup, met ? "yes" : "no");
      if (threads == 1) {
        const double frac = flops / (mine * 1e6) / peak[key(t, 1)];
        const bool ok = frac >= 0.75;
        all = all && ok;
        std::printf("goal fraction_of_peak obs=%d act=%d threads=1 need=0.75 got=%.2f met=%s\n", t.obs, t.act, frac,
                    ok ? "yes" : "no");
      }
    }
  }
  std::printf("goals %s\n", all ? "all_met" : "not_all_met");
  return 0;
}
