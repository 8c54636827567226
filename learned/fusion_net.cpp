// FusionNet in libtorch (the interface and the equations: rovar/learned/fusion_model.hpp).
#include <glog/logging.h>
#include <torch/torch.h>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include "rovar/error.hpp"
#include "rovar/learned/fusion_model.hpp"
#include "rovar/learned/runtime.hpp"

namespace rovar::learned {
namespace {

// 2: FusionNet's LSTM also reads F_r's frame bookkeeping unmasked (1 had no such input).
constexpr int64_t kFormatVersion = 2;

// 1-D convolution over one modality's feature vector, then a linear layer.
struct EncoderImpl : torch::nn::Module {
  EncoderImpl(int features, int channels, int embed)
      : conv(register_module(
            "conv", torch::nn::Conv1d(torch::nn::Conv1dOptions(1, channels, 3).padding(1)))),
        fc(register_module("fc", torch::nn::Linear(features * channels, embed))) {}
  // x: (N, features) -> (N, embed)
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor h = torch::relu(conv->forward(x.unsqueeze(1)));
    return torch::relu(fc->forward(h.flatten(1)));
  }
  torch::nn::Conv1d conv;
  torch::nn::Linear fc;
};
TORCH_MODULE(Encoder);

// The black box's RF extractor: three 1-D convolutions over the anchor slots (channels:
// heard, range, power), then a linear layer.
struct RawRfEncoderImpl : torch::nn::Module {
  explicit RawRfEncoderImpl(int embed)
      : c1(register_module("c1", torch::nn::Conv1d(torch::nn::Conv1dOptions(3, 32, 3).padding(1)))),
        c2(register_module("c2",
                           torch::nn::Conv1d(torch::nn::Conv1dOptions(32, 64, 3).padding(1)))),
        c3(register_module("c3",
                           torch::nn::Conv1d(torch::nn::Conv1dOptions(64, 64, 3).padding(1)))),
        fc(register_module("fc", torch::nn::Linear(64 * kRawAnchorSlots, embed))) {}
  // x: (N, 3 * slots), slot-major -> (N, embed)
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor h = x.reshape({x.size(0), kRawAnchorSlots, 3}).transpose(1, 2);
    h = torch::relu(c3->forward(torch::relu(c2->forward(torch::relu(c1->forward(h))))));
    return torch::relu(fc->forward(h.flatten(1)));
  }
  torch::nn::Conv1d c1, c2, c3;
  torch::nn::Linear fc;
};
TORCH_MODULE(RawRfEncoder);

// The black box's VO extractor: three layers.
struct RawVoEncoderImpl : torch::nn::Module {
  explicit RawVoEncoderImpl(int embed)
      : l1(register_module("l1", torch::nn::Linear(kRawVoFeatureSize, 64))),
        l2(register_module("l2", torch::nn::Linear(64, 128))),
        l3(register_module("l3", torch::nn::Linear(128, embed))) {}
  torch::Tensor forward(const torch::Tensor& x) {
    return torch::relu(l3->forward(torch::relu(l2->forward(torch::relu(l1->forward(x))))));
  }
  torch::nn::Linear l1, l2, l3;
};
TORCH_MODULE(RawVoEncoder);

// F_r's frame bookkeeping (fix age, the reference's move; dataset.hpp) that FusionNet's
// LSTM reads unmasked: none for the black box, which has no reference.
int FrameInputs(const FusionNetConfig& c) { return c.kind == "bb" ? 0 : kRfFrameSize; }
int LstmInputs(const FusionNetConfig& c) { return 2 * c.embed + FrameInputs(c); }

// FusionNet (kind "rovar") or BlackBoxNet (kind "bb"): the same cross-attention, LSTM and
// output head; BlackBoxNet has deeper extractors on the raw inputs and a self-attention
// gate per modality before the cross-attention (milliEgo's layout).
struct NetImpl : torch::nn::Module {
  explicit NetImpl(const FusionNetConfig& c)
      : config(c),
        w1_rv(register_module("w1_rv", torch::nn::Linear(c.embed, c.embed))),
        w2_rv(register_module("w2_rv", torch::nn::Linear(c.embed, c.embed))),
        w1_vr(register_module("w1_vr", torch::nn::Linear(c.embed, c.embed))),
        w2_vr(register_module("w2_vr", torch::nn::Linear(c.embed, c.embed))),
        lstm(register_module("lstm",
                             torch::nn::LSTM(torch::nn::LSTMOptions(LstmInputs(c), c.lstm_hidden)
                                                 .num_layers(c.lstm_layers)
                                                 .batch_first(true)))),
        fc1(register_module("fc1", torch::nn::Linear(c.lstm_hidden, c.lstm_hidden))),
        fc2(register_module("fc2", torch::nn::Linear(c.lstm_hidden, 5))) {
    if (c.kind == "bb") {
      raw_r = register_module("raw_r", RawRfEncoder(c.embed));
      raw_v = register_module("raw_v", RawVoEncoder(c.embed));
      self_r = register_module("self_r", torch::nn::Linear(c.embed, c.embed));
      self_v = register_module("self_v", torch::nn::Linear(c.embed, c.embed));
    } else {
      enc_r = register_module("enc_r",
                              Encoder(RfFeatureSize(c.anchor_slots), c.conv_channels, c.embed));
      enc_v = register_module("enc_v", Encoder(kVoFeatureSize, c.conv_channels, c.embed));
    }
  }

  struct Out {
    torch::Tensor mean;        // (B, T, 2), normalised label units
    torch::Tensor log_diag;    // (B, T, 2): log of L's diagonal
    torch::Tensor off;         // (B, T): L(1, 0)
    torch::Tensor a_rf, a_vo;  // (B, T)
  };

  // rf: (B, T, Dr), vo: (B, T, Dv), normalised. state: the LSTM's (h, c), updated.
  Out forward(const torch::Tensor& rf,
              const torch::Tensor& vo,
              std::tuple<torch::Tensor, torch::Tensor>* state) {
    const int64_t B = rf.size(0), T = rf.size(1);
    torch::Tensor e_r, e_v;
    if (config.kind == "bb") {
      e_r = raw_r->forward(rf.reshape({B * T, rf.size(2)}));
      e_v = raw_v->forward(vo.reshape({B * T, vo.size(2)}));
      e_r = torch::sigmoid(self_r->forward(e_r)) * e_r;  // self-attention gates
      e_v = torch::sigmoid(self_v->forward(e_v)) * e_v;
    } else {
      e_r = enc_r->forward(rf.reshape({B * T, rf.size(2)}));
      e_v = enc_v->forward(vo.reshape({B * T, vo.size(2)}));
    }
    Out out;
    std::vector<torch::Tensor> fused;
    if (config.cross_attention) {
      const torch::Tensor m_v = torch::sigmoid(w1_rv->forward(e_r) * w2_rv->forward(e_v));
      const torch::Tensor m_r = torch::sigmoid(w1_vr->forward(e_v) * w2_vr->forward(e_r));
      fused = {m_v * e_v, m_r * e_r};
      out.a_rf = m_r.mean(1).reshape({B, T});
      out.a_vo = m_v.mean(1).reshape({B, T});
    } else {
      fused = {e_v, e_r};
      out.a_rf = torch::ones({B, T});
      out.a_vo = torch::ones({B, T});
    }
    if (FrameInputs(config) > 0) {
      fused.push_back(
          rf.slice(2, kRfFrameBegin, kRfFrameBegin + kRfFrameSize).reshape({B * T, kRfFrameSize}));
    }
    auto [h, new_state] =
        lstm->forward(torch::cat(fused, 1).reshape({B, T, LstmInputs(config)}), *state);
    *state = new_state;
    const torch::Tensor y = fc2->forward(torch::relu(fc1->forward(h)));
    out.mean = y.slice(2, 0, 2);
    out.log_diag = y.slice(2, 2, 4).clamp(-8.0, 8.0);
    out.off = y.select(2, 4);
    return out;
  }

  std::tuple<torch::Tensor, torch::Tensor> ZeroState(int64_t batch) const {
    return {torch::zeros({config.lstm_layers, batch, config.lstm_hidden}),
            torch::zeros({config.lstm_layers, batch, config.lstm_hidden})};
  }

  FusionNetConfig config;
  Encoder enc_r{nullptr}, enc_v{nullptr};
  RawRfEncoder raw_r{nullptr};
  RawVoEncoder raw_v{nullptr};
  torch::nn::Linear self_r{nullptr}, self_v{nullptr};
  torch::nn::Linear w1_rv, w2_rv, w1_vr, w2_vr;
  torch::nn::LSTM lstm;
  torch::nn::Linear fc1, fc2;
};
TORCH_MODULE(Net);

torch::Tensor ToTensor(const std::vector<float>& v) {
  return torch::from_blob(const_cast<float*>(v.data()), {static_cast<int64_t>(v.size())},
                          torch::kFloat32)
      .clone();
}

std::vector<float> ToVector(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat32);
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

}  // namespace

struct FusionModel::Impl {
  explicit Impl(const FusionNetConfig& c) : net(c) {
    Normalization n;
    const FeatureOptions f = c.Features();
    n.rf_mean.assign(f.RfSize(), 0.0f);
    n.rf_std.assign(f.RfSize(), 1.0f);
    n.vo_mean.assign(f.VoSize(), 0.0f);
    n.vo_std.assign(f.VoSize(), 1.0f);
    SetNormalization(n);
    state = net->ZeroState(1);
    net->eval();  // inference mode unless TrainFusion is training it
  }

  void SetNormalization(const Normalization& n) {
    norm = n;
    rf_mean = ToTensor(n.rf_mean);
    rf_std = ToTensor(n.rf_std);
    vo_mean = ToTensor(n.vo_mean);
    vo_std = ToTensor(n.vo_std);
    label_mean =
        torch::tensor({static_cast<float>(n.label_mean.x()), static_cast<float>(n.label_mean.y())});
    label_std =
        torch::tensor({static_cast<float>(n.label_std.x()), static_cast<float>(n.label_std.y())});
  }

  // Features of a sequence (T nodes) as normalised (1, T, D) tensors.
  std::pair<torch::Tensor, torch::Tensor> Inputs(const std::vector<std::vector<float>>& rf,
                                                 const std::vector<std::vector<float>>& vo,
                                                 int from,
                                                 int count) const {
    const int dr = net->config.Features().RfSize(), dv = net->config.Features().VoSize();
    std::vector<float> r, v;
    r.reserve(static_cast<size_t>(count) * dr);
    v.reserve(static_cast<size_t>(count) * dv);
    for (int i = from; i < from + count; ++i) {
      CHECK_EQ(static_cast<int>(rf[i].size()), dr) << "FusionModel: F_r size";
      CHECK_EQ(static_cast<int>(vo[i].size()), dv) << "FusionModel: F_v size";
      r.insert(r.end(), rf[i].begin(), rf[i].end());
      v.insert(v.end(), vo[i].begin(), vo[i].end());
    }
    torch::Tensor tr = torch::from_blob(r.data(), {1, count, dr}, torch::kFloat32).clone();
    torch::Tensor tv = torch::from_blob(v.data(), {1, count, dv}, torch::kFloat32).clone();
    return {(tr - rf_mean) / rf_std, (tv - vo_mean) / vo_std};
  }

  // Outputs (B = 1) as FusionOutputs in metres, each relative to its reference.
  std::vector<FusionOutput> Outputs(const NetImpl::Out& out,
                                    const std::vector<Eigen::Vector2d>& references) const {
    const torch::Tensor mean = out.mean[0] * label_std + label_mean;  // (T, 2)
    const torch::Tensor d = torch::exp(out.log_diag[0]);              // (T, 2)
    const std::vector<float> m = ToVector(mean), dd = ToVector(d), off = ToVector(out.off[0]);
    const std::vector<float> a_rf = ToVector(out.a_rf[0]), a_vo = ToVector(out.a_vo[0]);
    std::vector<FusionOutput> result(a_rf.size());
    const Eigen::Vector2d s = norm.label_std;
    for (size_t t = 0; t < result.size(); ++t) {
      FusionOutput& o = result[t];
      o.xy = references.at(t) + Eigen::Vector2d(m[2 * t], m[2 * t + 1]);
      Eigen::Matrix2d L;
      L << dd[2 * t], 0.0, off[t], dd[2 * t + 1];
      const Eigen::Matrix2d S = s.asDiagonal();
      o.cov = covariance_scale * S * L * L.transpose() * S;
      o.a_rf = a_rf[t];
      o.a_vo = a_vo[t];
    }
    return result;
  }

  Net net;
  Normalization norm;
  torch::Tensor rf_mean, rf_std, vo_mean, vo_std, label_mean, label_std;
  std::tuple<torch::Tensor, torch::Tensor> state;
  double covariance_scale = 1.0;
  Eigen::Vector2d attention_mean = Eigen::Vector2d::Ones();
};

FusionModel::FusionModel() : FusionModel(FusionNetConfig{}) {}

FusionModel::FusionModel(const FusionNetConfig& config, uint64_t seed) {
  std::string error;
  if (!config.IsValid(&error)) throw DataError(error);
  torch::manual_seed(seed);
  impl_ = std::make_unique<Impl>(config);
}

FusionModel::~FusionModel() = default;
FusionModel::FusionModel(FusionModel&&) noexcept = default;
FusionModel& FusionModel::operator=(FusionModel&&) noexcept = default;

const FusionNetConfig& FusionModel::config() const { return impl_->net->config; }
const Normalization& FusionModel::normalization() const { return impl_->norm; }
void FusionModel::set_normalization(const Normalization& n) {
  const size_t dr = config().Features().RfSize(), dv = config().Features().VoSize();
  if (n.rf_mean.size() != dr || n.rf_std.size() != dr || n.vo_mean.size() != dv ||
      n.vo_std.size() != dv) {
    throw DataError("FusionModel: normalisation sizes do not match the network's features");
  }
  impl_->SetNormalization(n);
}

int64_t FusionModel::parameter_count() const {
  int64_t n = 0;
  for (const torch::Tensor& p : impl_->net->parameters()) n += p.numel();
  return n;
}

double FusionModel::covariance_scale() const { return impl_->covariance_scale; }
void FusionModel::set_covariance_scale(double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw DataError("FusionModel: covariance_scale must be finite and > 0");
  }
  impl_->covariance_scale = scale;
}

Eigen::Vector2d FusionModel::attention_mean() const { return impl_->attention_mean; }
void FusionModel::set_attention_mean(const Eigen::Vector2d& mean) {
  if (!(mean.minCoeff() > 0.0) || !mean.allFinite()) {
    throw DataError("FusionModel: attention means must be finite and > 0");
  }
  impl_->attention_mean = mean;
}

void FusionModel::Reset() { impl_->state = impl_->net->ZeroState(1); }

FusionOutput FusionModel::Step(const NodeFeatures& features) {
  torch::NoGradGuard no_grad;
  const auto [r, v] = impl_->Inputs({features.rf}, {features.vo}, 0, 1);
  return impl_->Outputs(impl_->net->forward(r, v, &impl_->state), {features.reference}).front();
}

std::vector<FusionOutput> FusionModel::Run(const Sequence& sequence) const {
  if (sequence.size() == 0) return {};
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const auto [r, v] = impl_->Inputs(sequence.rf, sequence.vo, 0, sequence.size());
  std::tuple<torch::Tensor, torch::Tensor> state = impl_->net->ZeroState(1);
  return impl_->Outputs(impl_->net->forward(r, v, &state), sequence.reference);
}

void FusionModel::Save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  impl_->net->save(archive);
  const FusionNetConfig& c = config();
  archive.write("rovar_format", torch::tensor({kFormatVersion}));
  archive.write(
      "rovar_config",
      torch::tensor({static_cast<int64_t>(c.anchor_slots), static_cast<int64_t>(c.conv_channels),
                     static_cast<int64_t>(c.embed), static_cast<int64_t>(c.lstm_hidden),
                     static_cast<int64_t>(c.lstm_layers),
                     static_cast<int64_t>(c.cross_attention ? 1 : 0),
                     static_cast<int64_t>(c.anchor_selection ? 1 : 0),
                     static_cast<int64_t>(c.kind == "bb" ? 1 : 0)}));
  archive.write("norm_rf_mean", impl_->rf_mean);
  archive.write("norm_rf_std", impl_->rf_std);
  archive.write("norm_vo_mean", impl_->vo_mean);
  archive.write("norm_vo_std", impl_->vo_std);
  archive.write("norm_label", torch::tensor({impl_->norm.label_mean.x(), impl_->norm.label_mean.y(),
                                             impl_->norm.label_std.x(), impl_->norm.label_std.y()},
                                            torch::kFloat64));
  archive.write("covariance_scale", torch::tensor({impl_->covariance_scale}, torch::kFloat64));
  archive.write(
      "attention_mean",
      torch::tensor({impl_->attention_mean.x(), impl_->attention_mean.y()}, torch::kFloat64));
  try {
    archive.save_to(path);
  } catch (const c10::Error& e) {
    throw DataError(path, 0, 0, "",
                    std::string("cannot write the model: ") + e.what_without_backtrace());
  }
}

FusionModel FusionModel::Load(const std::string& path) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw DataError(path, 0, 0, "",
                    std::string("not a readable rovar learned-fusion model file: ") +
                        e.what_without_backtrace());
  }
  torch::Tensor format, cfg, rf_mean, rf_std, vo_mean, vo_std, label, scale, attention;
  if (!archive.try_read("rovar_format", format) || !archive.try_read("rovar_config", cfg) ||
      format.numel() != 1 || cfg.numel() != 8) {
    throw DataError(path, 0, 0, "rovar_config",
                    "not a rovar learned-fusion model file (no rovar_config)");
  }
  if (format.item<int64_t>() != kFormatVersion) {
    throw DataError(path, 0, 0, "rovar_format",
                    "model format " + std::to_string(format.item<int64_t>()) +
                        ", this rovar reads " + std::to_string(kFormatVersion));
  }
  FusionNetConfig c;
  c.anchor_slots = static_cast<int>(cfg[0].item<int64_t>());
  c.conv_channels = static_cast<int>(cfg[1].item<int64_t>());
  c.embed = static_cast<int>(cfg[2].item<int64_t>());
  c.lstm_hidden = static_cast<int>(cfg[3].item<int64_t>());
  c.lstm_layers = static_cast<int>(cfg[4].item<int64_t>());
  c.cross_attention = cfg[5].item<int64_t>() != 0;
  c.anchor_selection = cfg[6].item<int64_t>() != 0;
  c.kind = cfg[7].item<int64_t>() != 0 ? "bb" : "rovar";
  std::string error;
  if (!c.IsValid(&error)) throw DataError(path, 0, 0, "rovar_config", error);
  FusionModel model(c);
  try {
    model.impl_->net->load(archive);
    archive.read("norm_rf_mean", rf_mean);
    archive.read("norm_rf_std", rf_std);
    archive.read("norm_vo_mean", vo_mean);
    archive.read("norm_vo_std", vo_std);
    archive.read("norm_label", label);
    archive.read("covariance_scale", scale);
    archive.read("attention_mean", attention);
  } catch (const c10::Error& e) {
    throw DataError(
        path, 0, 0, "",
        std::string("FusionNet weights do not match its config: ") + e.what_without_backtrace());
  }
  Normalization n;
  n.rf_mean = ToVector(rf_mean);
  n.rf_std = ToVector(rf_std);
  n.vo_mean = ToVector(vo_mean);
  n.vo_std = ToVector(vo_std);
  const torch::Tensor l = label.to(torch::kFloat64).contiguous();
  const double* lp = l.data_ptr<double>();
  n.label_mean = Eigen::Vector2d(lp[0], lp[1]);
  n.label_std = Eigen::Vector2d(lp[2], lp[3]);
  model.set_normalization(n);
  model.set_covariance_scale(scale.to(torch::kFloat64).item<double>());
  const torch::Tensor a = attention.to(torch::kFloat64).contiguous();
  model.set_attention_mean(Eigen::Vector2d(a.data_ptr<double>()[0], a.data_ptr<double>()[1]));
  return model;
}

// ---- training ----------------------------------------------------------------------

namespace {

struct Chunk {
  int sequence = 0, from = 0, count = 0;
};

double MedianError(const FusionModel& model, const std::vector<Sequence>& sequences) {
  std::vector<double> errors;
  for (const Sequence& s : sequences) {
    const std::vector<FusionOutput> out = model.Run(s);
    for (int i = 0; i < s.size(); ++i) {
      if (s.has_label[i]) errors.push_back((out[i].xy - s.label[i]).norm());
    }
  }
  if (errors.empty()) return 0.0;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return errors[errors.size() / 2];
}

}  // namespace

FusionModel TrainFusion(const std::vector<Sequence>& train,
                        const std::vector<Sequence>& validation,
                        const FusionNetConfig& config,
                        const TrainOptions& options,
                        TrainReport* report,
                        const std::function<void(const TrainEpoch&)>& progress) {
  std::string error;
  if (!options.IsValid(&error) || !config.IsValid(&error)) throw DataError(error);
  RuntimeOptions runtime;
  runtime.seed = options.seed;
  if (!Configure(runtime, &error)) throw DataError(error);
  const Normalization norm = ComputeNormalization(train);
  FusionModel model(config, options.seed);
  model.set_normalization(norm);
  FusionModel::Impl& impl = *model.impl_;

  // Chunks of sequence_length nodes (the last one shorter), labels normalised.
  std::vector<Chunk> chunks;
  for (int s = 0; s < static_cast<int>(train.size()); ++s) {
    for (int from = 0; from + 1 < train[s].size(); from += options.sequence_length) {
      chunks.push_back({s, from, std::min(options.sequence_length, train[s].size() - from)});
    }
  }
  if (chunks.empty()) throw DataError("learned: no training sequences of two or more nodes");

  torch::optim::Adam adam(impl.net->parameters(), torch::optim::AdamOptions(options.learning_rate));
  std::mt19937_64 rng(options.seed);
  TrainReport local;
  TrainReport& rep = report ? *report : local;
  rep = TrainReport{};
  rep.parameters = model.parameter_count();
  const auto start = std::chrono::steady_clock::now();
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;
  std::stringstream best_weights;
  for (int epoch = 1; epoch <= options.max_epochs; ++epoch) {
    impl.net->train();
    std::shuffle(chunks.begin(), chunks.end(), rng);
    const bool nll = epoch > options.l2_warmup_epochs;
    double loss_sum = 0.0;
    int loss_n = 0;
    for (size_t b = 0; b < chunks.size(); b += options.batch_size) {
      const size_t end = std::min(chunks.size(), b + options.batch_size);
      const int T = options.sequence_length;
      std::vector<torch::Tensor> rs, vs, ys, ms, qs;
      for (size_t k = b; k < end; ++k) {
        const Chunk& c = chunks[k];
        const Sequence& s = train[c.sequence];
        auto [r, v] = impl.Inputs(s.rf, s.vo, c.from, c.count);
        std::vector<float> y(2 * T, 0.0f), m(T, 0.0f), q(2 * T, 0.0f);
        for (int i = 0; i < c.count; ++i) {
          const int n = c.from + i;
          if (!s.has_label[n]) continue;
          const Eigen::Vector2d d = s.label[n] - s.reference[n];
          y[2 * i] = static_cast<float>((d.x() - norm.label_mean.x()) / norm.label_std.x());
          y[2 * i + 1] = static_cast<float>((d.y() - norm.label_mean.y()) / norm.label_std.y());
          m[i] = 1.0f;
          q[2 * i] = s.q_rf[n];
          q[2 * i + 1] = s.q_vo[n];
        }
        // Pad a short chunk to T (masked out).
        if (c.count < T) {
          r = torch::cat({r, torch::zeros({1, T - c.count, r.size(2)})}, 1);
          v = torch::cat({v, torch::zeros({1, T - c.count, v.size(2)})}, 1);
        }
        rs.push_back(r);
        vs.push_back(v);
        ys.push_back(torch::from_blob(y.data(), {1, T, 2}, torch::kFloat32).clone());
        ms.push_back(torch::from_blob(m.data(), {1, T}, torch::kFloat32).clone());
        qs.push_back(torch::from_blob(q.data(), {1, T, 2}, torch::kFloat32).clone());
      }
      const torch::Tensor r = torch::cat(rs, 0), v = torch::cat(vs, 0), y = torch::cat(ys, 0),
                          mask = torch::cat(ms, 0), q = torch::cat(qs, 0);
      std::tuple<torch::Tensor, torch::Tensor> state = impl.net->ZeroState(r.size(0));
      const NetImpl::Out out = impl.net->forward(r, v, &state);
      const torch::Tensor e = y - out.mean;  // (B, T, 2)
      torch::Tensor per_node;
      if (!nll) {
        per_node = e.pow(2).sum(2);
      } else {
        // -log N(e; 0, L L^T) up to a constant: 0.5 |L^-1 e|^2 + log det L.
        const torch::Tensor d0 = torch::exp(out.log_diag.select(2, 0));
        const torch::Tensor d1 = torch::exp(out.log_diag.select(2, 1));
        const torch::Tensor z0 = e.select(2, 0) / d0;
        const torch::Tensor z1 = (e.select(2, 1) - out.off * z0) / d1;
        per_node = 0.5 * (z0.pow(2) + z1.pow(2)) + out.log_diag.sum(2);
      }
      if (config.cross_attention && options.attention_supervision > 0.0) {
        const auto bce = [](const torch::Tensor& a, const torch::Tensor& target) {
          const torch::Tensor p = a.clamp(1e-6, 1.0 - 1e-6);
          return -(target * torch::log(p) + (1.0 - target) * torch::log(1.0 - p));
        };
        per_node = per_node + options.attention_supervision *
                                  (bce(out.a_rf, q.select(2, 0)) + bce(out.a_vo, q.select(2, 1)));
      }
      const torch::Tensor loss = (per_node * mask).sum() / mask.sum().clamp_min(1.0);
      adam.zero_grad();
      loss.backward();
      torch::nn::utils::clip_grad_norm_(impl.net->parameters(), 5.0);
      adam.step();
      loss_sum += loss.item<double>();
      ++loss_n;
    }
    TrainEpoch row;
    row.epoch = epoch;
    row.train_loss = loss_sum / std::max(loss_n, 1);
    row.validation_median_m = MedianError(model, validation.empty() ? train : validation);
    row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rep.epochs.push_back(row);
    if (progress) progress(row);
    if (row.validation_median_m < best) {
      best = row.validation_median_m;
      rep.best_epoch = epoch;
      rep.best_validation_median_m = best;
      since_best = 0;
      best_weights.str("");
      torch::serialize::OutputArchive archive;
      impl.net->save(archive);
      archive.save_to(best_weights);
    } else if (++since_best >= options.patience) {
      break;
    }
  }
  torch::serialize::InputArchive archive;
  archive.load_from(best_weights);
  impl.net->load(archive);
  impl.net->eval();
  model.Reset();

  // Covariance calibration on the validation split: mean NEES -> 2.
  double nees = 0.0;
  int count = 0;
  for (const Sequence& s : validation.empty() ? train : validation) {
    const std::vector<FusionOutput> out = model.Run(s);
    for (int i = 0; i < s.size(); ++i) {
      if (!s.has_label[i]) continue;
      const Eigen::Vector2d e = out[i].xy - s.label[i];
      const double q = e.dot(out[i].cov.inverse() * e);
      if (!std::isfinite(q)) continue;
      nees += q;
      ++count;
    }
  }
  Eigen::Vector2d attention = Eigen::Vector2d::Zero();
  int nodes = 0;
  for (const Sequence& s : train) {
    for (const FusionOutput& o : model.Run(s)) {
      attention += Eigen::Vector2d(o.a_rf, o.a_vo);
      ++nodes;
    }
  }
  if (nodes > 0) model.set_attention_mean(attention / nodes);
  rep.raw_validation_nees = count > 0 ? nees / count : 2.0;
  rep.covariance_scale = std::clamp(rep.raw_validation_nees / 2.0, 1e-3, 1e3);
  model.set_covariance_scale(rep.covariance_scale);
  return model;
}

}  // namespace rovar::learned
