#include "tools/bench_fleet/fleet_sim.h"

#include <sys/epoll.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <random>
#include <set>
#include <thread>

#include "common/models/presets.h"
#include "fmt/format.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/upload.h"
#include "robot/update_encoder.h"

namespace fedec::bench {
namespace {

using SteadyClock = std::chrono::steady_clock;

double SecondsSince(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}

uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Adds sigma * U(-1, 1) to every trained weight (statistics such as BN variances stay).
void Perturb(tensor::ModelState& model, double sigma, uint64_t seed) {
  uint64_t state = seed;
  const float scale = static_cast<float>(sigma * 2.0 / 4294967296.0);
  for (tensor::NamedTensor& t : model.tensors) {
    if (!t.is_parameter) continue;
    for (float& v : t.values) {
      const uint64_t bits = SplitMix64(state);
      v += static_cast<float>(bits >> 32) * scale - static_cast<float>(sigma);
    }
  }
}

// Runs `work(i)` for i in [0, n) on `threads` threads.
void ParallelFor(int threads, size_t n, const std::function<void(size_t)>& work) {
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (size_t i = next++; i < n; i = next++) work(i);
    });
  }
  for (std::thread& t : pool) t.join();
}

}  // namespace

struct SimulatedFleet::Robot {
  size_t index = 0;
  std::string id;
  proto::Psk key{};
  int environment = 0;
  std::vector<float> embedding;
  uint64_t num_samples = 0;
  std::optional<proto::ClientSession> session;
  int32_t cluster_id = proto::kNoiseCluster;  // Of the model it holds.
  int64_t model_round = 0;                    // The round that model came from.
  bool waiting = false;                       // A MODEL_REQUEST is outstanding.
};

SimulatedFleet::SimulatedFleet(FleetOptions options) : options_(std::move(options)) {}
SimulatedFleet::~SimulatedFleet() = default;

std::vector<float> SimulatedFleet::EmbeddingNear(int environment, uint64_t seed) const {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, options_.embedding_sigma);
  std::vector<float> e(centres_[environment]);
  double norm = 0;
  for (float& v : e) {
    v += static_cast<float>(normal(rng));
    norm += static_cast<double>(v) * v;
  }
  for (float& v : e) v = static_cast<float>(v / std::sqrt(norm));  // L2-normalised.
  return e;
}

StatusOr<std::unique_ptr<SimulatedFleet>> SimulatedFleet::Create(const FleetOptions& options,
                                                                 proto::ServerKeys* keys) {
  if (options.robots < 1 || options.environments < 1 || options.workers < 1) {
    return InvalidArgumentError("robots, environments and workers must be >= 1");
  }
  if (options.update_variants < 0) {
    return InvalidArgumentError(
        fmt::format("update_variants must be >= 0, got {}", options.update_variants));
  }
  std::unique_ptr<SimulatedFleet> f(new SimulatedFleet(options));
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> model, models::MakeModel(options.model, 0));
  f->initial_ = model->ToModelState();
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int e = 0; e < options.environments; ++e) {
    std::vector<float> c(options.embedding_dim);
    for (float& v : c) v = static_cast<float>(normal(rng));
    f->centres_.push_back(std::move(c));
  }
  for (int i = 0; i < options.robots; ++i) {
    auto r = std::make_unique<Robot>();
    r->index = static_cast<size_t>(i);
    r->id = fmt::format("fleet-{:05d}", i);
    r->key = proto::RandomPsk();
    r->environment = i % options.environments;
    r->embedding = f->EmbeddingNear(r->environment, options.seed * 1000003 + i);
    r->num_samples = 450 + (static_cast<uint64_t>(i) * 37) % 551;  // 450-1000, as synth.
    keys->Set(r->id, r->key);
    f->robots_.push_back(std::move(r));
  }
  f->joiner_key_ = proto::RandomPsk();
  keys->Set("joiner", f->joiner_key_);
  return f;
}

proto::SessionOptions SimulatedFleet::SessionOptionsFor() const {
  proto::SessionOptions s;
  s.connect_timeout = std::chrono::milliseconds(10000);
  s.handshake_timeout = std::chrono::milliseconds(10000);
  s.io_timeout = options_.io_timeout;
  s.send_rate_bits_per_s = options_.rate_mbps * 1e6;
  return s;
}

StatusOr<std::shared_ptr<const tensor::ModelState>> SimulatedFleet::ClusterModel(
    int64_t round, int32_t cluster, const std::string* blob) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = models_.find({round, cluster});
  if (it != models_.end()) return it->second;
  if (blob == nullptr) {
    return NotFoundError(fmt::format("no cluster model {} of round {}", cluster, round));
  }
  ASSIGN_OR_RETURN(proto::Blob decoded, proto::DecodeBlob(*blob));
  auto model = std::make_shared<const tensor::ModelState>(std::move(decoded.state));
  models_[{round, cluster}] = model;
  return model;
}

StatusOr<std::string> SimulatedFleet::EncodeUpdateFrom(const Robot& r, int64_t round,
                                                       uint64_t seed) {
  std::shared_ptr<const tensor::ModelState> base;
  if (r.cluster_id != proto::kNoiseCluster) {
    ASSIGN_OR_RETURN(base, ClusterModel(r.model_round, r.cluster_id, nullptr));
  }
  tensor::ModelState local = base ? *base : initial_;
  Perturb(local, options_.update_sigma,
          options_.seed ^ seed ^ (static_cast<uint64_t>(round) * 0x100000001ULL));
  std::optional<tensor::ModelState> base_copy;
  if (base) base_copy = *base;
  std::optional<tensor::ModelState> residual;
  robot::UpdateCodecOptions codec;
  codec.codec = options_.codec;
  return robot::EncodeUpdate(local, base_copy, r.model_round, codec, &residual);
}

Status SimulatedFleet::EncodeVariants(int64_t round) {
  variants_.clear();
  // One robot per held model, and that model's variants.
  std::vector<std::pair<const Robot*, std::vector<std::string>*>> holders;
  for (const auto& r : robots_) {
    auto [it, added] = variants_.try_emplace({r->model_round, r->cluster_id});
    if (added) holders.push_back({r.get(), &it->second});
  }
  const size_t per_model = static_cast<size_t>(options_.update_variants);
  std::vector<StatusOr<std::string>> encoded(holders.size() * per_model, std::string());
  ParallelFor(options_.workers, encoded.size(), [&](size_t job) {
    const Robot& holder = *holders[job / per_model].first;
    // Variants of different models differ in their seed too, not only in their base.
    encoded[job] = EncodeUpdateFrom(holder, round, std::hash<std::string>()(holder.id) + job);
  });
  for (size_t job = 0; job < encoded.size(); ++job) {
    if (!encoded[job].ok()) return encoded[job].status();
    holders[job / per_model].second->push_back(std::move(*encoded[job]));
  }
  return OkStatus();
}

Status SimulatedFleet::Upload(Robot& r, int64_t round, const base::HostPort& server,
                              RoundReport* report) {
  if (!r.session) {
    ASSIGN_OR_RETURN(proto::ClientSession s,
                     proto::ClientSession::Connect(server, r.id, r.key, SessionOptionsFor()));
    r.session.emplace(std::move(s));
  }
  std::string own;
  const std::string* blob = &own;
  if (options_.update_variants > 0) {
    const std::vector<std::string>& pool = variants_.at({r.model_round, r.cluster_id});
    blob = &pool[r.index % pool.size()];
  } else {
    ASSIGN_OR_RETURN(own, EncodeUpdateFrom(r, round, std::hash<std::string>()(r.id)));
  }
  proto::UploadBegin begin =
      proto::MakeUploadBegin(static_cast<uint64_t>(round), r.id, r.num_samples, r.embedding, *blob);
  ASSIGN_OR_RETURN(proto::UploadResult sent, proto::SendUpload(*r.session, begin, *blob));
  (void)sent;
  RETURN_IF_ERROR(r.session->Send(proto::ModelRequest{static_cast<uint64_t>(round - 1)}));
  r.waiting = true;
  std::lock_guard<std::mutex> lock(mu_);
  ++report->uploads_ok;
  report->delta_uploads += r.cluster_id != proto::kNoiseCluster;
  report->upload_bytes += blob->size();
  return OkStatus();
}

bool SimulatedFleet::OnReadable(Robot& r, int64_t round, RoundReport* report) {
  auto fail = [&](const Status& s) {
    std::lock_guard<std::mutex> lock(mu_);
    ++report->failures;
    if (report->errors.size() < 5) report->errors.push_back(r.id + ": " + s.ToString());
    r.session.reset();
    r.waiting = false;
    return true;
  };
  do {
    StatusOr<proto::Message> m = r.session->Receive();
    if (!m.ok()) return fail(m.status());
    if (std::holds_alternative<proto::Heartbeat>(*m)) continue;
    auto* model = std::get_if<proto::ModelMsg>(&*m);
    if (model == nullptr) {
      return fail(UnknownError(
          fmt::format("expected MODEL, got {}", proto::MessageTypeName(proto::TypeOf(*m)))));
    }
    if (static_cast<int64_t>(model->round) != round) {
      return fail(UnknownError(fmt::format("MODEL of round {}, expected {}", model->round, round)));
    }
    if (model->cluster_id != proto::kNoiseCluster) {
      StatusOr<std::shared_ptr<const tensor::ModelState>> decoded =
          ClusterModel(round, model->cluster_id, &model->blob);
      if (!decoded.ok()) return fail(decoded.status());
      r.cluster_id = model->cluster_id;
      r.model_round = round;
    } else {
      r.cluster_id = proto::kNoiseCluster;  // Noise: keeps its own model, uploads it whole.
    }
    r.waiting = false;
    std::lock_guard<std::mutex> lock(mu_);
    report->clustered += model->cluster_id != proto::kNoiseCluster;
    return true;
  } while (r.session->has_buffered_input());
  return false;
}

StatusOr<RoundReport> SimulatedFleet::RunRound(
    int64_t round, const base::HostPort& server,
    const std::function<void(const std::string&)>& progress) {
  RoundReport report;
  report.round = round;
  if (options_.update_variants > 0) {
    const auto encode_start = SteadyClock::now();
    RETURN_IF_ERROR(EncodeVariants(round).WithContext(
        fmt::format("round {}: encoding the robots' update variants", round)));
    report.encode_s = SecondsSince(encode_start);
    progress(fmt::format("round {}: {} update variants encoded in {:.2f} s (untimed)", round,
                         options_.update_variants * variants_.size(), report.encode_s));
  }
  const auto start = SteadyClock::now();
  const size_t n = robots_.size();
  std::atomic<size_t> uploaded{0};
  ParallelFor(options_.workers, n, [&](size_t i) {
    Status s = Upload(*robots_[i], round, server, &report);
    if (!s.ok()) {
      std::lock_guard<std::mutex> lock(mu_);
      ++report.failures;
      if (report.errors.size() < 5) report.errors.push_back(robots_[i]->id + ": " + s.ToString());
      robots_[i]->session.reset();
    }
    const size_t done = ++uploaded;
    if (done % std::max<size_t>(1, n / 5) == 0) {
      progress(fmt::format("round {}: {}/{} uploads", round, done, n));
    }
  });
  report.upload_phase_s = SecondsSince(start);
  RETURN_IF_ERROR(CollectModels(round, &report));
  report.models_phase_s = SecondsSince(start) - report.upload_phase_s;
  report.seconds = SecondsSince(start);
  std::set<int32_t> clusters;
  for (const auto& r : robots_) {
    if (r->cluster_id != proto::kNoiseCluster && r->model_round == round)
      clusters.insert(r->cluster_id);
  }
  report.clusters = static_cast<int>(clusters.size());
  std::lock_guard<std::mutex> lock(mu_);
  std::erase_if(models_, [round](const auto& m) { return m.first.first < round; });
  return report;
}

Status SimulatedFleet::CollectModels(int64_t round, RoundReport* report) {
  const int epoll_fd = ::epoll_create1(EPOLL_CLOEXEC);
  if (epoll_fd < 0) return ErrnoToStatus(errno, "epoll_create1");
  std::atomic<int> remaining{0};
  for (size_t i = 0; i < robots_.size(); ++i) {
    Robot& r = *robots_[i];
    if (!r.waiting) continue;
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLONESHOT;
    ev.data.u64 = i;
    if (::epoll_ctl(epoll_fd, EPOLL_CTL_ADD, r.session->fd(), &ev) != 0) {
      Status s = ErrnoToStatus(errno, "epoll_ctl ADD");
      ::close(epoll_fd);
      return s;
    }
    ++remaining;
  }
  const auto deadline = SteadyClock::now() + options_.models_timeout;
  std::vector<std::thread> pool;
  for (int t = 0; t < options_.workers; ++t) {
    pool.emplace_back([&] {
      while (remaining.load() > 0 && SteadyClock::now() < deadline) {
        epoll_event ev{};
        if (::epoll_wait(epoll_fd, &ev, 1, 100) != 1) continue;
        Robot& r = *robots_[ev.data.u64];
        if (OnReadable(r, round, report)) {
          --remaining;
          continue;
        }
        ev.events = EPOLLIN | EPOLLONESHOT;  // Heartbeat only: watch it again.
        ::epoll_ctl(epoll_fd, EPOLL_CTL_MOD, r.session->fd(), &ev);
      }
    });
  }
  for (std::thread& t : pool) t.join();
  ::close(epoll_fd);
  if (remaining.load() > 0) {
    return DeadlineExceededError(fmt::format("round {}: {} robots still without a model after {} s",
                                             round, remaining.load(),
                                             options_.models_timeout.count() / 1000));
  }
  return OkStatus();
}

StatusOr<JoinReport> SimulatedFleet::Join(const base::HostPort& server) {
  const auto start = SteadyClock::now();
  ASSIGN_OR_RETURN(
      proto::ClientSession session,
      proto::ClientSession::Connect(server, "joiner", joiner_key_, SessionOptionsFor()));
  RETURN_IF_ERROR(session.Send(proto::Join{700, EmbeddingNear(0, options_.seed + 77)}));
  while (true) {
    ASSIGN_OR_RETURN(proto::Message m, session.Receive());
    if (std::holds_alternative<proto::Heartbeat>(m)) continue;
    if (auto* e = std::get_if<proto::Error>(&m)) {
      return proto::ErrorCodeToStatus(e->code, "JOIN refused: " + e->text);
    }
    auto* model = std::get_if<proto::ModelMsg>(&m);
    if (model == nullptr) return UnknownError("expected MODEL after JOIN");
    JoinReport report;
    report.seconds = SecondsSince(start);
    report.cluster_id = model->cluster_id;
    report.model_bytes = model->blob.size();
    session.Close();
    return report;
  }
}

}  // namespace fedec::bench
