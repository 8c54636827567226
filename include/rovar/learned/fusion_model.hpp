#pragma once
// FusionNet, the RoVaR cross-attention network (the paper's Sec. 4.3, Eq. 2), behind a
// torch-free interface (libtorch stays inside learned/). Per node:
//
//   e_r = CNN_r(F_r), e_v = CNN_v(F_v)        1-D convolution over the feature vector,
//                                              then a linear layer to `embed` values
//   m_v = sigmoid((W'_rv e_r) o (W''_rv e_v))  the mask on VO, computed with RF
//   m_r = sigmoid((W'_vr e_v) o (W''_vr e_r))  the mask on RF, computed with VO
//   A   = [m_v o e_v] (+) [m_r o e_r]          (o: element-wise, (+): concatenation)
//   h   = LSTM(A (+) f)                        2 layers, lstm_hidden units, state kept;
//                                              f: F_r's frame bookkeeping (dataset.hpp),
//                                              unmasked (none in BlackBoxNet)
//   (d, L) = FC(FC(h))                         (x, y) = reference + d (dataset.hpp), and
//                                              a Cholesky factor of its 2x2 covariance
//
// a_rf = mean(m_r) and a_vo = mean(m_v) are the epoch's factor weights (the paper's
// attention, Fig. 8); training supervises them with the nodes' reliability targets
// (TrainOptions::attention_supervision), so they fall where their modality is poor.
// Without cross-attention (the ablation) A = e_v (+) e_r and both weights are 1. Inputs
// are normalised by the training set's statistics, which the model file keeps; so are
// the outputs.
//
// In a build without libtorch every function here throws DataError saying so.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rovar/learned/dataset.hpp"

namespace rovar::learned {

struct FusionNetConfig {
  // "rovar": FusionNet on the engineered features; "bb": BlackBoxNet, the paper's pure
  // learned counterpart, on the raw features (dataset.hpp): deeper extractors (three
  // convolutions over the anchor slots, three VO layers), a self-attention gate per
  // modality, sigmoid(W e) o e, then the same cross-attention, LSTM and head.
  std::string kind = "rovar";
  int anchor_slots = 4;  // K of F_r (FeatureOptions::anchor_slots; FusionNet)
  int conv_channels = 8;
  int embed = 64;        // e_r, e_v
  int lstm_hidden = 64;  // the paper: 64
  int lstm_layers = 2;   // the paper: 2
  bool cross_attention = true;
  // The features were made with the anchor selector (false: all anchors heard, the
  // ablation); the trackers check that they run the model the way it was trained.
  bool anchor_selection = true;
  FeatureOptions Features() const {
    FeatureOptions f;
    f.anchor_slots = anchor_slots;
    f.raw = kind == "bb";
    return f;
  }
  bool IsValid(std::string* error) const;
};

struct FusionOutput {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();       // world (anchor) frame, m
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();  // m^2, calibrated (covariance_scale)
  double a_rf = 1.0, a_vo = 1.0;                      // attention weights in (0, 1)
};

struct TrainOptions {
  int max_epochs = 60;
  int sequence_length = 64;  // nodes per training chunk (truncated back-propagation)
  int batch_size = 16;
  double learning_rate = 2e-3;
  int l2_warmup_epochs = 5;  // L2 on the mean first, then the Gaussian NLL
  int patience = 8;          // early stopping: epochs without a better validation ATE
  // Weight of the attention supervision: the binary cross-entropy of a_rf and a_vo
  // against the nodes' reliability targets q_rf, q_vo (dataset.hpp), added to the
  // position loss. 0: the paper's masks, learned from the position loss alone (their
  // means then carry no meaning: measured 0.516 in NLoS vs 0.517 in LoS).
  double attention_supervision = 1.0;
  uint64_t seed = 42;
  bool IsValid(std::string* error) const;
};

struct TrainEpoch {
  int epoch = 0;
  double train_loss = 0.0;
  double validation_median_m = 0.0;  // ATE of the whole validation sequences, streamed
  double seconds = 0.0;              // since training started
};

struct TrainReport {
  std::vector<TrainEpoch> epochs;
  int best_epoch = 0;
  double best_validation_median_m = 0.0;
  double raw_validation_nees = 0.0;  // mean (x, y) NEES before the covariance scale
  double covariance_scale = 1.0;
  int64_t parameters = 0;
};

class FusionModel;
// Trains a FusionNet on the labelled nodes of `train` (normalised by their statistics),
// keeping the epoch with the best validation median ATE (early stopping). `progress`,
// when set, is called after every epoch. Throws DataError on invalid options or no
// labelled nodes.
FusionModel TrainFusion(const std::vector<Sequence>& train,
                        const std::vector<Sequence>& validation,
                        const FusionNetConfig& config,
                        const TrainOptions& options,
                        TrainReport* report = nullptr,
                        const std::function<void(const TrainEpoch&)>& progress = {});

class FusionModel {
 public:
  FusionModel();  // untrained, default config, identity normalisation
  explicit FusionModel(const FusionNetConfig& config, uint64_t seed = 42);
  ~FusionModel();
  FusionModel(FusionModel&&) noexcept;
  FusionModel& operator=(FusionModel&&) noexcept;

  // Throws DataError naming the file when it cannot be read or is not a FusionNet.
  static FusionModel Load(const std::string& path);
  void Save(const std::string& path) const;

  // Streaming: one node at a time, the LSTM state kept between calls (no recomputation
  // over a window). Reset starts a new sequence.
  void Reset();
  FusionOutput Step(const NodeFeatures& features);
  // A whole sequence from a fresh state (the same numbers as Reset + Step per node).
  std::vector<FusionOutput> Run(const Sequence& sequence) const;

  const FusionNetConfig& config() const;
  const Normalization& normalization() const;
  void set_normalization(const Normalization& normalization);
  int64_t parameter_count() const;
  // The factor the network's covariances are multiplied by before they are returned:
  // TrainFusion sets it on the validation split so that the mean (x, y) NEES is 2.
  double covariance_scale() const;
  void set_covariance_scale(double scale);
  // The attention weights' means over the training set (TrainFusion; 1 before): the
  // learned factors use a / mean, so that an average epoch keeps the graph's own weights.
  Eigen::Vector2d attention_mean() const;  // (a_rf, a_vo)
  void set_attention_mean(const Eigen::Vector2d& mean);

 private:
  friend FusionModel TrainFusion(const std::vector<Sequence>&,
                                 const std::vector<Sequence>&,
                                 const FusionNetConfig&,
                                 const TrainOptions&,
                                 TrainReport*,
                                 const std::function<void(const TrainEpoch&)>&);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rovar::learned
