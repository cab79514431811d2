#include "cemsac/algo/trainer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/checksum.hpp"

namespace cemsac::algo {
namespace {

constexpr const char* kMagic = "CSTRAIN";
// 2: the counters include dropped_transitions, and the replay buffer may live in a log
constexpr uint32_t kVersion = 2;

// Keys that may differ between a checkpoint and the configuration that resumes it.
const std::set<std::string> kResumableKeys = {"budget",        "threads",    "env_timeout",    "checkpoint_replay",
                                              "eval_episodes", "eval_every", "max_generations"};

void writeString(std::ostream& os, const std::string& s) { util::io::writeArray(os, s.data(), s.size()); }
std::string readString(std::istream& is, const std::string& what) {
  const auto v = util::io::readVector<char>(is, 1 << 20, what);
  return std::string(v.begin(), v.end());
}

void writeRng(std::ostream& os, const Rng& r) { util::io::writeArray(os, r.state().data(), 4); }
void readRng(std::istream& is, Rng& r, const std::string& what) {
  Rng::State s;
  util::io::readArray(is, s.data(), 4, what);
  r.setState(s);
}

}  // namespace

Trainer::Trainer(const TrainerConfig& config, Env& env)
    : config_(config),
      env_(env),
      spec_(env.spec()),
      sample_rng_(Rng::stream(config.seed, "minibatch")),
      update_rng_(Rng::stream(config.seed, "update_noise")),
      cem_rng_(Rng::stream(config.seed, "cem")),
      wall_start_(std::chrono::steady_clock::now()),
      collected_(config.seed),
      collector_(env, config.env_timeout, collected_) {
  config_.validate();
  if (spec_.obs_dim < 1 || spec_.act_dim < 1 || spec_.num_slots < 1) {
    throw std::invalid_argument("env " + env.describe() + " reports an empty observation, action or slot set");
  }
  if (config_.usesReplay() && !config_.policy_only) {
    replay_ = std::make_unique<rl::ReplayBuffer>(spec_.obs_dim, spec_.act_dim, config_.replayConfig());
  }
  collector_.setReplay(replay_.get());
}

Trainer::~Trainer() = default;

bool Trainer::done() const {
  if (config_.policy_only) return true;
  if (collected_.total_steps >= config_.budget) return true;
  return config_.max_generations > 0 && generation_ >= config_.max_generations;
}

bool Trainer::budgetCutsGeneration() const { return config_.budget_rule == BudgetRule::kCutGeneration && done(); }

double Trainer::wallTime() const {
  return wall_offset_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
}

void Trainer::checkStop() const { collector_.checkStop(); }

void Trainer::progress(const std::string& phase) {
  if (!observer_) return;
  Progress p;
  p.phase = phase;
  p.generation = generation_;
  p.total_steps = collected_.total_steps;
  p.budget = config_.budget;
  p.updates = updates_;
  observer_->onProgress(p);
}

void Trainer::reportFitness(int index, const std::string& origin, double fitness, int length) {
  best_fitness_ = std::max(best_fitness_, fitness);
  if (!observer_) return;
  FitnessEvent e;
  e.generation = generation_;
  e.index = index;
  e.origin = origin;
  e.fitness = fitness;
  e.episode_length = length;
  e.total_steps = collected_.total_steps;
  observer_->onFitness(e);
}

Trainer::EpisodeResult Trainer::runEpisode(const PolicyFn& policy, const EpisodeOptions& o) {
  return collector_.runEpisode(policy, o);
}

std::vector<Trainer::EpisodeResult> Trainer::runEpisodes(const std::vector<PolicyFn>& policies,
                                                         const EpisodeOptions& o) {
  return collector_.runEpisodes(policies, o);
}

bool Trainer::evaluationDue() const {
  if (config_.eval_every <= 0) return true;
  if (last_eval_steps_ < 0) return true;
  return collected_.total_steps - last_eval_steps_ >= config_.eval_every || done();
}

CurvePoint Trainer::evaluate(const PolicyFn& policy, double cem_std_mean) {
  progress("mean_eval");
  EpisodeOptions o;
  o.kind = "eval";
  o.count = false;
  o.store = false;
  const std::vector<PolicyFn> policies(static_cast<size_t>(config_.eval_episodes), policy);
  const std::vector<EpisodeResult> results = runEpisodes(policies, o);
  CurvePoint c;
  c.total_steps = collected_.total_steps;
  c.generation = generation_;
  c.wall_time = wallTime();
  double sum = 0, sq = 0;
  c.return_min = std::numeric_limits<double>::infinity();
  c.return_max = -std::numeric_limits<double>::infinity();
  for (const auto& r : results) {
    sum += r.ret;
    c.return_min = std::min(c.return_min, r.ret);
    c.return_max = std::max(c.return_max, r.ret);
  }
  c.num_episodes = static_cast<int>(results.size());
  c.return_mean = sum / c.num_episodes;
  for (const auto& r : results) sq += (r.ret - c.return_mean) * (r.ret - c.return_mean);
  c.return_std = std::sqrt(sq / c.num_episodes);  // population std, as numpy's default
  c.best_fitness = std::isfinite(best_fitness_) ? best_fitness_ : std::numeric_limits<double>::quiet_NaN();
  c.cem_std_mean = cem_std_mean;
  c.updates = last_update_;
  last_eval_steps_ = collected_.total_steps;
  curve_.push_back(c);
  if (observer_) observer_->onCurve(c);
  return c;
}

std::vector<std::pair<double, int>> Trainer::evaluatePolicy(const PolicyFn& policy, int episodes) {
  EpisodeOptions o;
  o.kind = "eval";
  o.count = false;
  o.store = false;
  const std::vector<EpisodeResult> results = runEpisodes(std::vector<PolicyFn>(episodes, policy), o);
  std::vector<std::pair<double, int>> out;
  for (const auto& r : results) out.emplace_back(r.ret, r.length);
  return out;
}

Trainer::PolicyFn Trainer::randomPolicy() const {
  const std::vector<double> low = spec_.action_low, high = spec_.action_high;
  return [low, high](int, const double*, double* action, Rng& rng) {
    for (size_t j = 0; j < low.size(); ++j) action[j] = rng.uniform(low[j], high[j]);
  };
}

void Trainer::runWarmup() {
  progress("warmup");
  EpisodeOptions o;
  o.kind = "warmup";
  o.count = config_.warmup_counted;
  o.store = true;
  const PolicyFn random = randomPolicy();
  // whole episodes until enough transitions are stored (the last one may overshoot)
  while (replay_->size() < config_.warmup_steps && !done()) runEpisode(random, o);
  warmup_done_ = true;
}

void Trainer::endCemGeneration(GenerationStats& stats, const es::SepCem& cem,
                               const std::function<PolicyFn(const float*)>& act_with) {
  CurvePoint c;
  const CurvePoint* point = nullptr;
  if (evaluationDue()) {
    const std::vector<float> mean = cem.meanGenome();
    // LearningCurve.cem_std_mean: the mean over the genome of sqrt(var)
    double std_sum = 0;
    for (double v : cem.variance()) std_sum += std::sqrt(v);
    c = evaluate(act_with(mean.data()), std_sum / static_cast<double>(cem.dim()));
    point = &c;
  }
  finishGeneration(stats, point);
}

GenerationStats Trainer::beginStats() const {
  GenerationStats s;
  s.steps = collected_.total_steps;
  s.uncounted_steps = collected_.uncounted_steps;
  s.updates = updates_;
  s.episodes = collected_.episodes;
  s.dropped_transitions = collected_.dropped_transitions;
  s.seconds = wallTime();
  return s;
}

void Trainer::finishGeneration(GenerationStats& s, const CurvePoint* curve) {
  ++generation_;
  finishStats(s, curve);
}

void Trainer::finishStats(GenerationStats& s, const CurvePoint* curve) {
  s.generation = generation_;
  s.total_steps = collected_.total_steps;
  s.steps = collected_.total_steps - s.steps;
  s.uncounted_steps = collected_.uncounted_steps - s.uncounted_steps;
  s.updates = updates_ - s.updates;
  s.episodes = collected_.episodes - s.episodes;
  s.dropped_transitions = collected_.dropped_transitions - s.dropped_transitions;
  s.seconds = wallTime() - s.seconds;
  s.best_fitness = std::isfinite(best_fitness_) ? best_fitness_ : std::numeric_limits<double>::quiet_NaN();
  s.done = done();
  if (curve) {
    s.evaluated = true;
    s.curve = *curve;
  }
  char line[512];
  std::snprintf(line, sizeof(line), "%s %s gen %ld: steps %ld/%ld (%.1f%%), +%ld steps %ld updates in %.1f s",
                config_.algo.c_str(), spec_.env_id.c_str(), static_cast<long>(generation_),
                static_cast<long>(collected_.total_steps), static_cast<long>(config_.budget),
                100.0 * static_cast<double>(collected_.total_steps) / static_cast<double>(config_.budget),
                static_cast<long>(s.steps), static_cast<long>(s.updates), s.seconds);
  s.summary = line;
  if (curve) {
    std::snprintf(line, sizeof(line), ", eval return %.1f +- %.1f", curve->return_mean, curve->return_std);
    s.summary += line;
  }
  if (std::isfinite(best_fitness_)) {
    std::snprintf(line, sizeof(line), ", best fitness %.1f", best_fitness_);
    s.summary += line;
  }
}

// --- checkpoints ---------------------------------------------------------------------------------

void Trainer::attachReplayLog(std::unique_ptr<rl::ReplayLog> log) {
  replay_log_ = std::move(log);
  log_state_ = rl::ReplayLogState();
}

// How the replay buffer is kept in a checkpoint (one byte).
enum class ReplayMode : uint8_t { kNone = 0, kInline = 1, kLog = 2 };

uint32_t Trainer::stateChecksum() const {
  // a sink that drops the bytes: only their checksum is kept
  struct Discard : std::streambuf {
    int_type overflow(int_type ch) override { return traits_type::not_eof(ch); }
    std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
  } discard;
  util::io::CrcStreambuf crc(&discard);
  std::ostream os(&crc);
  for (int64_t v : {collected_.total_steps, collected_.uncounted_steps, generation_, updates_, collected_.episodes,
                    last_eval_steps_, collected_.dropped_transitions}) {
    util::io::writePod(os, v);
  }
  util::io::writePod<uint8_t>(os, warmup_done_);
  util::io::writePod(os, best_fitness_);
  for (const Rng* r :
       {&collected_.reset_rng, &collected_.noise_rng, &collected_.eval_rng, &sample_rng_, &update_rng_, &cem_rng_})
    writeRng(os, *r);
  saveState(os);
  os.flush();
  return crc.crc();
}

void Trainer::save(std::ostream& os) {
  util::io::writeHeader(os, kMagic, kVersion);
  writeString(os, config_.algo);
  writeString(os, spec_.env_id);
  util::io::writePod<int32_t>(os, spec_.obs_dim);
  util::io::writePod<int32_t>(os, spec_.act_dim);
  const auto entries = config_.entries();
  util::io::writePod<uint64_t>(os, entries.size());
  for (const auto& [k, v] : entries) {
    writeString(os, k);
    writeString(os, v);
  }
  for (int64_t v : {collected_.total_steps, collected_.uncounted_steps, generation_, updates_, collected_.episodes,
                    last_eval_steps_, collected_.dropped_transitions}) {
    util::io::writePod(os, v);
  }
  util::io::writePod<uint8_t>(os, warmup_done_);
  util::io::writePod(os, best_fitness_);
  util::io::writePod(os, wallTime());
  util::io::writePod(os, last_update_);
  util::io::writeVector(os, curve_);
  for (const Rng* r :
       {&collected_.reset_rng, &collected_.noise_rng, &collected_.eval_rng, &sample_rng_, &update_rng_, &cem_rng_})
    writeRng(os, *r);
  saveState(os);
  ReplayMode mode = ReplayMode::kNone;
  if (replay_ && config_.checkpoint_replay) mode = replay_log_ ? ReplayMode::kLog : ReplayMode::kInline;
  util::io::writePod<uint8_t>(os, static_cast<uint8_t>(mode));
  if (mode == ReplayMode::kInline) replay_->save(os);
  if (mode == ReplayMode::kLog) {
    // the log's new segment is durable before the stream that names it is written
    log_state_ = replay_log_->append(*replay_, log_state_);
    util::io::writePod(os, log_state_.valid_bytes);
    util::io::writePod(os, log_state_.segments);
    util::io::writePod(os, log_state_.added);
    util::io::writePod(os, log_state_.written);
  }
  util::io::checkStream(os, "trainer checkpoint");
}

TrainerConfig Trainer::peekConfig(std::istream& is) {
  const auto start = is.tellg();
  try {
    util::io::readHeader(is, kMagic, kVersion, "trainer checkpoint");
    readString(is, "checkpoint algo");
    readString(is, "checkpoint env");
    util::io::readPod<int32_t>(is, "checkpoint obs_dim");
    util::io::readPod<int32_t>(is, "checkpoint act_dim");
    std::vector<std::pair<std::string, std::string>> entries;
    const uint64_t n = util::io::readPod<uint64_t>(is, "checkpoint config");
    for (uint64_t i = 0; i < n; ++i) {
      std::string k = readString(is, "checkpoint config key");
      entries.emplace_back(k, readString(is, "checkpoint config value"));
    }
    is.seekg(start);
    return TrainerConfig::fromEntries(entries);
  } catch (const std::exception& e) {
    throw TrainerError(std::string("not a cemsac checkpoint: ") + e.what());
  }
}

void Trainer::load(std::istream& is) {
  util::io::readHeader(is, kMagic, kVersion, "trainer checkpoint");
  const std::string algo = readString(is, "checkpoint algo"), env_id = readString(is, "checkpoint env");
  if (algo != config_.algo) {
    throw TrainerError("the checkpoint is of a " + algo + " run, this run is " + config_.algo +
                       ": resume with algo:=" + algo + " or start a new run");
  }
  if (env_id != spec_.env_id) {
    throw TrainerError("the checkpoint is of " + env_id + ", the env server serves " + spec_.env_id);
  }
  const int32_t obs = util::io::readPod<int32_t>(is, "checkpoint obs_dim"),
                act = util::io::readPod<int32_t>(is, "checkpoint act_dim");
  if (obs != spec_.obs_dim || act != spec_.act_dim)
    throw TrainerError("the checkpoint's observation/action sizes differ");
  std::map<std::string, std::string> saved;
  const uint64_t n = util::io::readPod<uint64_t>(is, "checkpoint config");
  for (uint64_t i = 0; i < n; ++i) {
    std::string k = readString(is, "checkpoint config key");
    saved[k] = readString(is, "checkpoint config value");
  }
  for (const auto& [k, v] : config_.entries()) {
    if (kResumableKeys.count(k)) continue;
    auto it = saved.find(k);
    if (it == saved.end() || it->second != v) {
      throw TrainerError("parameter '" + k + "' is " + v + " but the checkpoint was made with " +
                         (it == saved.end() ? std::string("no such parameter") : it->second) +
                         ": resume with the run's original configuration");
    }
  }
  for (int64_t* v : {&collected_.total_steps, &collected_.uncounted_steps, &generation_, &updates_,
                     &collected_.episodes, &last_eval_steps_, &collected_.dropped_transitions}) {
    *v = util::io::readPod<int64_t>(is, "checkpoint counters");
  }
  warmup_done_ = util::io::readPod<uint8_t>(is, "checkpoint warmup flag") != 0;
  best_fitness_ = util::io::readPod<double>(is, "checkpoint best fitness");
  wall_offset_ = util::io::readPod<double>(is, "checkpoint wall time");
  wall_start_ = std::chrono::steady_clock::now();
  last_update_ = util::io::readPod<UpdateStats>(is, "checkpoint update stats");
  curve_ = util::io::readVector<CurvePoint>(is, 100000000, "checkpoint learning curve");
  for (Rng* r :
       {&collected_.reset_rng, &collected_.noise_rng, &collected_.eval_rng, &sample_rng_, &update_rng_, &cem_rng_})
    readRng(is, *r, "checkpoint rng");
  loadState(is);
  const uint8_t mode = util::io::readPod<uint8_t>(is, "checkpoint replay mode");
  if (mode == static_cast<uint8_t>(ReplayMode::kInline)) {
    if (config_.policy_only) {
      rl::ReplayBuffer::skip(is);
      return;
    }
    if (!replay_) throw TrainerError("the checkpoint holds a replay buffer but " + config_.algo + " has none");
    replay_->load(is);
  } else if (mode == static_cast<uint8_t>(ReplayMode::kLog)) {
    rl::ReplayLogState st;
    st.valid_bytes = util::io::readPod<uint64_t>(is, "checkpoint replay log bytes");
    st.segments = util::io::readPod<uint64_t>(is, "checkpoint replay log segments");
    st.added = util::io::readPod<int64_t>(is, "checkpoint replay log transitions");
    st.written = util::io::readPod<int64_t>(is, "checkpoint replay log high water");
    if (config_.policy_only) return;  // acting needs no buffer
    if (!replay_) throw TrainerError("the checkpoint names a replay log but " + config_.algo + " has no buffer");
    if (replay_log_) {
      const rl::ReplayRestoreReport r = replay_log_->restore(*replay_, st);
      log_state_ = st;
      if (r.dropped_tail_bytes > 0 && observer_) {
        observer_->onWarning("the replay log " + replay_log_->path() + " had " + std::to_string(r.dropped_tail_bytes) +
                             " bytes past what the checkpoint names (a torn or unnamed segment): dropped");
      }
    } else {
      replay_->clear();  // no log attached: a policy replay, which needs no buffer
    }
  } else if (mode == static_cast<uint8_t>(ReplayMode::kNone)) {
    if (replay_) replay_->clear();  // the run goes on with an empty buffer (checkpoint_replay was off)
  } else {
    throw TrainerError("the checkpoint's replay mode " + std::to_string(mode) + " is unknown: the file is damaged");
  }
}

}  // namespace cemsac::algo
